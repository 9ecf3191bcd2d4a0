"""Setpoint generation of the rover modules per mode (PX4 v1.16 ``*DriveModes``: ManualMode,
AutoMode, OffboardMode of rover_differential / rover_ackermann / rover_mecanum).

Sticks: ``throttle`` drives forwards/backwards (centre = stop), ``roll`` steers (differential,
Ackermann) or drives sideways (mecanum, whose ``yaw`` stick steers).

* Manual: throttle → rover_throttle_setpoint, steering stick → rover_steering_setpoint
  (RD_/RM_YAW_STK_GAIN × superexpo(RO_YAW_EXPO, RO_YAW_SUPEXPO); Ackermann: the stick itself).
* Acro: throttle as Manual, steering stick → yaw rate (± RO_YAW_RATE_LIM, superexpo).
* Stabilized: as Acro (with RO_YAW_STICK_DZ) while the stick steers (differential, Ackermann:
  or the throttle is 0); else the heading at that moment is held (rover_attitude_setpoint).
* Position: throttle (mecanum: and roll, sideways) → body speed (± RO_SPEED_LIM) with the yaw
  rate from the stick while it steers or the speed is 0; else an endless line is held: from the
  position where the stick was centred, along the heading (differential, Ackermann; reversed
  when backing up) or the NED direction of the speed vector (mecanum, a new line when it turns
  by more than RM_COURSE_CTL_TH, heading held), as a position setpoint PP_LOOKAHD_MAX beyond the
  vehicle's projection on it, arrival speed = the speed (no braking for it).
* Auto (Mission, RTL, Hold): each new ``position_setpoint_triplet`` → rover_position_setpoint:
  the current waypoint (invalid: the current position), the line from the previous one (invalid:
  from here), the navigator's cruising speed (≤ RO_SPEED_LIM, default RO_SPEED_LIM), mecanum yaw,
  and the arrival speed from the angle the path turns at the waypoint (0 before a stop, LAND or
  IDLE; RO_SPEED_RED's reduction for the turn); Ackermann widens the acceptance radius to cut
  corners (RA_ACC_RAD_MAX, RA_ACC_RAD_GAIN). No triplet yet: stop.
* Offboard (deprecated TrajectorySetpoint path; each new ``trajectory_setpoint``, by the first
  ``offboard_control_mode`` flag): position → RoverPositionSetpoint(x, y) (z ignored);
  velocity → speed |v_xy| + heading atan2(v_e, v_n) (differential, Ackermann), or the body-axis
  speed vector + heading atan2(v_e, v_n) (mecanum); attitude → heading ``yaw``; body_rate → yaw
  rate ``yawspeed`` (Ackermann: neither — no yaw setpoint). Mecanum decouples yaw: with the
  attitude flag set beside position or velocity, ``yaw`` is the heading. Acceleration is
  ignored. Direct rover setpoints published on the rover_* topics are used as they come (no
  trajectory_setpoint, no conversion).
* Any other mode: throttle 0, steering 0, the upper setpoints NaN (stop).
"""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.control.rover.control import FLT_EPSILON, constrain, deadzone, interpolate, superexpo, wrap_pi
from fcu.control.rover.state import RoverState
from fcu.geo import MapProjection
from fcu.msg.manual import ManualControlSetpoint
from fcu.msg.offboard import OffboardControlMode, TrajectorySetpoint
from fcu.msg.position_setpoint import (
    SETPOINT_TYPE_IDLE,
    SETPOINT_TYPE_LAND,
    PositionSetpoint,
    PositionSetpointTriplet,
)
from fcu.msg.rover import (
    RoverAttitudeSetpoint,
    RoverPositionSetpoint,
    RoverRateSetpoint,
    RoverSpeedSetpoint,
    RoverSteeringSetpoint,
    RoverThrottleSetpoint,
)
from fcu.msg.topics import (
    rover_attitude_setpoint,
    rover_position_setpoint,
    rover_rate_setpoint,
    rover_speed_setpoint,
    rover_steering_setpoint,
    rover_throttle_setpoint,
)
from fcu.params import Parameters

_NAN = math.nan
_DEG = math.pi / 180.0
_STOP_TYPES = (SETPOINT_TYPE_LAND, SETPOINT_TYPE_IDLE)


