"""PX4's multicopter land detector (``src/modules/land_detector/MulticopterLandDetector.cpp``,
``LandDetector.cpp``), as a pure class.

Three stages, each a hysteresis that turns true only after its condition held for
LNDMC_TRIG_TIME / 3 and turns false at once:

1. **ground_contact**: low collective thrust (≤ MPC_THR_MIN + 0.3·(MPC_THR_HOVER − MPC_THR_MIN)),
   no vertical movement (|vz| < LNDMC_Z_VEL_MAX, ×2.5 while landed), no horizontal movement
   (|v_xy| ≤ LNDMC_XY_VEL_MAX). With climb-rate control on, and while not yet maybe_landed /
   landed, a commanded descent is also required: trajectory_setpoint vz ≥ 1.1·LNDMC_Z_VEL_MAX.
   (A position setpoint moved into the ground therefore does not land; PX4 dropped that path.)
2. **maybe_landed**: thrust at the minimum (≤ MPC_THR_MIN + 0.1·(hover − min) with climb-rate
   control, else ≤ MPC_MANTHR_MIN + 0.01), no free fall, roll/pitch rate ≤ LNDMC_ROT_MAX (×2.5
   while landed), and ground_contact, or without a vertical velocity estimate minimum thrust for
   8 s.
3. **landed**: maybe_landed held.

Disarmed, every stage is true. Free fall: specific force < 2 m/s² for 0.3 s. at_rest: landed and
no body rate above 3 deg/s for 1 s.

Emulator differences: no hover-thrust estimator topic exists, so MPC_THR_HOVER is always the
hover thrust (PX4 relaxes 0.3 to 0.6 with a valid estimate); no range sensor, so
dist_bottom is not "observable" and the close-to-ground check is skipped (factor 1 hysteresis);
the specific force comes from the local position's acceleration; the ground-effect flag uses
"armed and not landed" in place of PX4's takeoff_status FLIGHT state.
"""

from __future__ import annotations

import math

from fcu.hysteresis import Hysteresis
from fcu.land_detector.base import AT_REST_GYRO_MAX, AT_REST_TIME_US, LandDetectorOutputs
from fcu.msg.estimate import VehicleLocalPosition
from fcu.params import Parameters

GRAVITY = 9.80665
FREEFALL_TRIGGER_TIME_US = 300_000
FREEFALL_ACC_MAX = 2.0
"""m/s², specific-force norm below which the vehicle is falling freely."""
MIN_THRUST_NO_VZ_TIME_US = 8_000_000
LPOS_TIMEOUT_US = 1_000_000

_PX4_DEFAULTS = {
    "LNDMC_TRIG_TIME": 1.0, "LNDMC_Z_VEL_MAX": 0.25, "LNDMC_XY_VEL_MAX": 1.5, "LNDMC_ROT_MAX": 20.0,
    "LNDMC_ALT_GND": 2.0, "MPC_THR_MIN": 0.12, "MPC_THR_HOVER": 0.5, "MPC_MANTHR_MIN": 0.08,
    "MPC_LAND_SPEED": 0.7, "MPC_LAND_CRWL": 0.3,
}


