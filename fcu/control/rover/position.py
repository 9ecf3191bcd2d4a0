"""Position stage of the rover modules (PX4 v1.16 ``DifferentialPosControl``,
``AckermannPosControl``, ``MecanumPosControl``): rover_position_setpoint → rover_speed_setpoint
+ rover_attitude_setpoint.

Common: on each new setpoint the start of the tracked line is ``start_ned`` (NaN = the current
position), the arrival speed ``arrival_speed`` (NaN = 0), the cruise speed ``cruising_speed``
(NaN = RO_SPEED_LIM). While farther than NAV_ACC_RAD from the target (the target moved back by
NAV_ACC_RAD when arriving with speed), the speed is limited so that the vehicle can still brake
to the arrival speed with RO_DECEL_LIM and RO_JERK_LIM, and the bearing comes from pure pursuit
(PP_LOOKAHD_GAIN/MIN/MAX). At the target: speed 0 and the current heading held; once the
vehicle stands still there, the target becomes that position.

Per type:

* differential: heading = bearing (reversed when driving backwards); a heading error above
  RD_TRANS_DRV_TRN switches to turning on the spot (speed 0) until it falls below
  RD_TRANS_TRN_DRV; otherwise the speed is capped at RO_MAX_THR_SPEED·(1 − RO_SPEED_RED·|error|/π).
* ackermann: no turning on the spot; the speed reduction (on the bearing error) stops at
  RA_WHEEL_BASE·RO_YAW_RATE_LIM / tan(RA_MAX_STR_ANG), the speed that full steering needs for
  the yaw-rate limit.
* mecanum: holonomic: the speed vector along the bearing in body axes (x and y), the heading
  independent: the setpoint's ``yaw``, or the heading when the setpoint arrived.
"""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.control.rover.control import (
    FLT_EPSILON,
    constrain,
    max_speed_from_distance,
    pure_pursuit_bearing,
    sign,
    wrap_pi,
)
from fcu.control.rover.modes import ackermann_min_speed
from fcu.control.rover.state import RoverState
from fcu.msg.rover import RoverAttitudeSetpoint, RoverSpeedSetpoint
from fcu.msg.topics import rover_attitude_setpoint, rover_position_setpoint, rover_speed_setpoint
from fcu.params import Parameters

_NAN = math.nan
DRIVING, SPOT_TURNING = 0, 1


class PosControl:
    """The position stage; ``kind`` is "differential", "ackermann" or "mecanum"."""

    def __init__(self, bus: Bus, params: Parameters, kind: str) -> None:
        self._params = params
        self.kind = kind
        self._sub = bus.subscribe(rover_position_setpoint)
        self._speed_pub = bus.advertise(rover_speed_setpoint)
        self._att_pub = bus.advertise(rover_attitude_setpoint)
        self.target: tuple[float, float] = (_NAN, _NAN)
        self.start: tuple[float, float] = (_NAN, _NAN)
        self.cruising_speed = _NAN
        self.arrival_speed = 0.0
        self.yaw_setpoint = _NAN
        self.driving_state = DRIVING
        self.stopped = False
        self.acceptance_radius = _NAN
        """m; NaN = NAV_ACC_RAD (the Ackermann auto mode sets its corner-cutting radius)."""

    def refresh(self) -> None:
        pass


    def sanity(self) -> list[str]:
        return ["RO_SPEED_LIM"] if self._params["RO_SPEED_LIM"] < FLT_EPSILON else []

    def reset(self) -> None:
        self.target = (_NAN, _NAN)
        self.driving_state = DRIVING
        self.stopped = False

    def update(self, now_us: int, state: RoverState) -> None:
        p = self._params
        sp = self._sub.update()
        if sp is not None:
            sn, se = sp.start_ned
            self.start = (sn, se) if sn == sn and se == se else state.pos_ned
            self.arrival_speed = sp.arrival_speed if sp.arrival_speed == sp.arrival_speed else 0.0
            cs = sp.cruising_speed
            self.cruising_speed = cs if cs == cs else p["RO_SPEED_LIM"]
            self.target = sp.position_ned
            self.yaw_setpoint = sp.yaw if sp.yaw == sp.yaw else state.yaw
            self.stopped = False
        tn, te = self.target
        pn, pe = state.pos_ned
        if not (tn == tn and te == te and pn == pn and pe == pe):
            return
        acc_rad = self.acceptance_radius
        if acc_rad != acc_rad:
            acc_rad = p["NAV_ACC_RAD"]
        distance = math.hypot(tn - pn, te - pe)
        arrival = self.arrival_speed
        if arrival > FLT_EPSILON:
            distance -= acc_rad
        if distance <= acc_rad and arrival <= FLT_EPSILON:
            self._speed_pub.publish(RoverSpeedSetpoint(now_us, 0.0, 0.0 if self.kind == "mecanum" else _NAN))
            self._att_pub.publish(RoverAttitudeSetpoint(now_us, state.yaw))
            standing = math.hypot(*state.vel_body) <= p["RO_SPEED_TH"]
            if self.kind != "mecanum" and not self.stopped and standing:
                self.stopped = True
                self.target = state.pos_ned
            return
        cruise = self.cruising_speed
        speed = abs(cruise) if self.kind == "mecanum" else cruise
        jerk, decel = p["RO_JERK_LIM"], p["RO_DECEL_LIM"]
        if jerk > FLT_EPSILON and decel > FLT_EPSILON:
            speed = min(max_speed_from_distance(jerk, decel, distance, abs(arrival)), speed)
        if self.kind == "mecanum":
            speed = sign(cruise) * min(speed, p["RO_SPEED_LIM"]) if cruise != 0.0 else 0.0
        bearing = pure_pursuit_bearing(p["PP_LOOKAHD_GAIN"], p["PP_LOOKAHD_MAX"], p["PP_LOOKAHD_MIN"],
                                       self.target, self.start, state.pos_ned, abs(speed))
        if self.kind == "mecanum":
            bx, by = state.body_from_ned(speed * math.cos(bearing), speed * math.sin(bearing))
            self._speed_pub.publish(RoverSpeedSetpoint(now_us, bx, by))
            self._att_pub.publish(RoverAttitudeSetpoint(now_us, self.yaw_setpoint))
            return
        yaw = bearing if speed > -FLT_EPSILON else wrap_pi(bearing + math.pi)
        if self.kind == "differential":
            heading_error = wrap_pi(yaw - state.yaw)
            if self.driving_state == DRIVING and abs(heading_error) > p["RD_TRANS_DRV_TRN"]:
                self.driving_state = SPOT_TURNING
            elif self.driving_state == SPOT_TURNING and abs(heading_error) < p["RD_TRANS_TRN_DRV"]:
                self.driving_state = DRIVING
            min_speed = 0.0
        else:
            heading_error = wrap_pi(bearing - state.yaw)
            min_speed = ackermann_min_speed(p)
        if self.driving_state == SPOT_TURNING:
            speed = 0.0
        elif p["RO_SPEED_RED"] > FLT_EPSILON:
            reduction = constrain(p["RO_SPEED_RED"] * abs(heading_error) / math.pi, 0.0, 1.0)
            max_thr = p["RO_MAX_THR_SPEED"]
            cap = constrain(max_thr * (1.0 - reduction), min_speed, max_thr)
            speed = constrain(speed, -cap, cap)
        yaw = bearing if speed > -FLT_EPSILON else wrap_pi(bearing + math.pi)
        self._speed_pub.publish(RoverSpeedSetpoint(now_us, speed, _NAN))
        self._att_pub.publish(RoverAttitudeSetpoint(now_us, yaw))