def _local(proj: MapProjection, sp: PositionSetpoint, fallback: tuple[float, float]) -> tuple[float, float]:
    """A triplet setpoint in the local frame (m), ``fallback`` if invalid or without lat/lon."""
    if sp.valid and math.isfinite(sp.lat) and math.isfinite(sp.lon):
        return proj.project(sp.lat, sp.lon)
    return fallback


def transition_angle(prev: tuple[float, float], cur: tuple[float, float], nxt: tuple[float, float]) -> float:
    """Angle (rad) at ``cur`` between the legs to ``prev`` and to ``nxt``: π = straight on,
    0 = turning back; NaN when a point is missing or two coincide."""
    ax, ay = prev[0] - cur[0], prev[1] - cur[1]
    bx, by = nxt[0] - cur[0], nxt[1] - cur[1]
    na, nb = math.hypot(ax, ay), math.hypot(bx, by)
    if not (na > FLT_EPSILON and nb > FLT_EPSILON):
        return _NAN
    return math.acos(constrain((ax * bx + ay * by) / (na * nb), -1.0, 1.0))


def _turn_reduction(p: Parameters, angle: float) -> float:
    """RO_SPEED_RED's speed reduction (0..1) for a path that turns by π − ``angle``."""
    return constrain(p["RO_SPEED_RED"] * (math.pi - angle) / math.pi, 0.0, 1.0)


def ackermann_min_speed(p: Parameters) -> float:
    """m/s at which full steering (RA_MAX_STR_ANG, RA_WHEEL_BASE) turns at RO_YAW_RATE_LIM."""
    tan_max = math.tan(p["RA_MAX_STR_ANG"])
    if tan_max < FLT_EPSILON:
        return 0.0
    return p["RA_WHEEL_BASE"] * math.radians(p["RO_YAW_RATE_LIM"]) / tan_max


def ackermann_acceptance_radius(angle: float, default: float, gain: float, maximum: float, wheel_base: float,
                                max_steer: float) -> float:
    """Corner-cutting acceptance radius (m): the distance from the corner at which a turn of
    the minimum radius L/sin(RA_MAX_STR_ANG) is tangent to both legs, × RA_ACC_RAD_GAIN, kept
    in [NAV_ACC_RAD, RA_ACC_RAD_MAX]."""
    if angle != angle or max_steer < FLT_EPSILON:
        return default
    half = angle / 2.0
    if math.tan(half) < FLT_EPSILON:
        return maximum
    radius = gain * (wheel_base / math.sin(max_steer)) / math.tan(half)
    return constrain(radius, default, maximum)