class MulticopterLandDetector(LandDetectorOutputs):
    """The detector; call :meth:`update` at ~100 Hz.

    Args:
        params: store with LNDMC_* and MPC_THR_MIN / MPC_THR_HOVER / MPC_MANTHR_MIN /
            MPC_LAND_SPEED / MPC_LAND_CRWL (undeclared ones take PX4's defaults).

    After each update the attributes ``landed``, ``maybe_landed``, ``ground_contact``,
    ``freefall``, ``in_ground_effect``, ``at_rest`` and the diagnostic flags
    ``in_descend``, ``has_low_throttle``, ``vertical_movement``, ``horizontal_movement``,
    ``rotational_movement``, ``close_to_ground_or_skipped_check`` hold the result.
    """

    def __init__(self, params: Parameters) -> None:
        super().__init__(maybe_landed=True, ground_contact=True, in_ground_effect=True,
                         close_to_ground_or_skipped_check=True)
        self.params = params
        self._gen = -1
        self._freefall = Hysteresis(False, FREEFALL_TRIGGER_TIME_US)
        self._ground_contact = Hysteresis(True)
        self._maybe_landed = Hysteresis(True)
        self._landed = Hysteresis(True)
        self._ground_effect = Hysteresis(False)
        self._min_thrust_8s = Hysteresis(False, MIN_THRUST_NO_VZ_TIME_US)
        self._refresh()

    def _refresh(self) -> None:
        p = self.params
        self._gen = p.generation
        v = {n: float(p[n]) if n in p else d for n, d in _PX4_DEFAULTS.items()}
        stage_us = round(v["LNDMC_TRIG_TIME"] * 1e6 / 3.0)
        for h in (self._ground_contact, self._maybe_landed, self._landed):
            h.time_from_false_us = stage_us
        self.z_vel_max = min(v["LNDMC_Z_VEL_MAX"], min(v["MPC_LAND_CRWL"], v["MPC_LAND_SPEED"]) / 1.2)
        """Effective LNDMC_Z_VEL_MAX: PX4 lowers it to min(MPC_LAND_CRWL, MPC_LAND_SPEED)/1.2."""
        self.xy_vel_max = v["LNDMC_XY_VEL_MAX"]
        self.rot_max = math.radians(v["LNDMC_ROT_MAX"])
        self.alt_gnd = v["LNDMC_ALT_GND"]
        self.thr_min = v["MPC_THR_MIN"]
        self.thr_hover = v["MPC_THR_HOVER"]
        self.man_thr_min = v["MPC_MANTHR_MIN"]

    def update(self, now_us: int, armed: bool, local_position: VehicleLocalPosition | None,
               rates_frd: tuple[float, float, float] | None, throttle: float,
               climb_rate_enabled: bool, trajectory_vz: float | None = None) -> bool:
        """Run one detection cycle; returns ``landed``.

        Args:
            now_us: time, µs.
            armed: actuator_armed.armed.
            local_position: latest vehicle_local_position (None if none yet).
            rates_frd: latest vehicle_angular_velocity xyz, rad/s (None if none yet).
            throttle: collective thrust, −vehicle_thrust_setpoint.xyz[2] of the latest setpoint
                (0 before any).
            climb_rate_enabled: vehicle_control_mode.flag_control_climb_rate_enabled.
            trajectory_vz: velocity[2] (m/s, down) of a trajectory_setpoint received since the
                last update, None if none arrived (PX4 re-evaluates descent only on new ones).
        """
        if self.params.generation != self._gen:
            self._refresh()
        lpos = local_position
        lpos_ok = lpos is not None and now_us - lpos.timestamp_us < LPOS_TIMEOUT_US

        if lpos is not None:
            sf = math.sqrt(lpos.ax * lpos.ax + lpos.ay * lpos.ay + (lpos.az - GRAVITY) ** 2)
            freefall_now = sf < FREEFALL_ACC_MAX
        else:
            freefall_now = False
        freefall = self._freefall.set_state_and_update(freefall_now, now_us)

        # ground contact
        landed_prev = self._landed.state
        vz_max = self.z_vel_max * (2.5 if landed_prev else 1.0)
        self.vertical_movement = not (lpos_ok and lpos.v_z_valid and abs(lpos.vz) < vz_max)
        self.horizontal_movement = bool(lpos_ok and lpos.v_xy_valid
                                        and math.hypot(lpos.vx, lpos.vy) > self.xy_vel_max)
        below_gnd_effect = bool(lpos_ok and lpos.dist_bottom_valid and self.alt_gnd > 0.0
                                and lpos.dist_bottom < self.alt_gnd)
        span = self.thr_hover - self.thr_min
        self.has_low_throttle = throttle <= self.thr_min + span * 0.3
        contact = self.has_low_throttle
        if climb_rate_enabled:
            if trajectory_vz is not None:
                self.in_descend = math.isfinite(trajectory_vz) and trajectory_vz >= 1.1 * self.z_vel_max
            if not self._maybe_landed.state and not landed_prev:
                contact = contact and self.in_descend
        else:
            self.in_descend = False
        self.close_to_ground_or_skipped_check = True
        contact_now = (not armed) or (contact and not self.horizontal_movement and not self.vertical_movement)
        ground_contact = self._ground_contact.set_state_and_update(contact_now, now_us)

        # maybe landed
        if climb_rate_enabled:
            min_thr = self.thr_min + span * 0.1
        else:
            min_thr = self.man_thr_min + 0.01
        min_thrust_now = throttle <= min_thr
        min_thrust_8s = self._min_thrust_8s.set_state_and_update(min_thrust_now, now_us)
        if rates_frd is not None:
            wx, wy, wz = rates_frd
            self.rotational_movement = math.hypot(wx, wy) > self.rot_max * (2.5 if landed_prev else 1.0)
            if wx * wx + wy * wy + wz * wz > AT_REST_GYRO_MAX * AT_REST_GYRO_MAX:
                self._last_move_us = now_us
        else:
            self.rotational_movement = False
        vertical_estimate = lpos_ok and lpos.v_z_valid
        maybe_now = (not armed) or (
            min_thrust_now and not freefall and not self.rotational_movement
            and ((vertical_estimate and ground_contact) or (not vertical_estimate and min_thrust_8s)))
        maybe_landed = self._maybe_landed.set_state_and_update(maybe_now, now_us)

        landed = self._landed.set_state_and_update((not armed) or maybe_landed, now_us)

        effect_now = ((self.in_descend and not self.horizontal_movement)
                      or (below_gnd_effect and armed and not landed))
        self.in_ground_effect = self._ground_effect.set_state_and_update(effect_now, now_us)

        self.freefall = freefall
        self.ground_contact = ground_contact
        self.maybe_landed = maybe_landed
        self.landed = landed
        self.at_rest = landed and now_us - self._last_move_us > AT_REST_TIME_US
        return landed
