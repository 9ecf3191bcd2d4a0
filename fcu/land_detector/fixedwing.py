"""PX4's fixed-wing land detector (``land_detector start fixedwing``:
``src/modules/land_detector/FixedwingLandDetector.cpp`` on ``LandDetector.cpp``), for
:class:`fcu.land_detector.module.LandDetectorModule`'s ``detector=``.

Every 50 ms (PX4's land-detector period; the module may call more often, the extra calls
only refresh the outputs) while armed, with a local position younger than 1 s, four filtered
signals are compared with their thresholds:

* ground speed √(vx²+vy²), complementary filter 0.97/0.03, < LNDFW_VEL_XY_MAX (× 0.7 when
  there is no valid airspeed);
* climb/sink rate |vz|, filter 0.99/0.01, < LNDFW_VEL_Z_MAX;
* true airspeed of ``airspeed_validated`` (filter 0.95/0.05; 0 when NaN or older than 1 s),
  < LNDFW_AIRSPD_MAX;
* horizontal acceleration, leaky filter 0.8·a + 0.18·|a_xy|, < LNDFW_XYACC_MAX.

All four true → landed after LNDFW_TRIG_TIME; any false → flying at once. Disarmed, or without
a recent local position, it is landed. ``ground_contact``, ``maybe_landed``, ``freefall`` and
``in_ground_effect`` and the movement/throttle diagnostics stay false (PX4's base-class
defaults for fixed wing); ``at_rest``: landed and no body rate above 3 deg/s for 1 s.

Emulator differences: the acceleration is the local position's horizontal (NED) acceleration,
not the body-x/y accelerometer (PX4 ``vehicle_acceleration``), which agree in level attitude;
PX4's hold of "landed" during a catapult/hand launch (``launch_detection_status``) is not
modelled (airframe 10041 takes off from a runway).
"""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.hysteresis import Hysteresis
from fcu.land_detector.base import LandDetectorOutputs
from fcu.msg.estimate import VehicleLocalPosition
from fcu.msg.topics import airspeed_validated
from fcu.params import Parameters

UPDATE_INTERVAL_US = 50_000
LPOS_TIMEOUT_US = 1_000_000
AIRSPEED_TIMEOUT_US = 1_000_000

_PX4_DEFAULTS = {"LNDFW_VEL_XY_MAX": 5.0, "LNDFW_VEL_Z_MAX": 1.0, "LNDFW_XYACC_MAX": 8.0,
                 "LNDFW_AIRSPD_MAX": 6.0, "LNDFW_TRIG_TIME": 2.0}


class FixedwingLandDetector(LandDetectorOutputs):
    """Same interface as :class:`fcu.land_detector.detector.MulticopterLandDetector`.

    Args:
        params: store with LNDFW_* (undeclared ones take PX4's defaults).
        bus: where ``airspeed_validated`` is read (None: no airspeed, the tighter ground-speed
            threshold applies).

    Attributes besides the common outputs: ``velocity_xy_filtered``, ``velocity_z_filtered``,
    ``airspeed_filtered`` (m/s) and ``xy_accel_filtered`` (m/s²).
    """

    def __init__(self, params: Parameters, bus: Bus | None = None) -> None:
        super().__init__()
        self.params = params
        self._airspeed = bus.subscribe(airspeed_validated) if bus is not None else None
        self._gen = -1
        self._landed = Hysteresis(True)
        self.velocity_xy_filtered = 0.0
        self.velocity_z_filtered = 0.0
        self.airspeed_filtered = 0.0
        self.xy_accel_filtered = 0.0
        self._last_run_us: int | None = None
        self._refresh()

    def _refresh(self) -> None:
        p = self.params
        self._gen = p.generation
        v = {n: float(p[n]) if n in p else d for n, d in _PX4_DEFAULTS.items()}
        self.vel_xy_max = v["LNDFW_VEL_XY_MAX"]
        self.vel_z_max = v["LNDFW_VEL_Z_MAX"]
        self.xy_accel_max = v["LNDFW_XYACC_MAX"]
        self.airspeed_max = v["LNDFW_AIRSPD_MAX"]
        self._landed.time_from_false_us = round(v["LNDFW_TRIG_TIME"] * 1e6)
        self._landed.time_from_true_us = 0

    def update(self, now_us: int, armed: bool, local_position: VehicleLocalPosition | None,
               rates_frd: tuple[float, float, float] | None, throttle: float = 0.0,
               climb_rate_enabled: bool = False, trajectory_vz: float | None = None) -> bool:
        """One detection cycle (arguments as the multicopter detector's; throttle, climb-rate
        flag and trajectory are not used by PX4's fixed-wing detector); returns ``landed``."""
        self._note_rates(now_us, rates_frd)
        if self._last_run_us is None or now_us - self._last_run_us >= UPDATE_INTERVAL_US:
            self._last_run_us = now_us
            if self.params.generation != self._gen:
                self._refresh()
            self.landed = self._landed.set_state_and_update(self._landed_now(now_us, armed, local_position),
                                                            now_us)
        self._update_at_rest(now_us)
        return self.landed

    def _landed_now(self, now_us: int, armed: bool, lpos: VehicleLocalPosition | None) -> bool:
        if not armed:
            return True
        if lpos is None or now_us - lpos.timestamp_us >= LPOS_TIMEOUT_US:
            return True
        v = 0.97 * self.velocity_xy_filtered + 0.03 * math.sqrt(lpos.vx * lpos.vx + lpos.vy * lpos.vy)
        if math.isfinite(v):
            self.velocity_xy_filtered = v
        v = 0.99 * self.velocity_z_filtered + 0.01 * abs(lpos.vz)
        if math.isfinite(v):
            self.velocity_z_filtered = v
        aspd = self._airspeed.peek() if self._airspeed is not None else None
        if (aspd is None or not math.isfinite(aspd.true_airspeed_m_s)
                or now_us - aspd.timestamp_us > AIRSPEED_TIMEOUT_US):
            self.airspeed_filtered = 0.0
            airspeed_invalid = True
        else:
            self.airspeed_filtered = 0.95 * self.airspeed_filtered + 0.05 * aspd.true_airspeed_m_s
            airspeed_invalid = False
        acc = math.sqrt(lpos.ax * lpos.ax + lpos.ay * lpos.ay)
        if math.isfinite(acc):
            self.xy_accel_filtered = self.xy_accel_filtered * 0.8 + acc * 0.18
        vel_xy_max = 0.7 * self.vel_xy_max if airspeed_invalid else self.vel_xy_max
        return (self.airspeed_filtered < self.airspeed_max and self.velocity_xy_filtered < vel_xy_max
                and self.velocity_z_filtered < self.vel_z_max and self.xy_accel_filtered < self.xy_accel_max)
