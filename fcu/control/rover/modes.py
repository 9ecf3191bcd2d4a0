"""Setpoint generation of the rover modules per mode (PX4 v1.16 ``*DriveModes``: ManualMode,
AutoMode, OffboardMode of rover_differential / rover_ackermann / rover_mecanum).

Sticks: ``throttle`` drives forwards/backwards (centre = stop), ``roll`` steers (differential,
Ackermann) or drives sideways (mecanum, whose ``yaw`` stick steers).

* Manual: throttle → rover_throttle_setpoint, steering stick → rover_steering_setpoint
  (RD_/RM_YAW_STK_GAIN × superexpo(RO_YAW_EXPO, RO_YAW_SUPEXPO); Ackermann: the stick itself).
* Acro: throttle as Manual, steering stick → yaw rate (± RO_YAW_RATE_LIM, superexpo).
* Stabilized: as Acro (with RO_YAW_STICK_DZ) while the stick steers or the throttle is 0; else
  the heading at that moment is held (rover_attitude_setpoint).
* Position: throttle → speed (± RO_SPEED_LIM) with the yaw rate from the stick while it steers
  or the speed is 0; else the course at that moment is held by a position setpoint far ahead on
  that line (differential, Ackermann) or the heading is held (mecanum).
* Auto (Mission, RTL, Hold): ``position_setpoint_triplet`` → rover_position_setpoint (current
  waypoint, line from the previous one, the navigator's cruising speed, mecanum yaw); an invalid
  or idle current setpoint stops the rover.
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
from fcu.control.rover.control import FLT_EPSILON, deadzone, interpolate, superexpo, wrap_pi
from fcu.control.rover.state import RoverState
from fcu.msg.manual import ManualControlSetpoint
from fcu.msg.offboard import OffboardControlMode, TrajectorySetpoint
from fcu.msg.position_setpoint import SETPOINT_TYPE_IDLE, PositionSetpoint, PositionSetpointTriplet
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

    def reset(self) -> None:
        self.held_yaw = _NAN
        self.course = _NAN
        self.course_start = (_NAN, _NAN)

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
        standing = abs(m.throttle) < FLT_EPSILON and abs(ty) < FLT_EPSILON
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
        if self.kind == "mecanum":
            if self.held_yaw != self.held_yaw:
                self.held_yaw = state.yaw
            self._speed.publish(RoverSpeedSetpoint(now_us, sx, sy))
            self._att.publish(RoverAttitudeSetpoint(now_us, self.held_yaw))
            return
        pn, pe = state.pos_ned
        if self.course != self.course:
            self.course = state.yaw if sx > 0.0 else wrap_pi(state.yaw + math.pi)
            self.course_start = (pn, pe)
        sn, se = self.course_start
        cn, ce = math.cos(self.course), math.sin(self.course)
        along = (pn - sn) * cn + (pe - se) * ce
        ahead = max(along, 0.0) + 2.0 * p["PP_LOOKAHD_MAX"]
        target = (sn + ahead * cn, se + ahead * ce)
        self._pos.publish(RoverPositionSetpoint(now_us, target, self.course_start, sx, _NAN, _NAN))

    # -- auto and offboard ----------------------------------------------------------------------

    def auto(self, now_us: int, triplet: PositionSetpointTriplet | None, state: RoverState) -> None:
        cur = triplet.current if triplet is not None else None
        proj = state.projection
        if (cur is None or not cur.valid or cur.type == SETPOINT_TYPE_IDLE or proj is None
                or not (math.isfinite(cur.lat) and math.isfinite(cur.lon))):
            self.stop(now_us)
            return
        target = proj.project(cur.lat, cur.lon)
        prev: PositionSetpoint = triplet.previous  # type: ignore[union-attr]
        start = (proj.project(prev.lat, prev.lon) if prev.valid and math.isfinite(prev.lat)
                 and math.isfinite(prev.lon) else state.pos_ned)
        cruise = cur.cruising_speed if cur.cruising_speed > 0.0 else _NAN
        yaw = cur.yaw if self.kind == "mecanum" else _NAN
        self._pos.publish(RoverPositionSetpoint(now_us, target, start, cruise, _NAN, yaw))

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
