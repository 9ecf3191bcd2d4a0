"""Attitude, rate and speed stages of the rover modules (PX4 v1.16 ``*AttControl``,
``*RateControl``, ``*SpeedControl`` of rover_differential / rover_ackermann / rover_mecanum).

Each stage keeps the last setpoint it received on its input topic (a NaN one switches it off)
and, while that is finite, publishes the setpoint of the stage below on every run:

* :class:`AttControl`: rover_attitude_setpoint → rover_rate_setpoint (all types).
* :class:`WheelRateControl`: rover_rate_setpoint → rover_steering_setpoint as a left/right wheel
  speed difference (differential: RD_WHEEL_TRACK, mecanum: RM_WHEEL_TRACK).
* :class:`AckermannRateControl`: rover_rate_setpoint → steering angle through the bicycle model.
* :class:`SpeedControl`: rover_speed_setpoint → rover_throttle_setpoint (body x; body y too for
  mecanum; differential lowers an infeasible speed to leave room for the steering).

``sanity()`` lists the parameters that keep a stage from working (PX4's runSanityChecks; the
module then stops the vehicle).
"""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.control.rover.control import (
    FLT_EPSILON,
    Pid,
    SlewRate,
    SlewRateYaw,
    attitude_control,
    constrain,
    interpolate,
    rate_control,
    sign,
    speed_control,
)
from fcu.control.rover.state import RoverState
from fcu.msg.rover import RoverRateSetpoint, RoverSteeringSetpoint, RoverThrottleSetpoint
from fcu.msg.topics import (
    actuator_motors,
    rover_attitude_setpoint,
    rover_rate_setpoint,
    rover_speed_setpoint,
    rover_steering_setpoint,
    rover_throttle_setpoint,
)
from fcu.params import Parameters

_NAN = math.nan
_DEG = math.pi / 180.0


class StageClock:
    """dt of a stage from its own previous run, clamped like PX4 (s)."""

    __slots__ = ("last_us", "max_s")

    def __init__(self, max_s: float = 0.01) -> None:
        self.last_us = 0
        self.max_s = max_s

    def dt(self, now_us: int) -> float:
        d = (now_us - self.last_us) * 1e-6 if self.last_us else self.max_s
        self.last_us = now_us
        return constrain(d, 0.001, self.max_s)


class AttControl:
    """Yaw → yaw rate: the yaw setpoint slewed at RO_YAW_RATE_LIM, P (RO_YAW_P) on the wrapped
    error, output clamped to ±RO_YAW_RATE_LIM (PX4 Differential/Ackermann/MecanumAttControl)."""

    def __init__(self, bus: Bus, params: Parameters) -> None:
        self._params = params
        self._sub = bus.subscribe(rover_attitude_setpoint)
        self._pub = bus.advertise(rover_rate_setpoint)
        self._clock = StageClock()
        self.yaw_setpoint = _NAN
        self.slew = SlewRateYaw()
        self.pid = Pid()
        self.max_yaw_rate = 0.0
        self.refresh()

    def refresh(self) -> None:
        p = self._params
        if p["RO_YAW_RATE_LIM"] > FLT_EPSILON:
            self.max_yaw_rate = p["RO_YAW_RATE_LIM"] * _DEG
        self.pid.kp = p["RO_YAW_P"]
        self.pid.ki = 0.0
        self.pid.integral_limit = self.pid.output_limit = self.max_yaw_rate
        self.slew.slew_rate = self.max_yaw_rate

    def sanity(self) -> list[str]:
        p = self._params
        return [n for n in ("RO_YAW_RATE_LIM", "RO_YAW_P") if p[n] < FLT_EPSILON]

    def reset(self) -> None:
        self.yaw_setpoint = _NAN
        self.pid.reset_integral()

    def update(self, now_us: int, state: RoverState) -> None:
        dt = self._clock.dt(now_us)
        sp = self._sub.update()
        if sp is not None:
            self.yaw_setpoint = sp.yaw_setpoint
        rate = attitude_control(self.slew, self.pid, self.max_yaw_rate, state.yaw, self.yaw_setpoint, dt)
        if rate == rate:
            m = self.max_yaw_rate
            self._pub.publish(RoverRateSetpoint(now_us, constrain(rate, -m, m)))


class _YawRateStage:
    """What both yaw-rate stages share: the held setpoint (rad/s, NaN = off), its PI and slew."""

    yaw_rate_setpoint: float
    pid: Pid
    slew: SlewRate

    def reset(self) -> None:
        self.yaw_rate_setpoint = _NAN
        self.pid.reset_integral()
        self.slew.force(0.0)


