"""Fixed-wing position controller (PX4 v1.15 ``fw_pos_control``, ``FixedwingPositionControl``).

Lateral guidance by :class:`~fcu.control.fw.npfg.NPFG`, altitude/airspeed by
:class:`~fcu.control.fw.tecs.TECS`; publishes ``vehicle_attitude_setpoint`` (roll/pitch/yaw as
``q_d``, throttle as ``thrust_body[0]``) and ``vehicle_local_position_setpoint`` (the closest
point on the path, the altitude setpoint, the throttle).

Control modes (PX4 ``FW_POSCTRL_MODE_*``), chosen each step from ``vehicle_control_mode``:

* AUTO — auto modes and Offboard, from ``position_setpoint_triplet`` (Offboard: from
  ``trajectory_setpoint``): POSITION (towards and past the point, or along previous → current;
  becomes a loiter when laterally within the switch distance but more than NAV_FW_ALT_RAD off in
  altitude), VELOCITY (course hold, height rate), LOITER (NAV_LOITER_RAD unless the setpoint
  gives a radius), IDLE (zero throttle, wings level, pitch FW_PSP_OFF).
* AUTO_TAKEOFF — runway (RWTO_TKOFF) or launch detection (FW_LAUN_DETCN_ON; off: fly at once);
  climb at FW_TKO_AIRSPD (else the minimum airspeed) to the setpoint altitude + 10 m with pitch
  ≥ FW_TKO_PITCH_MIN. The navigator sees the altitude pass the clearance altitude (PX4's
  navigator ends a fixed-wing takeoff that way).
* AUTO_LANDING_STRAIGHT (previous setpoint valid) / AUTO_LANDING_CIRCULAR: glide slope
  (FW_LND_ANG) or circling descent, flare below max(FW_LND_FLALT, FW_LND_FL_TIME · v_down):
  height rate ramps to −FW_LND_FL_SINK, pitch limits to FW_LND_FL_PMIN/PMAX, throttle to
  FW_THR_IDLE over FW_LND_FL_TIME. Touchdown is the land detector's (``vehicle_land_detected``).
* AUTO_ALTITUDE / AUTO_CLIMBRATE — position-less failsafes (fixed bank FW_GPSF_R, then a
  0.5 m/s descent after FW_GPSF_LT).
* MANUAL_ALTITUDE / MANUAL_POSITION — sticks: pitch → height rate (FW_T_CLMB_R_SP /
  FW_T_SINK_R_SP, 6 % dead band), throttle → airspeed (FW_POS_STK_CONF), roll → roll (FW_R_LIM);
  Position holds the course along a line when roll and yaw sticks are centred.

MAV_CMD_DO_CHANGE_SPEED (airspeed) sets the cruising speed of the current auto setpoint or the
held airspeed of Altitude/Position (the navigator acknowledges it). Airspeed setpoints move at
1 m/s² (PX4's ASPD_SP_SLEW_RATE) within [FW_AIRSPD_MIN (stall-scaled by the bank), FW_AIRSPD_MAX].

Offboard (firmware): a position setpoint becomes a POSITION setpoint flown towards and past,
circling back (the "flower" pattern); a finite velocity adds a path tangent (and, with an
acceleration, a curvature); neither → the setpoint is invalid and nothing is published, without
a text (v1.13's "Invalid offboard setpoint" went with PX4 PR 20669). In
doc-strict mode (EMU_DOC_STRICT) the documented type_mask setpoints (topic
``doc_strict_fw_setpoint``) are executed: glide, takeoff, land, loiter, idle.

Not emulated: VTOL transitions, figure-eight loiters, landing abort / go-around, terrain
timeouts, flaps/spoilers/landing-gear outputs, wheel steering (the attitude setpoint message has
no ``fw_control_yaw_wheel``), weight/density scaling of the performance model.
"""

from __future__ import annotations

import math
from enum import IntEnum

from fcu.bus import Bus
from fcu.control.fw.npfg import NPFG, Vec2
from fcu.control.fw.takeoff import STATE_FLYING, STATE_WAITING_FOR_LAUNCH, LaunchDetector, RunwayTakeoff
from fcu.control.fw.tecs import TECS
from fcu.control.mc.control_math import q_from_euler, q_to_euler
from fcu.geo import MapProjection
from fcu.msg._types import NAN
from fcu.msg.commands import MavlinkLog, Severity, VehicleCommand
from fcu.msg.estimate import VehicleLocalPosition
from fcu.msg.manual import ManualControlSetpoint
from fcu.msg.mission import OrbitStatus
from fcu.msg.offboard import TrajectorySetpoint, VehicleAttitudeSetpoint, VehicleLocalPositionSetpoint
from fcu.msg.position_setpoint import (
    SETPOINT_TYPE_IDLE,
    SETPOINT_TYPE_LAND,
    SETPOINT_TYPE_LOITER,
    SETPOINT_TYPE_NAMES,
    SETPOINT_TYPE_POSITION,
    SETPOINT_TYPE_TAKEOFF,
    SETPOINT_TYPE_VELOCITY,
    PositionSetpoint,
    PositionSetpointTriplet,
)
from fcu.msg.status import VEHICLE_TYPE_ROTARY_WING, NavState, VehicleControlMode, VehicleStatus
from fcu.msg.topics import (
    airspeed_validated,
    manual_control_setpoint,
    mavlink_log,
    orbit_status,
    position_setpoint_triplet,
    trajectory_setpoint,
    vehicle_angular_velocity,
    vehicle_attitude,
    vehicle_attitude_setpoint,
    vehicle_command,
    vehicle_control_mode,
    vehicle_land_detected,
    vehicle_local_position,
    vehicle_local_position_setpoint,
    vehicle_status,
)
from fcu.offboard.doc_strict import FW_KIND_NONE, doc_strict_fw_setpoint
from fcu.params import Parameters

_isfinite = math.isfinite
_radians = math.radians

MIN_AUTO_TIMESTEP = 0.01
MAX_AUTO_TIMESTEP = 0.05
CLEARANCE_ALTITUDE_BUFFER = 10.0
"""m added to the takeoff altitude so the vehicle climbs through the navigator's clearance altitude."""
ASPD_SP_SLEW_RATE = 1.0
"""m/s²: airspeed setpoint slew rate."""
THROTTLE_THRESH = -0.9
MANUAL_DEADBAND = 0.06
HDG_HOLD_MAN_INPUT_THRESH = 0.01
HDG_HOLD_YAWRATE_THRESH = 0.15
POST_TOUCHDOWN_CLAMP_TIME = 0.5
MIN_PITCH_DURING_MANUAL_TAKEOFF = 0.0
AIRSPEED_TIMEOUT_US = 1_000_000
CMD_DO_CHANGE_SPEED = 178
ORBIT_YAW_BEHAVIOUR_HOLD_FRONT_TANGENT_TO_CIRCLE = 3

_FOREIGN_DEFAULTS = {"NAV_LOITER_RAD": 80.0, "NAV_FW_ALT_RAD": 10.0, "FW_PSP_OFF": 0.0}
"""Parameters other modules declare (navigator, fw_att_control), with PX4's defaults if absent."""


class FwPosCtrlMode(IntEnum):
    """PX4 ``FW_POSCTRL_MODE``."""

    AUTO = 0
    AUTO_ALTITUDE = 1
    AUTO_CLIMBRATE = 2
    AUTO_TAKEOFF = 3
    AUTO_LANDING_STRAIGHT = 4
    AUTO_LANDING_CIRCULAR = 5
    MANUAL_POSITION = 6
    MANUAL_ALTITUDE = 7
    OTHER = 8