class DriveModes:
    """Publishes the rover setpoints a mode asks for; ``kind`` is "differential", "ackermann"
    or "mecanum"."""

    def __init__(self, bus: Bus, params: Parameters, kind: str) -> None:
        self._params = params
        self.kind = kind
        self._pos = bus.advertise(rover_position_setpoint)
        self._speed = bus.advertise(rover_speed_setpoint)
        self._att = bus.advertise(rover_attitude_setpoint)
        self._rate = bus.advertise(rover_rate_setpoint)
        self._throttle = bus.advertise(rover_throttle_setpoint)
        self._steering = bus.advertise(rover_steering_setpoint)
        self.held_yaw = _NAN
        self.course: float = _NAN
        self.course_start: tuple[float, float] = (_NAN, _NAN)
        self.acceptance_radius = _NAN
        """m, the Ackermann auto mode's corner-cutting acceptance radius (NaN = NAV_ACC_RAD)."""
        self._auto_pending = True

    def reset(self) -> None:
        self.held_yaw = _NAN
        self.course = _NAN
        self.course_start = (_NAN, _NAN)
        self.acceptance_radius = _NAN
        self._auto_pending = True

    # -- sticks ---------------------------------------------------------------------------------

    def _steer_stick(self, m: ManualControlSetpoint) -> float:
        return m.yaw if self.kind == "mecanum" else m.roll

    def _throttle_y(self, m: ManualControlSetpoint) -> float:
        return m.roll if self.kind == "mecanum" else 0.0

    def _stick_rate(self, stick: float, dz: float = 0.0) -> float:
        p = self._params
        return p["RO_YAW_RATE_LIM"] * _DEG * superexpo(deadzone(stick, dz) if dz else stick,
                                                        p["RO_YAW_EXPO"], p["RO_YAW_SUPEXPO"])

    def manual(self, now_us: int, m: ManualControlSetpoint) -> None:
        p = self._params
        stick = self._steer_stick(m)
        if self.kind == "ackermann":
            steering = stick
        else:
            gain = p["RM_YAW_STK_GAIN"] if self.kind == "mecanum" else p["RD_YAW_STK_GAIN"]
            steering = gain * superexpo(stick, p["RO_YAW_EXPO"], p["RO_YAW_SUPEXPO"])
        self._steering.publish(RoverSteeringSetpoint(now_us, steering))
        self._throttle.publish(RoverThrottleSetpoint(now_us, m.throttle, self._throttle_y(m)))

    def acro(self, now_us: int, m: ManualControlSetpoint) -> None:
        self._throttle.publish(RoverThrottleSetpoint(now_us, m.throttle, self._throttle_y(m)))
        self._rate.publish(RoverRateSetpoint(now_us, self._stick_rate(self._steer_stick(m))))

    def stabilized(self, now_us: int, m: ManualControlSetpoint, state: RoverState) -> None:
        ty = self._throttle_y(m)
        self._throttle.publish(RoverThrottleSetpoint(now_us, m.throttle, ty))
        stick = self._steer_stick(m)
        standing = self.kind != "mecanum" and abs(m.throttle) < FLT_EPSILON
        if abs(stick) > FLT_EPSILON or standing:
            self.held_yaw = _NAN
            rate = self._stick_rate(stick, self._params["RO_YAW_STICK_DZ"])
            self._rate.publish(RoverRateSetpoint(now_us, rate))
            self._att.publish(RoverAttitudeSetpoint(now_us, _NAN))
            return
        if self.held_yaw != self.held_yaw:
            self.held_yaw = state.yaw
        self._att.publish(RoverAttitudeSetpoint(now_us, self.held_yaw))

    def position(self, now_us: int, m: ManualControlSetpoint, state: RoverState) -> None:
        p = self._params
        lim = p["RO_SPEED_LIM"]
        sx = interpolate(m.throttle, -1.0, 1.0, -lim, lim)
        sy = interpolate(m.roll, -1.0, 1.0, -lim, lim) if self.kind == "mecanum" else _NAN
        stick = self._steer_stick(m)
        moving = abs(sx) > FLT_EPSILON or (sy == sy and abs(sy) > FLT_EPSILON)
        if abs(stick) > FLT_EPSILON or not moving:
            self.course = _NAN
            self.held_yaw = _NAN
            self._speed.publish(RoverSpeedSetpoint(now_us, sx, sy))
            self._rate.publish(RoverRateSetpoint(now_us, self._stick_rate(stick, p["RO_YAW_STICK_DZ"])))
            self._att.publish(RoverAttitudeSetpoint(now_us, _NAN))
            self._pos.publish(RoverPositionSetpoint(now_us))
            return
        pn, pe = state.pos_ned
        if self.kind == "mecanum":
            vn, ve = state.ned_from_body(sx, sy)
            speed = math.hypot(vn, ve)
            course = math.atan2(ve, vn)
            if self.course == self.course and abs(wrap_pi(course - self.course)) > p["RM_COURSE_CTL_TH"]:
                self.held_yaw = _NAN
            if self.held_yaw != self.held_yaw:
                self.held_yaw = state.yaw
                self.course = course
                self.course_start = (pn, pe)
            yaw = self.held_yaw
        else:
            speed = sx
            if self.course != self.course:
                self.course = state.yaw if sx > 0.0 else wrap_pi(state.yaw + math.pi)
                self.course_start = (pn, pe)
            yaw = _NAN
        sn, se = self.course_start
        cn, ce = math.cos(self.course), math.sin(self.course)
        ahead = abs((pn - sn) * cn + (pe - se) * ce) + p["PP_LOOKAHD_MAX"]
        target = (sn + ahead * cn, se + ahead * ce)
        self._pos.publish(RoverPositionSetpoint(now_us, target, self.course_start, speed, abs(speed), yaw))

    # -- auto and offboard ----------------------------------------------------------------------

    def auto(self, now_us: int, triplet: PositionSetpointTriplet | None, state: RoverState,
             updated: bool) -> None:
        """Position setpoint from the navigator's triplet, on each new triplet (and once after a
        reset); no triplet yet: stop."""
        if triplet is None or state.projection is None:
            self.stop(now_us)
            return
        if not (updated or self._auto_pending):
            return
        self._auto_pending = False
        p = self._params
        proj = state.projection
        here = state.pos_ned
        cur, prev, nxt = triplet.current, triplet.previous, triplet.next
        target = _local(proj, cur, here)
        start = _local(proj, prev, here)
        following = _local(proj, nxt, (_NAN, _NAN))
        angle = transition_angle(start, target, following)
        lim = p["RO_SPEED_LIM"]
        cruise = min(cur.cruising_speed, lim) if cur.cruising_speed > 0.0 else lim
        self.acceptance_radius = _NAN
        if self.kind == "ackermann":
            arrival = self._ackermann_arrival(cruise, angle, cur.type)
            if p["RA_ACC_RAD_MAX"] >= p["NAV_ACC_RAD"]:
                self.acceptance_radius = ackermann_acceptance_radius(
                    angle, p["NAV_ACC_RAD"], p["RA_ACC_RAD_GAIN"], p["RA_ACC_RAD_MAX"], p["RA_WHEEL_BASE"],
                    p["RA_MAX_STR_ANG"])
        else:
            arrival = self._arrival(cruise, angle, cur.type)
        yaw = cur.yaw if self.kind == "mecanum" and math.isfinite(cur.yaw) else _NAN
        self._pos.publish(RoverPositionSetpoint(now_us, target, start, cruise, arrival, yaw))

    def _arrival(self, cruise: float, angle: float, wp_type: int) -> float:
        """Speed at the waypoint (differential, mecanum): 0 before a stop or (differential) a
        turn sharper than RD_TRANS_DRV_TRN, else RO_SPEED_LIM reduced by RO_SPEED_RED for the
        turn, else the cruise speed."""
        p = self._params
        sharp = self.kind == "differential" and angle < math.pi - p["RD_TRANS_DRV_TRN"]
        if angle != angle or sharp or wp_type in _STOP_TYPES:
            return 0.0
        if p["RO_SPEED_RED"] > FLT_EPSILON:
            return p["RO_SPEED_LIM"] * (1.0 - _turn_reduction(p, angle))
        return cruise

    def _ackermann_arrival(self, cruise: float, angle: float, wp_type: int) -> float:
        """Ackermann: 0 before a stop, else RO_MAX_THR_SPEED reduced for the turn, kept between
        the minimum turning speed and the cruise speed."""
        p = self._params
        if angle != angle or wp_type in _STOP_TYPES:
            return 0.0
        if p["RO_SPEED_RED"] > FLT_EPSILON:
            reduced = p["RO_MAX_THR_SPEED"] * (1.0 - _turn_reduction(p, angle))
            return constrain(reduced, ackermann_min_speed(p), cruise)
        return cruise

    def offboard(self, now_us: int, ocm: OffboardControlMode | None, traj: TrajectorySetpoint,
                 state: RoverState) -> None:
        if ocm is None:
            return
        kind = self.kind
        decouple = kind == "mecanum" and ocm.attitude
        if ocm.position:
            north, east = traj.position_ned[0], traj.position_ned[1]
            yaw = traj.yaw if decouple else _NAN
            self._pos.publish(RoverPositionSetpoint(now_us, (north, east), yaw=yaw))
        elif ocm.velocity:
            vn, ve = traj.velocity_ned[0], traj.velocity_ned[1]
            if kind == "mecanum":
                bx, by = state.body_from_ned(vn, ve)
                self._speed.publish(RoverSpeedSetpoint(now_us, bx, by))
            else:
                self._speed.publish(RoverSpeedSetpoint(now_us, math.hypot(vn, ve)))
            self._att.publish(RoverAttitudeSetpoint(now_us, math.atan2(ve, vn)))
        elif kind != "ackermann":
            if ocm.attitude:
                self._att.publish(RoverAttitudeSetpoint(now_us, traj.yaw))
            elif ocm.body_rate:
                self._rate.publish(RoverRateSetpoint(now_us, traj.yawspeed))
            return
        if decouple:
            self._att.publish(RoverAttitudeSetpoint(now_us, traj.yaw))

    def stop(self, now_us: int) -> None:
        self._pos.publish(RoverPositionSetpoint(now_us))
        self._speed.publish(RoverSpeedSetpoint(now_us))
        self._att.publish(RoverAttitudeSetpoint(now_us))
        self._rate.publish(RoverRateSetpoint(now_us))
        self._throttle.publish(RoverThrottleSetpoint(now_us, 0.0, 0.0))
        self._steering.publish(RoverSteeringSetpoint(now_us, 0.0))