class WheelRateControl(_YawRateStage):
    """Yaw rate → normalised left/right wheel speed difference (PX4 DifferentialRateControl,
    MecanumRateControl): yaw rates below RO_YAW_RATE_TH count as 0, the setpoint is slewed by
    RO_YAW_ACCEL_LIM / RO_YAW_DECEL_LIM, feed-forward ω·track/2·RO_YAW_RATE_CORR over
    RO_MAX_THR_SPEED plus PI (RO_YAW_RATE_P/I).

    Args:
        track_param: "RD_WHEEL_TRACK" or "RM_WHEEL_TRACK".
    """

    def __init__(self, bus: Bus, params: Parameters, track_param: str) -> None:
        self._params = params
        self._track = track_param
        self._sub = bus.subscribe(rover_rate_setpoint)
        self._pub = bus.advertise(rover_steering_setpoint)
        self._clock = StageClock()
        self.yaw_rate_setpoint = _NAN
        self.slew = SlewRate()
        self.pid = Pid()
        self.refresh()

    def refresh(self) -> None:
        p = self._params
        self.pid.kp = p["RO_YAW_RATE_P"]
        self.pid.ki = p["RO_YAW_RATE_I"]

    def sanity(self) -> list[str]:
        p = self._params
        no_ff = p[self._track] < FLT_EPSILON or p["RO_MAX_THR_SPEED"] < FLT_EPSILON
        if no_ff and p["RO_YAW_RATE_P"] < FLT_EPSILON:
            return [self._track, "RO_MAX_THR_SPEED", "RO_YAW_RATE_P"]
        return []

    def update(self, now_us: int, state: RoverState) -> None:
        dt = self._clock.dt(now_us)
        p = self._params
        th = p["RO_YAW_RATE_TH"] * _DEG
        rate = state.yaw_rate if abs(state.yaw_rate) > th else 0.0
        sp = self._sub.update()
        if sp is not None:
            self.yaw_rate_setpoint = sp.yaw_rate_setpoint
        ysp = self.yaw_rate_setpoint
        if ysp != ysp:
            self.pid.reset_integral()
            return
        ysp = ysp if abs(ysp) > th else 0.0
        out = rate_control(self.slew, self.pid, ysp, rate, p["RO_MAX_THR_SPEED"], p["RO_YAW_RATE_CORR"],
                           p["RO_YAW_ACCEL_LIM"] * _DEG, p["RO_YAW_DECEL_LIM"] * _DEG, p[self._track], dt)
        self._pub.publish(RoverSteeringSetpoint(now_us, out))


class AckermannRateControl(_YawRateStage):
    """Yaw rate → normalised steering angle (PX4 AckermannRateControl).

    The forward speed is estimated from the motor command (control[0] × RO_MAX_THR_SPEED,
    0 below RO_SPEED_TH). At speed v the setpoint is limited to min(|v|·tan(RA_MAX_STR_ANG) /
    RA_WHEEL_BASE, RO_YAW_RATE_LIM), slewed by RO_YAW_ACCEL_LIM, turned into a steering angle
    atan(ω·L/v)·RO_YAW_RATE_CORR plus PI (forward driving only), and normalised by
    RA_MAX_STR_ANG. Standing still the steering is centred.
    """

    def __init__(self, bus: Bus, params: Parameters) -> None:
        self._params = params
        self._sub = bus.subscribe(rover_rate_setpoint)
        self._motors = bus.subscribe(actuator_motors)
        self._pub = bus.advertise(rover_steering_setpoint)
        self._clock = StageClock()
        self.yaw_rate_setpoint = _NAN
        self.estimated_speed = 0.0
        self.slew = SlewRate()
        self.pid = Pid()
        self.refresh()

    def refresh(self) -> None:
        p = self._params
        self.pid.kp = p["RO_YAW_RATE_P"]
        self.pid.ki = p["RO_YAW_RATE_I"]
        self.slew.slew_rate = p["RO_YAW_ACCEL_LIM"] * _DEG

    def sanity(self) -> list[str]:
        p = self._params
        return [n for n in ("RO_MAX_THR_SPEED", "RA_WHEEL_BASE", "RA_MAX_STR_ANG", "RO_YAW_RATE_LIM")
                if p[n] < FLT_EPSILON]

    def update(self, now_us: int, state: RoverState) -> None:
        dt = self._clock.dt(now_us)
        p = self._params
        th = p["RO_YAW_RATE_TH"] * _DEG
        rate = state.yaw_rate if abs(state.yaw_rate) > th else 0.0
        m = self._motors.update()
        if m is not None:
            c0 = m.control[0]
            v = interpolate(c0, -1.0, 1.0, -p["RO_MAX_THR_SPEED"], p["RO_MAX_THR_SPEED"]) if c0 == c0 else 0.0
            self.estimated_speed = v if abs(v) > p["RO_SPEED_TH"] else 0.0
        sp = self._sub.update()
        if sp is not None:
            self.yaw_rate_setpoint = sp.yaw_rate_setpoint
        ysp = self.yaw_rate_setpoint
        if ysp != ysp:
            return
        v = self.estimated_speed
        if abs(v) <= FLT_EPSILON:
            self.pid.reset_integral()
            self._pub.publish(RoverSteeringSetpoint(now_us, 0.0))
            return
        wheel_base = p["RA_WHEEL_BASE"]
        max_angle = p["RA_MAX_STR_ANG"]
        limit = min(abs(v) * math.tan(max_angle) / wheel_base, p["RO_YAW_RATE_LIM"] * _DEG)
        ysp = constrain(ysp, -limit, limit)
        slew = self.slew
        if p["RO_YAW_ACCEL_LIM"] > FLT_EPSILON:
            if abs(slew.state - rate) > abs(ysp - rate):
                slew.force(rate)
            slew.slew_rate = p["RO_YAW_ACCEL_LIM"] * _DEG
            slew.update(ysp, dt)
        else:
            slew.force(ysp)
        steering = math.atan(slew.state * wheel_base / v) * p["RO_YAW_RATE_CORR"]
        if v > FLT_EPSILON:
            self.pid.setpoint = slew.state
            steering += self.pid.update(rate, dt)
        normalized = interpolate(steering, -max_angle, max_angle, -1.0, 1.0)
        self._pub.publish(RoverSteeringSetpoint(now_us, normalized))