_AUTO_PATH_MODES = (FwPosCtrlMode.AUTO, FwPosCtrlMode.AUTO_TAKEOFF, FwPosCtrlMode.AUTO_LANDING_STRAIGHT,
                    FwPosCtrlMode.AUTO_LANDING_CIRCULAR)
"""Modes that publish ``vehicle_local_position_setpoint`` (PX4: the auto path modes only)."""


def _clamp(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else (hi if v > hi else v)


class FixedwingPositionControl:
    """The fw_pos_control module (50 Hz, runs on each ``vehicle_local_position``).

    Args:
        bus, params: the run's bus and parameters (position_params, fw params, TECS's).
        rate_hz: scheduling rate; PX4 limits the module to 50 Hz.

    Outputs: ``vehicle_attitude_setpoint`` (``q_d`` from roll/pitch/yaw, ``thrust_body`` =
    (throttle, 0, 0)), ``vehicle_local_position_setpoint``, ``orbit_status`` while loitering
    (and in a circular landing); ``mavlink_log`` texts (PX4's
    takeoff/landing events). State for tests: ``mode`` (FwPosCtrlMode), ``position_sp_type``,
    ``roll_sp``, ``pitch_sp``, ``yaw_sp``, ``throttle_sp``, ``altitude_sp``, ``airspeed_sp``,
    ``flaring``, ``launch_state``, ``runway`` (RunwayTakeoff), ``npfg``, ``tecs``.
    """

    name = "fw_pos_control"

    def __init__(self, bus: Bus, params: Parameters, rate_hz: float = 50.0) -> None:
        self.rate_hz = rate_hz
        self._bus = bus
        self._params = params
        self._gen = -1
        self._p: dict[str, float] = {}
        self.npfg = NPFG()
        self.tecs = TECS(params)
        self.runway = RunwayTakeoff()
        self.launch = LaunchDetector()
        self._subs = {t.name: bus.subscribe(t) for t in (
            vehicle_local_position, vehicle_attitude, vehicle_angular_velocity, airspeed_validated,
            vehicle_control_mode, vehicle_land_detected, vehicle_status, position_setpoint_triplet,
            trajectory_setpoint, manual_control_setpoint, doc_strict_fw_setpoint, vehicle_command)}
        self._att_sp_pub = bus.advertise(vehicle_attitude_setpoint)
        self._lpos_sp_pub = bus.advertise(vehicle_local_position_setpoint)
        self._orbit_pub = bus.advertise(orbit_status)
        self._control_mode = VehicleControlMode(0)
        self._status = VehicleStatus(0)
        self._manual = ManualControlSetpoint(0)
        self._lp = VehicleLocalPosition(0)
        self._triplet = PositionSetpointTriplet(0, current=PositionSetpoint(type=SETPOINT_TYPE_POSITION))
        self._proj: MapProjection | None = None
        self._proj_ref = (NAN, NAN)
        self._local_cache: dict[tuple[float, float], tuple[float, float]] = {}
        self._last_lp_us = 0
        self.mode = FwPosCtrlMode.OTHER
        self.position_sp_type = SETPOINT_TYPE_IDLE
        self._prev_valid = self._curr_valid = self._next_valid = False
        self._landed = True
        self._armed = False
        self._airspeed_valid = False
        self._airspeed_eas = NAN
        self._eas2tas = 1.0
        self._airspeed_last_valid_us = 0
        self._pitch = self._roll = self._yaw = 0.0
        self._yawrate = 0.0
        self._body_accel_x = 0.0
        self._body_vel_x = 0.0
        self._alt = 0.0
        self._ref_alt = 0.0
        self.roll_sp = self.pitch_sp = self.yaw_sp = 0.0
        self.throttle_sp = 0.0
        self.altitude_sp = NAN
        self.airspeed_sp = NAN
        self._airspeed_slew = NAN
        self._roll_slew = 0.0
        self._tecs_running = False
        self._tecs_pitch = 0.0
        self._tecs_throttle = 0.0
        self._min_sp_dist_xy = math.inf
        self._takeoff_ground_alt = 0.0
        self._launch_detected = False
        self._launch_pos = (0.0, 0.0)
        self._launch_yaw = 0.0
        self._skip_takeoff_detection = False
        self.flaring = False
        self._flare_start_us = 0
        self._flare_hrate0 = 0.0
        self._flare_thr0 = 0.0
        self._landing_started_us = 0
        self._approach_rel_alt = 0.0
        self._approach_offset = (0.0, 0.0)
        self._completed_manual_takeoff = False
        self._hdg_hold_enabled = False
        self._yaw_lock = False
        self._hdg_hold_yaw = 0.0
        self._hdg_hold_pos = (0.0, 0.0)
        self._time_fixed_bank_us = 0
        self._reset_integral = False
        self._special_kind = FW_KIND_NONE
        self._special_gliding = False
        self._reported_special = FW_KIND_NONE
        self._commanded_manual_airspeed = NAN

    # --- parameters ----------------------------------------------------------------------------

    def _param(self, name: str) -> float:
        prm = self._params
        if name in prm:
            return float(prm[name])
        return _FOREIGN_DEFAULTS[name]

    def _update_params(self) -> None:
        prm = self._params
        self._gen = prm.generation
        names = [d for d in prm.names() if d.startswith(("FW_", "NPFG_", "RWTO_"))]
        p = {n: float(prm[n]) for n in names}
        for n in _FOREIGN_DEFAULTS:
            p[n] = self._param(n)
        self._p = p
        n = self.npfg
        n.period = p["NPFG_PERIOD"]
        n.damping = p["NPFG_DAMPING"]
        n.en_period_lb = bool(p["NPFG_LB_PERIOD"])
        n.en_period_ub = bool(p["NPFG_UB_PERIOD"])
        n.en_min_ground_speed = bool(p["NPFG_EN_MIN_GSP"])
        n.en_track_keeping = bool(p["NPFG_TRACK_KEEP"])
        n.en_wind_excess_regulation = bool(p["NPFG_WIND_REG"])
        n.min_gsp_desired = p["FW_GND_SPD_MIN"]
        n.min_gsp_track_keeping_max = p["NPFG_GSP_MAX_TK"]
        n.roll_time_const = p["NPFG_ROLL_TC"]
        n.switch_distance_multiplier = p["NPFG_SW_DST_MLT"]
        n.roll_lim_rad = _radians(p["FW_R_LIM"])
        n.period_safety_factor = p["NPFG_PERIOD_SF"]
        r = self.runway
        r.rwto_max_thr, r.rwto_psp_deg = p["RWTO_MAX_THR"], p["RWTO_PSP"]
        r.rwto_ramp_time, r.rwto_rot_airspd, r.rwto_rot_time = (
            p["RWTO_RAMP_TIME"], p["RWTO_ROT_AIRSPD"], p["RWTO_ROT_TIME"])
        ld = self.launch
        ld.ac_thld, ld.ac_t, ld.mot_del = p["FW_LAUN_AC_THLD"], p["FW_LAUN_AC_T"], p["FW_LAUN_MOT_DEL"]

    # --- performance model (PX4 v1.15 PerformanceModel, without weight/density scaling) -------

    def _trim_airspeed(self) -> float:
        p = self._p
        return _clamp(p["FW_AIRSPD_TRIM"], p["FW_AIRSPD_MIN"], p["FW_AIRSPD_MAX"])

    def _min_airspeed(self, load_factor: float = 1.0) -> float:
        p = self._p
        return max(p["FW_AIRSPD_MIN"], p["FW_AIRSPD_STALL"] * math.sqrt(max(load_factor, 1e-6)))

    def _trim_throttle(self, thr_min: float, thr_max: float, airspeed_sp: float) -> float:
        p = self._p
        trim = p["FW_THR_TRIM"]
        a_min, a_trim, a_max = p["FW_AIRSPD_MIN"], p["FW_AIRSPD_TRIM"], p["FW_AIRSPD_MAX"]
        if _isfinite(airspeed_sp):
            if airspeed_sp < a_trim and p["FW_THR_ASPD_MIN"] > 0.0 and a_trim > a_min:
                k = _clamp((a_trim - airspeed_sp) / (a_trim - a_min), 0.0, 1.0)
                trim = trim - k * (trim - p["FW_THR_ASPD_MIN"])
            elif airspeed_sp > a_trim and p["FW_THR_ASPD_MAX"] > 0.0 and a_max > a_trim:
                k = _clamp((airspeed_sp - a_trim) / (a_max - a_trim), 0.0, 1.0)
                trim = trim + k * (p["FW_THR_ASPD_MAX"] - trim)
        return _clamp(trim, thr_min, thr_max)

    def _load_factor(self) -> float:
        return 1.0 / max(math.cos(self.roll_sp), 1e-6) if _isfinite(self.roll_sp) else 1.0

    # --- inputs --------------------------------------------------------------------------------

    def _poll(self, now_us: int) -> None:
        s = self._subs
        att = s["vehicle_attitude"].update()
        if att is not None:
            self._roll, self._pitch, self._yaw = q_to_euler(att.q)
            w, x, y, z = att.q
            lp = self._lp
            r00, r10, r20 = 1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)
            self._body_accel_x = r00 * lp.ax + r10 * lp.ay + r20 * lp.az
            self._body_vel_x = r00 * lp.vx + r10 * lp.vy + r20 * lp.vz
        rates = s["vehicle_angular_velocity"].update()
        if rates is not None:
            self._yawrate = rates.xyz[2]
        asp = s["airspeed_validated"].update()
        valid = self._airspeed_valid
        if asp is not None:
            self._eas2tas = 1.0
            cas, tas = asp.calibrated_airspeed_m_s, asp.true_airspeed_m_s
            if _isfinite(cas) and _isfinite(tas) and cas > 1e-6:
                valid = True
                self._airspeed_last_valid_us = now_us
                self._airspeed_eas = cas
                self._eas2tas = _clamp(tas / cas, 0.9, 2.0)
        elif valid and now_us - self._airspeed_last_valid_us > AIRSPEED_TIMEOUT_US:
            valid = False
        self._airspeed_valid = valid
        man = s["manual_control_setpoint"].update()
        if man is not None:
            self._manual = man
        mode = s["vehicle_control_mode"].update()
        if mode is not None:
            if not self._control_mode.flag_armed and mode.flag_armed:
                self._reset_takeoff_state()
                self._reset_landing_state()
            self._control_mode = mode
        land = s["vehicle_land_detected"].update()
        if land is not None:
            self._landed = land.landed
        st = s["vehicle_status"].update()
        if st is not None:
            self._status = st
        cmd_sub = s["vehicle_command"]
        cmd = cmd_sub.update()
        while cmd is not None:
            self._on_command(cmd)
            cmd = cmd_sub.update()

    def _on_command(self, cmd: VehicleCommand) -> None:
        """MAV_CMD_DO_CHANGE_SPEED with an airspeed (param1 0, param2 > 0, equivalent airspeed):
        the current setpoint's cruising speed in auto, the held airspeed in Altitude/Position."""
        if cmd.command != CMD_DO_CHANGE_SPEED or not _isfinite(cmd.param1) or int(cmd.param1 + 0.5) != 0:
            return
        if not (_isfinite(cmd.param2) and cmd.param2 > 1e-6):
            return
        if self.mode == FwPosCtrlMode.AUTO:
            self._triplet.current.cruising_speed = cmd.param2
        elif self.mode in (FwPosCtrlMode.MANUAL_ALTITUDE, FwPosCtrlMode.MANUAL_POSITION):
            self._commanded_manual_airspeed = cmd.param2

    def _manual_sticks(self, now_us: int) -> tuple[float, float]:
        """(for height rate, for airspeed) as PX4 maps them (FW_POS_STK_CONF bit 0 swaps)."""
        m = self._manual
        if now_us - m.timestamp_us > 1_000_000 or not m.valid:
            return 0.0, 0.0
        if int(self._p["FW_POS_STK_CONF"]) & 1:
            return -m.throttle, m.pitch
        return m.pitch, m.throttle

    def _offboard_triplet(self, traj: TrajectorySetpoint) -> None:
        cur = PositionSetpoint(valid=False, type=SETPOINT_TYPE_POSITION, loiter_radius=0.0)
        valid = False
        pos, vel, acc = traj.position_ned, traj.velocity_ned, traj.acceleration_ned
        special = self._bus.latest(doc_strict_fw_setpoint)
        kind = FW_KIND_NONE
        if special is not None and special.timestamp_us == traj.timestamp_us:
            kind = special.kind
            self._special_gliding = special.gliding
        else:
            self._special_gliding = False
        self._special_kind = kind
        if kind != FW_KIND_NONE:
            x, y, z = pos
            if self._proj is not None and _isfinite(x) and _isfinite(y):
                cur.lat, cur.lon = self._proj.reproject(x, y)
                cur.alt = self._ref_alt - z if _isfinite(z) else self._alt
                cur.type = kind
                cur.gliding_enabled = self._special_gliding
                valid = True
            elif kind == SETPOINT_TYPE_IDLE:
                cur.type = kind
                valid = True
        else:
            if all(_isfinite(v) for v in pos) and self._proj is not None:
                cur.lat, cur.lon = self._proj.reproject(pos[0], pos[1])
                cur.alt = self._ref_alt - pos[2]
                valid = True
            if all(_isfinite(v) for v in vel):
                valid = True
                cur.vx, cur.vy, cur.vz = vel
                if all(_isfinite(v) for v in acc):
                    sx, sy = vel[0], vel[1]
                    sn = math.hypot(sx, sy)
                    ux, uy = (sx / sn, sy / sn) if sn > 0.0 else (NAN, NAN)
                    dot = acc[0] * ux + acc[1] * uy
                    nx, ny = acc[0] - dot * ux, acc[1] - dot * uy
                    nn = math.hypot(nx, ny)
                    direction = -(ux * ny - uy * nx) / nn if nn > 0.0 else NAN
                    cur.loiter_radius = direction * sn * sn / nn if nn > 0.0 else NAN
                else:
                    cur.loiter_radius = NAN
        cur.valid = valid
        self._triplet = PositionSetpointTriplet(traj.timestamp_us, current=cur)
        self._prev_valid = self._next_valid = False
        self._curr_valid = valid

    # --- main loop -----------------------------------------------------------------------------

    def update(self, now_us: int) -> None:
        if self._params.generation != self._gen:
            self._update_params()
        lp = self._subs["vehicle_local_position"].update()
        if lp is None:
            return
        self._lp = lp
        stamp = lp.timestamp_us
        dt = _clamp((stamp - self._last_lp_us) * 1e-6, MIN_AUTO_TIMESTEP, MAX_AUTO_TIMESTEP)
        self._last_lp_us = stamp
        self._ref_alt = lp.ref_alt if lp.z_global and _isfinite(lp.ref_alt) else 0.0
        self._alt = -lp.z + lp.ref_alt
        ref = (lp.ref_lat, lp.ref_lon) if lp.xy_global else (0.0, 0.0)
        if self._proj is None or ref != self._proj_ref:
            self._proj = MapProjection(ref[0], ref[1])
            self._proj_ref = ref
            self._local_cache.clear()
        self._poll(now_us)
        mode = self._control_mode
        if mode.flag_control_offboard_enabled:
            traj = self._subs["trajectory_setpoint"].update()
            if traj is not None:
                self._offboard_triplet(traj)
        else:
            self._special_kind = FW_KIND_NONE
            trip = self._subs["position_setpoint_triplet"].update()
            if trip is not None:
                self._triplet = trip
                self._prev_valid = _valid_global(trip.previous)
                self._curr_valid = _valid_global(trip.current)
                self._next_valid = _valid_global(trip.next)
                self._min_sp_dist_xy = math.inf
        self._set_control_mode(stamp)
        if self._landed:
            self._completed_manual_takeoff = False
        self._reset_integral = False
        self.npfg.period = self._p["NPFG_PERIOD"]
        if self.mode not in (FwPosCtrlMode.AUTO_LANDING_STRAIGHT, FwPosCtrlMode.AUTO_LANDING_CIRCULAR):
            self._reset_landing_state()
        if self.mode != FwPosCtrlMode.AUTO_TAKEOFF:
            self._reset_takeoff_state()
        self._tecs_running = False
        pos = (lp.x, lp.y)
        vel = (lp.vx, lp.vy)
        m = self.mode
        if m == FwPosCtrlMode.AUTO:
            self._control_auto(now_us, dt, pos, vel)
        elif m == FwPosCtrlMode.AUTO_ALTITUDE:
            self._control_fixed_bank(dt, NAN)
        elif m == FwPosCtrlMode.AUTO_CLIMBRATE:
            self._control_fixed_bank(dt, -0.5)
        elif m == FwPosCtrlMode.AUTO_LANDING_STRAIGHT:
            self._control_landing(stamp, dt, pos, vel, straight=True)
        elif m == FwPosCtrlMode.AUTO_LANDING_CIRCULAR:
            self._control_landing(stamp, dt, pos, vel, straight=False)
        elif m == FwPosCtrlMode.AUTO_TAKEOFF:
            self._control_takeoff(stamp, dt, pos, vel)
        elif m == FwPosCtrlMode.MANUAL_POSITION:
            self._control_manual(now_us, dt, pos, vel, position=True)
        elif m == FwPosCtrlMode.MANUAL_ALTITUDE:
            self._control_manual(now_us, dt, pos, vel, position=False)
        else:
            self.throttle_sp = min(self.throttle_sp, self._p["FW_THR_MAX"])
            self._roll_slew = self._roll
            return
        p = self._p
        if mode.flag_control_manual_enabled:
            lim = _radians(p["FW_R_LIM"])
            self.roll_sp = _clamp(self.roll_sp, -lim, lim)
            self.pitch_sp = _clamp(self.pitch_sp, _radians(p["FW_P_LIM_MIN"]), _radians(p["FW_P_LIM_MAX"]))
        if (mode.flag_control_position_enabled or mode.flag_control_velocity_enabled
                or mode.flag_control_acceleration_enabled or mode.flag_control_altitude_enabled
                or mode.flag_control_climb_rate_enabled):
            slew = _radians(p["FW_PN_R_SLEW_MAX"]) * dt
            if slew > 0.0:
                self.roll_sp = _clamp(self.roll_sp, self._roll_slew - slew, self._roll_slew + slew)
            self._roll_slew = self.roll_sp
            q = q_from_euler(self.roll_sp, self.pitch_sp, self.yaw_sp)
            self._att_sp_pub.publish(VehicleAttitudeSetpoint(now_us, q, (self.throttle_sp, 0.0, 0.0), 0.0))
            if m in _AUTO_PATH_MODES:
                self._publish_local_sp(now_us)

    # --- mode selection ------------------------------------------------------------------------

    def _set_control_mode(self, now_us: int) -> None:
        st, cm = self._status, self._control_mode
        if st.vehicle_type == VEHICLE_TYPE_ROTARY_WING and not getattr(st, "in_transition_mode", False):
            self.mode = FwPosCtrlMode.OTHER
            return
        previous = self.mode
        self._skip_takeoff_detection = False
        cur = self._triplet.current
        auto_pos = cm.flag_control_auto_enabled and cm.flag_control_position_enabled
        if ((auto_pos or cm.flag_control_offboard_enabled)
                and (self._curr_valid or (cur.type == SETPOINT_TYPE_IDLE and cur.valid))):
            if cur.type == SETPOINT_TYPE_TAKEOFF:
                self.mode = FwPosCtrlMode.AUTO_TAKEOFF
                if previous != FwPosCtrlMode.AUTO_TAKEOFF and not self._landed:
                    self._skip_takeoff_detection = True
            elif cur.type == SETPOINT_TYPE_LAND:
                self.mode = (FwPosCtrlMode.AUTO_LANDING_STRAIGHT if self._prev_valid
                             else FwPosCtrlMode.AUTO_LANDING_CIRCULAR)
            else:
                self.mode = FwPosCtrlMode.AUTO
        elif (cm.flag_control_auto_enabled and cm.flag_control_climb_rate_enabled and cm.flag_armed
              and not cm.flag_control_position_enabled):
            if previous not in (FwPosCtrlMode.AUTO_ALTITUDE, FwPosCtrlMode.AUTO_CLIMBRATE):
                self._time_fixed_bank_us = now_us
            if now_us - self._time_fixed_bank_us < self._p["FW_GPSF_LT"] * 1e6:
                if previous != FwPosCtrlMode.AUTO_ALTITUDE:
                    self._text(now_us, "Start loiter with fixed bank angle", Severity.CRITICAL)
                self.mode = FwPosCtrlMode.AUTO_ALTITUDE
            else:
                if previous != FwPosCtrlMode.AUTO_CLIMBRATE:
                    self._text(now_us, "Start descending", Severity.CRITICAL)
                self.mode = FwPosCtrlMode.AUTO_CLIMBRATE
        elif cm.flag_control_manual_enabled and cm.flag_control_position_enabled:
            if previous != FwPosCtrlMode.MANUAL_POSITION:
                self._hdg_hold_yaw = self._yaw
                self._hdg_hold_enabled = False
                self._yaw_lock = False
                self.roll_sp = self._manual.roll * _radians(self._p["FW_R_LIM"])
                self.yaw_sp = self._yaw
            self.mode = FwPosCtrlMode.MANUAL_POSITION
        elif cm.flag_control_manual_enabled and cm.flag_control_altitude_enabled:
            self.mode = FwPosCtrlMode.MANUAL_ALTITUDE
        else:
            self.mode = FwPosCtrlMode.OTHER

    # --- helpers -------------------------------------------------------------------------------

    def _text(self, now_us: int, text: str, severity: int = Severity.INFO) -> None:
        self._bus.publish(mavlink_log, MavlinkLog(now_us, text, severity))

    def _local(self, sp: PositionSetpoint) -> tuple[float, float]:
        key = (sp.lat, sp.lon)
        xy = self._local_cache.get(key)
        if xy is None:
            assert self._proj is not None
            if len(self._local_cache) > 8:
                self._local_cache.clear()
            xy = self._local_cache[key] = self._proj.project(sp.lat, sp.lon)
        return xy

    def _adapt_airspeed(self, dt: float, airspeed_sp: float, min_airspeed: float,
                        in_takeoff: bool = False) -> float:
        p = self._p
        a_max = p["FW_AIRSPD_MAX"]
        if not _isfinite(airspeed_sp) or airspeed_sp <= 1e-6:
            airspeed_sp = self._trim_airspeed()
        if not in_takeoff and self._body_vel_x < p["FW_GND_SPD_MIN"]:
            airspeed_sp += p["FW_GND_SPD_MIN"] - self._body_vel_x
        airspeed_sp = _clamp(airspeed_sp, min_airspeed, a_max)
        if not _isfinite(self._airspeed_slew):
            self._airspeed_slew = airspeed_sp
        if dt > 1e-6:
            step = ASPD_SP_SLEW_RATE * dt
            self._airspeed_slew = _clamp(airspeed_sp, self._airspeed_slew - step, self._airspeed_slew + step)
        self._airspeed_slew = _clamp(self._airspeed_slew, min_airspeed, a_max)
        return self._airspeed_slew

    def _set_npfg_speeds(self, target_airspeed: float) -> None:
        self.npfg.airspeed_nom = target_airspeed * self._eas2tas
        self.npfg.airspeed_max = self._p["FW_AIRSPD_MAX"] * self._eas2tas

    def _npfg_roll(self) -> float:
        lp = self._lp
        factor = NPFG.can_run((lp.vx, lp.vy), getattr(lp, "evh", 0.0), self._yaw, False)
        return factor * self.npfg.roll_setpoint

    def _tecs(self, dt: float, alt_sp: float, airspeed_sp: float, pitch_min: float, pitch_max: float,
              thr_min: float, thr_max: float, sink_max: float, climb_max: float,
              disable_underspeed: bool = False, hgt_rate_sp: float = NAN, gliding: bool = False,
              eas_min: float | None = None) -> None:
        self._tecs_running = True
        p = self._p
        off = _radians(p["FW_PSP_OFF"])
        self.altitude_sp = alt_sp
        self.airspeed_sp = airspeed_sp
        trim = self._trim_throttle(thr_min, thr_max, airspeed_sp)
        lp = self._lp
        pitch, thr = self.tecs.update(
            dt, self._alt, alt_sp, hgt_rate_sp, -lp.vz, self._airspeed_eas if self._airspeed_valid else NAN,
            airspeed_sp, self._pitch - off, eas_to_tas=self._eas2tas, speed_deriv_forward_m_s2=0.0,
            throttle_min=thr_min, throttle_max=thr_max, throttle_trim=trim, pitch_min_rad=pitch_min - off,
            pitch_max_rad=pitch_max - off, climb_rate_target_m_s=climb_max, sink_rate_target_m_s=sink_max,
            eas_min_m_s=eas_min if eas_min is not None else self._min_airspeed(self._load_factor()),
            eas_max_m_s=p["FW_AIRSPD_MAX"], load_factor=self._load_factor(),
            airspeed_enabled=self._airspeed_valid, underspeed_detection=not disable_underspeed,
            gliding=gliding)
        self._tecs_pitch, self._tecs_throttle = pitch, thr

    def _tecs_pitch_sp(self) -> float:
        off = _radians(self._p["FW_PSP_OFF"])
        return self._tecs_pitch + off if self._tecs_running else off

    def _tecs_thrust_sp(self) -> float:
        return min(self._tecs_throttle, 1.0) if self._tecs_running else 0.0

    def _limits(self) -> tuple[float, float, float, float, float, float]:
        p = self._p
        return (_radians(p["FW_P_LIM_MIN"]), _radians(p["FW_P_LIM_MAX"]), p["FW_THR_MIN"], p["FW_THR_MAX"],
                p["FW_T_SINK_R_SP"], p["FW_T_CLMB_R_SP"])

    def _constrain_roll_near_ground(self, roll: float, terrain_alt: float) -> float:
        p = self._p
        h = max(self._alt - (terrain_alt + p["FW_WING_HEIGHT"]), 0.0)
        lim = 2.0 * h / p["FW_WING_SPAN"]
        return _clamp(roll, -lim, lim)

    def _publish_local_sp(self, now_us: int) -> None:
        cp = self.npfg.closest_point_on_path
        alt = self._triplet.current.alt
        z = self._ref_alt - alt if _isfinite(alt) else NAN
        self._lpos_sp_pub.publish(VehicleLocalPositionSetpoint(
            now_us, cp[0], cp[1], z, thrust=(self.throttle_sp, 0.0, 0.0)))

    def _publish_orbit_status(self, now_us: int, sp: PositionSetpoint) -> None:
        """PX4 ``publishOrbitStatus``: the loiter as ``orbit_status`` (radius negative
        counter-clockwise; an unset radius is NAV_LOITER_RAD, unsigned, as PX4 sends it)."""
        r = sp.loiter_radius if _isfinite(sp.loiter_radius) else 0.0
        r = -r if sp.loiter_direction_counter_clockwise else r
        if abs(r) < 1e-6:
            r = self._p["NAV_LOITER_RAD"]
        self._orbit_pub.publish(OrbitStatus(now_us, r, 0, sp.lat, sp.lon, sp.alt,
                                            ORBIT_YAW_BEHAVIOUR_HOLD_FRONT_TANGENT_TO_CIRCLE))

    def _reset_takeoff_state(self) -> None:
        self.runway.reset()
        self.launch.reset()
        self._launch_detected = False
        self._takeoff_ground_alt = self._alt

    def _reset_landing_state(self) -> None:
        self._landing_started_us = 0
        self.flaring = False
        self._flare_start_us = 0

    def _flush_texts(self, now_us: int, texts: list[str]) -> None:
        for t in texts:
            self._text(now_us, t)
        texts.clear()

    @property
    def position_setpoint(self) -> PositionSetpoint:
        """The current setpoint being flown (the navigator's, or built from Offboard)."""
        return self._triplet.current

    @property
    def launch_state(self) -> int:
        return self.launch.state

    # --- auto ----------------------------------------------------------------------------------

    def _report_special(self, now_us: int) -> None:
        kind = self._special_kind
        if kind != self._reported_special:
            self._reported_special = kind
            if kind != FW_KIND_NONE:
                name = "glide" if self._special_gliding else SETPOINT_TYPE_NAMES[kind]
                self._text(now_us, f"doc-strict: fixed-wing {name} setpoint")

    def _handle_setpoint_type(self, cur: PositionSetpoint, pos: tuple[float, float]) -> int:
        cm = self._control_mode
        if not cm.flag_control_position_enabled and cm.flag_control_velocity_enabled:
            return SETPOINT_TYPE_VELOCITY
        t = cur.type
        if t == SETPOINT_TYPE_POSITION and self._curr_valid and _isfinite(cur.lat):
            acc_rad = self.npfg.switch_distance(500.0)
            wx, wy = self._local(cur)
            dist_xy = math.hypot(wx - pos[0], wy - pos[1])
            dist_z = abs(cur.alt - self._alt)
            if dist_z > self._p["NAV_FW_ALT_RAD"] and (
                    dist_xy < acc_rad or self.position_sp_type == SETPOINT_TYPE_LOITER):
                return SETPOINT_TYPE_LOITER
        return t

    def _control_auto(self, now_us: int, dt: float, pos: Vec2, vel: Vec2) -> None:
        trip = self._triplet
        cur = trip.current
        self._report_special(now_us)
        t = self._handle_setpoint_type(cur, pos)
        self.position_sp_type = t
        if t == SETPOINT_TYPE_LOITER or cur.type == SETPOINT_TYPE_LOITER:
            self._publish_orbit_status(now_us, cur)
        if t == SETPOINT_TYPE_IDLE:
            self.roll_sp = 0.0
            self.pitch_sp = _radians(self._p["FW_PSP_OFF"])
            self.yaw_sp = self._yaw
            self.throttle_sp = 0.0
            return
        if t == SETPOINT_TYPE_POSITION:
            self._control_auto_position(dt, pos, vel, trip.previous, cur)
        elif t == SETPOINT_TYPE_VELOCITY:
            self._control_auto_velocity(dt, pos, vel, cur)
        elif t == SETPOINT_TYPE_LOITER:
            self._control_auto_loiter(dt, pos, vel, trip.previous, cur)
        self.throttle_sp = min(self._p["FW_THR_IDLE"], 1.0) if self._landed else self._tecs_thrust_sp()
        self.pitch_sp = self._tecs_pitch_sp()

    def _thr_limits(self, cur: PositionSetpoint) -> tuple[float, float, bool]:
        if cur.gliding_enabled:
            return 0.0, 0.0, True
        return self._p["FW_THR_MIN"], self._p["FW_THR_MAX"], False

    def _control_auto_position(self, dt: float, pos: tuple[float, float], vel: tuple[float, float],
                               prev: PositionSetpoint, cur: PositionSetpoint) -> None:
        n = self.npfg
        acc_rad = n.switch_distance(500.0)
        thr_min, thr_max, gliding = self._thr_limits(cur)
        alt_sp = cur.alt if _isfinite(cur.alt) else self._alt
        curr_wp = self._local(cur) if _isfinite(cur.lat) else pos
        if self._prev_valid and prev.type in (SETPOINT_TYPE_POSITION, SETPOINT_TYPE_LOITER):
            prev_wp = self._local(prev)
            d_cp = math.hypot(curr_wp[0] - prev_wp[0], curr_wp[1] - prev_wp[1])
            lr = abs(cur.loiter_radius) if _isfinite(cur.loiter_radius) else 0.0
            r = max(acc_rad, lr)
            if d_cp > r:
                d_curr = math.hypot(curr_wp[0] - pos[0], curr_wp[1] - pos[1])
                self._min_sp_dist_xy = min(d_curr, self._min_sp_dist_xy, d_cp)
                if self._min_sp_dist_xy > r:
                    grad = -(cur.alt - prev.alt) / (d_cp - r)
                    a = prev.alt - grad * d_cp
                    alt_sp = a + grad * self._min_sp_dist_xy
        target = self._adapt_airspeed(dt, cur.cruising_speed, self._min_airspeed(self._load_factor()))
        self._set_npfg_speeds(target)
        wind = (0.0, 0.0)
        if self._control_mode.flag_control_offboard_enabled and _isfinite(cur.vx) and _isfinite(cur.vy):
            curvature = 1.0 / cur.loiter_radius if _isfinite(cur.loiter_radius) and cur.loiter_radius else 0.0
            n.navigate_path_tangent(pos, curr_wp, (cur.vx, cur.vy), vel, wind, curvature)
        elif self._prev_valid and prev.type != SETPOINT_TYPE_TAKEOFF:
            n.navigate_waypoints(self._local(prev), curr_wp, pos, vel, wind)
        else:
            n.navigate_waypoint(curr_wp, pos, vel, wind)
        self.roll_sp = self._npfg_roll()
        target = n.airspeed_ref / self._eas2tas
        self.yaw_sp = self._yaw
        pmin, pmax, _, _, sink, climb = self._limits()
        self._tecs(dt, alt_sp, target, pmin, pmax, thr_min, thr_max, sink, climb, gliding=gliding)

    def _control_auto_velocity(self, dt: float, pos: tuple[float, float], vel: tuple[float, float],
                               cur: PositionSetpoint) -> None:
        thr_min, thr_max, gliding = self._thr_limits(cur)
        bearing = math.atan2(cur.vy, cur.vx) if _isfinite(cur.vx) and _isfinite(cur.vy) else self._yaw
        target = self._adapt_airspeed(dt, cur.cruising_speed, self._min_airspeed(self._load_factor()))
        self._set_npfg_speeds(target)
        self.npfg.navigate_bearing(pos, bearing, vel, (0.0, 0.0))
        self.roll_sp = self._npfg_roll()
        target = self.npfg.airspeed_ref / self._eas2tas
        self.yaw_sp = self._yaw
        pmin, pmax, _, _, sink, climb = self._limits()
        alt_sp = cur.alt if _isfinite(cur.alt) else self._alt
        hrate = -cur.vz if _isfinite(cur.vz) else NAN
        self._tecs(dt, alt_sp, target, pmin, pmax, thr_min, thr_max, sink, climb, hgt_rate_sp=hrate,
                   gliding=gliding)

    def _control_auto_loiter(self, dt: float, pos: tuple[float, float], vel: tuple[float, float],
                             prev: PositionSetpoint, cur: PositionSetpoint) -> None:
        cs = cur.cruising_speed
        airspeed_sp = cs if _isfinite(cs) and cs > 1e-6 else -1.0
        thr_min, thr_max, gliding = self._thr_limits(cur)
        radius = cur.loiter_radius
        if not _isfinite(radius) or abs(radius) < 1e-6:
            radius = self._p["NAV_LOITER_RAD"]
        center = self._local(cur)
        nxt = self._triplet.next
        close = math.hypot(center[0] - pos[0], center[1] - pos[1]) < radius + self.npfg.switch_distance(500.0)
        if nxt.type == SETPOINT_TYPE_LAND and self._next_valid and close and self._p["FW_LND_EARLYCFG"]:
            airspeed_sp = self._p["FW_LND_AIRSPD"] if self._p["FW_LND_AIRSPD"] > 1e-6 else self._min_airspeed(
                self._load_factor())
        target = self._adapt_airspeed(dt, airspeed_sp, self._min_airspeed(self._load_factor()))
        self._set_npfg_speeds(target)
        self.npfg.navigate_loiter(center, pos, abs(radius), cur.loiter_direction_counter_clockwise, vel,
                                  (0.0, 0.0))
        self.roll_sp = self._npfg_roll()
        target = self.npfg.airspeed_ref / self._eas2tas
        self.yaw_sp = self._yaw
        pmin, pmax, _, _, sink, climb = self._limits()
        self._tecs(dt, cur.alt, target, pmin, pmax, thr_min, thr_max, sink, climb, gliding=gliding)

    def _control_fixed_bank(self, dt: float, hgt_rate_sp: float) -> None:
        pmin, pmax, thr_min, thr_max, sink, climb = self._limits()
        self._tecs(dt, self._alt, self._trim_airspeed(), pmin, pmax, thr_min, thr_max, sink, climb,
                   hgt_rate_sp=hgt_rate_sp)
        self.roll_sp = _radians(self._p["FW_GPSF_R"])
        self.yaw_sp = 0.0
        self.throttle_sp = thr_min if self._landed else min(self._tecs_thrust_sp(), thr_max)
        self.pitch_sp = self._tecs_pitch_sp()

    # --- takeoff -------------------------------------------------------------------------------

    def _control_takeoff(self, now_us: int, dt: float, pos: Vec2, vel: Vec2) -> None:
        p = self._p
        cm = self._control_mode
        if not cm.flag_armed:
            self._reset_takeoff_state()
        cur = self._triplet.current
        self._report_special(now_us)
        clearance_alt = cur.alt
        alt_sp = clearance_alt + CLEARANCE_ALTITUDE_BUFFER
        min_as = self._min_airspeed(self._load_factor())
        takeoff_as = p["FW_TKO_AIRSPD"] if p["FW_TKO_AIRSPD"] > 1e-6 else min_as
        adj_min = min(min_as, takeoff_as)
        wp = self._local(cur)
        pmin, pmax, thr_min, thr_max, sink, _ = self._limits()
        climb = p["FW_T_CLMB_MAX"]
        tko_pmin = _radians(p["FW_TKO_PITCH_MIN"])
        mission = self._status.nav_state == NavState.AUTO_MISSION
        n = self.npfg
        if p["RWTO_TKOFF"]:
            r = self.runway
            if not r.initialized:
                r.init(now_us, self._yaw, pos)
                self._takeoff_ground_alt = self._alt
                self._launch_yaw = self._yaw
                self._airspeed_slew = takeoff_as
                self._text(now_us, "Takeoff on runway")
            if self._skip_takeoff_detection:
                r.force_fly()
            r.update(now_us, takeoff_as, self._airspeed_eas if self._airspeed_valid else 0.0,
                     self._alt - self._takeoff_ground_alt, clearance_alt - self._takeoff_ground_alt)
            self._flush_texts(now_us, r.texts)
            if r.control_yaw():
                n.period = p["RWTO_NPFG_PERIOD"]
            bearing = self._launch_yaw
            if mission:
                bx, by = wp[0] - r.start_pos_ne[0], wp[1] - r.start_pos_ne[1]
                if math.hypot(bx, by) > 1e-6:
                    bearing = math.atan2(by, bx)
            target = self._adapt_airspeed(dt, takeoff_as, adj_min, in_takeoff=True)
            self._set_npfg_speeds(target)
            n.navigate_line_bearing(r.start_pos_ne, bearing, pos, vel, (0.0, 0.0))
            self.roll_sp = r.roll(self._npfg_roll())
            target = n.airspeed_ref / self._eas2tas
            self.yaw_sp = r.yaw(n.bearing)
            if r.reset_integrators():
                self._reset_integral = True
                self.tecs.reset_integrals()
            self._tecs(dt, alt_sp, target, r.min_pitch(tko_pmin, pmin, now_us), r.max_pitch(pmax, now_us),
                       thr_min, thr_max, sink, climb, eas_min=adj_min)
            self.pitch_sp = r.pitch(self._tecs_pitch_sp())
            self.throttle_sp = r.throttle(p["FW_THR_IDLE"], self._tecs_thrust_sp(), now_us)
        else:
            ld = self.launch
            if not self._skip_takeoff_detection and p["FW_LAUN_DETCN_ON"] and ld.state < STATE_FLYING:
                if cm.flag_armed:
                    ld.update(dt, self._body_accel_x)
            else:
                ld.force_fly()
            self._flush_texts(now_us, ld.texts)
            if not self._launch_detected and ld.state > STATE_WAITING_FOR_LAUNCH:
                self._launch_detected = True
                self._launch_pos = pos
                self._takeoff_ground_alt = self._alt
                self._launch_yaw = self._yaw
                self._airspeed_slew = takeoff_as
            bearing = self._launch_yaw
            if mission:
                bx, by = wp[0] - self._launch_pos[0], wp[1] - self._launch_pos[1]
                if math.hypot(bx, by) > 1e-6:
                    bearing = math.atan2(by, bx)
            if ld.state > STATE_WAITING_FOR_LAUNCH:
                target = self._adapt_airspeed(dt, takeoff_as, adj_min, in_takeoff=True)
                self._set_npfg_speeds(target)
                n.navigate_line_bearing(self._launch_pos, bearing, pos, vel, (0.0, 0.0))
                self.roll_sp = self._npfg_roll()
                target = n.airspeed_ref / self._eas2tas
                max_thr = p["FW_THR_IDLE"] if ld.state < STATE_FLYING else thr_max
                self._tecs(dt, alt_sp, target, tko_pmin, pmax, thr_min, max_thr, sink, climb, eas_min=adj_min)
                if ld.state < STATE_FLYING:
                    self.throttle_sp = p["FW_THR_IDLE"]
                else:
                    self.throttle_sp = min(p["FW_THR_IDLE"], 1.0) if self._landed else self._tecs_thrust_sp()
                self.pitch_sp = self._tecs_pitch_sp()
                self.yaw_sp = self._yaw
            else:
                self._reset_integral = True
                self.roll_sp = 0.0
                self.throttle_sp = p["FW_THR_IDLE"]
                self.pitch_sp = tko_pmin
                self.yaw_sp = self._yaw
        self.roll_sp = self._constrain_roll_near_ground(self.roll_sp, self._takeoff_ground_alt)

    # --- landing -------------------------------------------------------------------------------

    def _terrain_alt(self, land_alt: float) -> float:
        lp = self._lp
        if self._p["FW_LND_USETER"] > 0 and lp.dist_bottom_valid:
            return lp.ref_alt - lp.z - lp.dist_bottom
        return land_alt

    def _init_straight_landing(self, now_us: int, pos: tuple[float, float], land: tuple[float, float],
                               prev: PositionSetpoint, land_alt: float) -> None:
        if self._landing_started_us:
            return
        if self._prev_valid:
            rel = prev.alt - land_alt
            entrance = self._local(prev)
        else:
            rel = self._alt - land_alt
            entrance = pos
        self._approach_rel_alt = max(rel, 1e-6)
        vx, vy = land[0] - entrance[0], land[1] - entrance[1]
        dist = math.hypot(vx, vy)
        max_slope = math.tan(_radians(self._p["FW_LND_ANG"]))
        if dist <= 0.0 or self._approach_rel_alt / dist > max_slope:
            dist = self._approach_rel_alt / max_slope
        if vx * vx + vy * vy > 1e-6:
            n = math.hypot(vx, vy)
            self._approach_offset = (-vx / n * dist, -vy / n * dist)
        else:
            self._approach_offset = (math.cos(self._yaw) * dist, math.sin(self._yaw) * dist)
        self._landing_started_us = now_us

    def _control_landing(self, now_us: int, dt: float, pos: tuple[float, float], vel: tuple[float, float],
                         straight: bool) -> None:
        p = self._p
        cur, prev = self._triplet.current, self._triplet.previous
        self._report_special(now_us)
        min_as = self._min_airspeed(self._load_factor())
        airspeed_land = p["FW_LND_AIRSPD"] if p["FW_LND_AIRSPD"] > 1e-6 else min_as
        adj_min = min(min_as, airspeed_land)
        target = self._adapt_airspeed(dt, airspeed_land, adj_min)
        land = self._local(cur)
        pmin, pmax, thr_min, thr_max, sink_sp, climb_sp = self._limits()
        terrain = self._terrain_alt(cur.alt)
        n = self.npfg
        if straight:
            self._init_straight_landing(now_us, pos, land, prev, cur.alt)
            ox, oy = self._approach_offset
            on = math.hypot(ox, oy)
            ux, uy = (-ox / on, -oy / on) if on > 0.0 else (0.0, 0.0)
            along = -(ux * (pos[0] - land[0]) + uy * (pos[1] - land[1]))
            slope = self._approach_rel_alt / on if on > 0.0 else 0.0
            gs_rel = min(along * slope, self._approach_rel_alt)
            ref_alt = terrain if p["FW_LND_USETER"] == 2 else cur.alt
            alt_sp = ref_alt + gs_rel if self._alt > ref_alt + gs_rel else self._alt
            entrance = (land[0] + ox, land[1] + oy)
        else:
            if not self._landing_started_us:
                self._landing_started_us = now_us
            slope = _radians(p["FW_LND_ANG"])
            alt_sp = self._alt
            entrance = land
        radius = cur.loiter_radius if _isfinite(cur.loiter_radius) and abs(cur.loiter_radius) > 1e-6 \
            else p["NAV_LOITER_RAD"]
        flare_rel = max(p["FW_LND_FL_TIME"] * self._lp.vz, p["FW_LND_FLALT"])
        self._set_npfg_speeds(target)

        def lateral() -> None:
            if straight:
                n.navigate_line(entrance, land, pos, vel, (0.0, 0.0))
            else:
                n.navigate_loiter(land, pos, abs(radius), cur.loiter_direction_counter_clockwise, vel,
                                  (0.0, 0.0))

        if self._alt < terrain + flare_rel or self.flaring:
            if not self.flaring:
                self.flaring = True
                self._flare_start_us = now_us
                self._flare_hrate0 = -self._lp.vz
                self._flare_thr0 = self.throttle_sp
                self._text(now_us, "Landing, flaring")
            t = (now_us - self._flare_start_us) * 1e-6
            k = _clamp(t / p["FW_LND_FL_TIME"], 0.0, 1.0)
            n.period = k * p["RWTO_NPFG_PERIOD"] + (1.0 - k) * p["NPFG_PERIOD"]
            lateral()
            target = n.airspeed_ref / self._eas2tas
            self.roll_sp = self._npfg_roll()
            self.yaw_sp = n.bearing if straight else self._yaw
            ks = math.sqrt(k)
            hrate = ks * -p["FW_LND_FL_SINK"] + (1.0 - ks) * self._flare_hrate0
            fpmin = ks * _radians(p["FW_LND_FL_PMIN"]) + (1.0 - ks) * pmin
            fpmax = ks * _radians(p["FW_LND_FL_PMAX"]) + (1.0 - ks) * pmax
            if p["FW_LND_TD_TIME"] > 1e-6:
                td = max(p["FW_LND_TD_TIME"], p["FW_LND_FL_TIME"])
                kt = _clamp((t - td) / POST_TOUCHDOWN_CLAMP_TIME, 0.0, 1.0)
                psp = _radians(p["RWTO_PSP"])
                fpmax = kt * psp + (1.0 - kt) * fpmax
                fpmin = kt * psp + (1.0 - kt) * fpmin
            thr_max_f = ks * p["FW_THR_IDLE"] + (1.0 - ks) * thr_max
            self._tecs(dt, alt_sp, target, fpmin, fpmax, p["FW_THR_IDLE"], thr_max_f, sink_sp, climb_sp,
                       disable_underspeed=True, hgt_rate_sp=hrate, eas_min=adj_min)
            self.pitch_sp = self._tecs_pitch_sp()
            self.throttle_sp = k * self._tecs_thrust_sp() + (1.0 - k) * self._flare_thr0
        else:
            lateral()
            target = n.airspeed_ref / self._eas2tas
            self.roll_sp = self._npfg_roll()
            gs_sink = airspeed_land * slope / math.sqrt(slope * slope + 1.0)
            max_sink = min(max(gs_sink, sink_sp), p["FW_T_SINK_MAX"])
            self._tecs(dt, alt_sp, target, pmin, pmax, thr_min, thr_max, max_sink, climb_sp,
                       hgt_rate_sp=NAN if straight else -gs_sink, eas_min=adj_min)
            self.pitch_sp = self._tecs_pitch_sp()
            self.yaw_sp = self._yaw
            self.throttle_sp = p["FW_THR_IDLE"] if self._landed else self._tecs_thrust_sp()
        self.roll_sp = self._constrain_roll_near_ground(self.roll_sp, terrain)
        if not straight:
            self._publish_orbit_status(now_us, cur)

    # --- manual --------------------------------------------------------------------------------

    def _manual_height_rate(self, stick: float) -> float:
        factor = 1.0 - MANUAL_DEADBAND
        if stick > MANUAL_DEADBAND:
            return -(stick - MANUAL_DEADBAND) / factor * self._p["FW_T_SINK_R_SP"]
        if stick < -MANUAL_DEADBAND:
            return -(stick + MANUAL_DEADBAND) / factor * self._p["FW_T_CLMB_R_SP"]
        return 0.0

    def _manual_airspeed(self, stick: float) -> float:
        trim = self._trim_airspeed()
        lo, hi = self._min_airspeed(self._load_factor()), self._p["FW_AIRSPD_MAX"]
        if int(self._p["FW_POS_STK_CONF"]) & 2:
            return trim + stick * (trim - lo) if stick < 0.0 else trim + stick * (hi - trim)
        if _isfinite(self._commanded_manual_airspeed):
            return _clamp(self._commanded_manual_airspeed, lo, hi)
        return trim

    def _control_manual(self, now_us: int, dt: float, pos: tuple[float, float], vel: tuple[float, float],
                        position: bool) -> None:
        p = self._p
        if not self._completed_manual_takeoff:
            min_as = self._min_airspeed(self._load_factor())
            controllable = (not self._airspeed_valid) or self._airspeed_eas > min_as
            self._completed_manual_takeoff = not self._landed and controllable
        h_stick, a_stick = self._manual_sticks(now_us)
        airspeed = self._adapt_airspeed(dt, self._manual_airspeed(a_stick),
                                        self._min_airspeed(self._load_factor()),
                                        in_takeoff=not self._completed_manual_takeoff)
        hrate = self._manual_height_rate(h_stick)
        pmin, pmax, thr_min, thr_max, sink, climb = self._limits()
        if not self._completed_manual_takeoff:
            pmin = MIN_PITCH_DURING_MANUAL_TAKEOFF
        if self._landed and a_stick < THROTTLE_THRESH:
            thr_max = 0.0
        m = self._manual
        lim = _radians(p["FW_R_LIM"])
        centred = abs(m.roll) < HDG_HOLD_MAN_INPUT_THRESH and abs(m.yaw) < HDG_HOLD_MAN_INPUT_THRESH
        if position and centred:
            if abs(self._yawrate) < HDG_HOLD_YAWRATE_THRESH and not self._yaw_lock:
                self._yaw_lock = True
            if not self._completed_manual_takeoff:
                self._hdg_hold_enabled = False
                self._yaw_lock = True
            if self._yaw_lock:
                if not self._hdg_hold_enabled:
                    self._hdg_hold_enabled = True
                    self._hdg_hold_yaw = self._yaw
                    self._hdg_hold_pos = pos
                self._set_npfg_speeds(airspeed)
                self.npfg.navigate_line_bearing(self._hdg_hold_pos, self._hdg_hold_yaw, pos, vel, (0.0, 0.0))
                self.roll_sp = self._npfg_roll()
                airspeed = self.npfg.airspeed_ref / self._eas2tas
                self.yaw_sp = self._yaw
        self._tecs(dt, self._alt, airspeed, pmin, pmax, thr_min, thr_max, sink, climb, hgt_rate_sp=hrate)
        if not position or not self._yaw_lock or not centred:
            self._hdg_hold_enabled = False
            self._yaw_lock = False
            self.roll_sp = m.roll * lim
            self.yaw_sp = self._yaw
        self.throttle_sp = min(self._tecs_thrust_sp(), thr_max)
        self.pitch_sp = self._tecs_pitch_sp()


def _valid_global(sp: PositionSetpoint) -> bool:
    return _isfinite(sp.lat) and _isfinite(sp.lon) and _isfinite(sp.alt)