class SpeedControl:
    """Speed → throttle (PX4 Differential/Ackermann/MecanumSpeedControl) through
    :func:`fcu.control.rover.control.speed_control`, one PI per axis (RO_SPEED_P/I, integral and
    output limit 1). Setpoints are clamped to ±RO_SPEED_LIM; measured speeds below RO_SPEED_TH
    count as 0.

    Args:
        kind: "differential" (signed horizontal speed; an infeasible speed is lowered to leave
            |steering| of throttle room), "ackermann" (signed horizontal speed) or "mecanum"
            (body x and y separately).
    """

    def __init__(self, bus: Bus, params: Parameters, kind: str) -> None:
        self._params = params
        self.kind = kind
        self._sub = bus.subscribe(rover_speed_setpoint)
        self._steering = bus.subscribe(rover_steering_setpoint)
        self._pub = bus.advertise(rover_throttle_setpoint)
        self._clock = StageClock(5.0)
        self.speed_setpoint: tuple[float, float] = (_NAN, _NAN)
        self.steering = 0.0
        self.slew_x = SlewRate()
        self.slew_y = SlewRate()
        self.pid_x = Pid()
        self.pid_y = Pid()
        self.refresh()

    def refresh(self) -> None:
        p = self._params
        for pid in (self.pid_x, self.pid_y):
            pid.kp = p["RO_SPEED_P"]
            pid.ki = p["RO_SPEED_I"]

    def sanity(self) -> list[str]:
        p = self._params
        bad = ["RO_SPEED_LIM"] if p["RO_SPEED_LIM"] < FLT_EPSILON else []
        if p["RO_MAX_THR_SPEED"] < FLT_EPSILON and p["RO_SPEED_P"] < FLT_EPSILON:
            bad += ["RO_MAX_THR_SPEED", "RO_SPEED_P"]
        return bad

    def reset(self) -> None:
        self.speed_setpoint = (_NAN, _NAN)
        for pid in (self.pid_x, self.pid_y):
            pid.reset_integral()
        self.slew_x.force(0.0)
        self.slew_y.force(0.0)

    def update(self, now_us: int, state: RoverState) -> None:
        dt = self._clock.dt(now_us)
        p = self._params
        th = p["RO_SPEED_TH"]
        fwd, right = state.vel_body
        sp = self._sub.update()
        if sp is not None:
            self.speed_setpoint = (sp.speed_body_x, sp.speed_body_y)
        sx, sy = self.speed_setpoint
        if sx != sx:
            return
        lim = p["RO_SPEED_LIM"]
        max_thr = p["RO_MAX_THR_SPEED"]
        accel, decel = p["RO_ACCEL_LIM"], p["RO_DECEL_LIM"]
        sx = constrain(sx, -lim, lim)
        if self.kind == "mecanum":
            vx = fwd if abs(fwd) > th else 0.0
            vy = right if abs(right) > th else 0.0
            tx = speed_control(self.slew_x, self.pid_x, sx, vx, accel, decel, max_thr, dt)
            ty = 0.0
            if sy == sy:
                sy = constrain(sy, -lim, lim)
                ty = speed_control(self.slew_y, self.pid_y, sy, vy, accel, decel, max_thr, dt)
            self._pub.publish(RoverThrottleSetpoint(now_us, tx, ty))
            return
        norm = math.hypot(fwd, right)
        v = sign(fwd) * norm if norm > th else 0.0
        if self.kind == "differential":
            st = self._steering.peek()
            if st is not None and st.normalized_steering_setpoint == st.normalized_steering_setpoint:
                self.steering = st.normalized_steering_setpoint
            if max_thr > FLT_EPSILON:
                room = 1.0 - abs(self.steering)
                if abs(interpolate(sx, -max_thr, max_thr, -1.0, 1.0)) > room:
                    sx = interpolate(sign(sx) * room, -1.0, 1.0, -max_thr, max_thr)
        tx = speed_control(self.slew_x, self.pid_x, sx, v, accel, decel, max_thr, dt)
        self._pub.publish(RoverThrottleSetpoint(now_us, tx, 0.0))
