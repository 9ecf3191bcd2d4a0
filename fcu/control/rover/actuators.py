"""Actuator stage of the rover modules (PX4 v1.16 ``DifferentialActControl``,
``AckermannActControl``, ``MecanumActControl``): rover_throttle_setpoint +
rover_steering_setpoint → ``actuator_motors`` (+ ``actuator_servos`` for Ackermann). PX4's rovers
do not go through control_allocator: these stages publish the actuator topics themselves.

Actuator layout (PX4's inverse kinematics; airframes 10048 / 10045 / 10049):

* differential: motor 0 = right wheel = throttle − steering, motor 1 = left wheel = throttle +
  steering; when |throttle| + |steering| > 1 the throttle gives way (yaw has priority).
* ackermann: motor 0 = drive throttle; servo 0 = steering, +1 = full right (RA_MAX_STR_ANG),
  slewed at RA_STR_RATE_LIM / RA_MAX_STR_ANG per second when both are set.
* mecanum: motors 0..3 = right front, left front, right back, left back:
  RF = x − y − s, LF = x + y + s, RB = x + y − s, LB = x − y + s (x forward, y right throttle,
  s steering); an infeasible (x, y) is scaled down along its direction to leave |s| room.

Throttle (per axis) is slewed by RO_ACCEL_LIM / RO_DECEL_LIM over RO_MAX_THR_SPEED relative to
the last published motor command. Motors beyond the type's count and servos beyond the first
are NaN (disarmed). ``reversible_flags`` = CA_R_REV. :meth:`ActControl.stop` publishes zero
commands (PX4 stopVehicle).
"""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.control.rover.control import FLT_EPSILON, SlewRate, sign, throttle_control
from fcu.control.rover.stages import StageClock
from fcu.msg.actuators import NUM_MOTORS, NUM_SERVOS, ActuatorMotors, ActuatorServos
from fcu.msg.topics import actuator_motors, actuator_servos, rover_steering_setpoint, rover_throttle_setpoint
from fcu.params import Parameters

_NAN = math.nan
_ZERO4 = (0.0, 0.0, 0.0, 0.0)
MOTOR_COUNT = {"differential": 2, "ackermann": 1, "mecanum": 4}
"""How many motors each rover type drives (actuator_motors.control[0:n])."""


def differential_mix(throttle: float, steering: float) -> tuple[float, float]:
    """(right, left) wheel commands for a throttle and a steering (wheel speed difference)."""
    excess = abs(throttle) + abs(steering) - 1.0
    if excess > 0.0:
        throttle -= sign(throttle) * excess
    return throttle - steering, throttle + steering


def mecanum_mix(x: float, y: float, steering: float) -> tuple[float, float, float, float]:
    """(right front, left front, right back, left back) for body x / y throttles and steering."""
    if abs(x) + abs(y) + abs(steering) > 1.0:
        theta = math.atan2(abs(y), abs(x))
        magnitude = (1.0 - abs(steering)) / (math.sin(theta) + math.cos(theta))
        scale = magnitude / math.hypot(x, y) if math.hypot(x, y) > 0.0 else 0.0
        x *= scale
        y *= scale
    return x - y - steering, x + y + steering, x + y - steering, x - y + steering


class ActControl:
    """The actuator stage of one rover type (``kind``: "differential", "ackermann", "mecanum")."""

    def __init__(self, bus: Bus, params: Parameters, kind: str) -> None:
        self._params = params
        self.kind = kind
        self.n_motors = MOTOR_COUNT[kind]
        self._throttle_sub = bus.subscribe(rover_throttle_setpoint)
        self._steering_sub = bus.subscribe(rover_steering_setpoint)
        self._motors_fb = bus.subscribe(actuator_motors)
        self._servos_fb = bus.subscribe(actuator_servos)
        self._motors_pub = bus.advertise(actuator_motors)
        self._servos_pub = bus.advertise(actuator_servos)
        self._clock = StageClock()
        self.throttle: tuple[float, float] = (_NAN, _NAN)
        self.steering = _NAN
        self.slew_x = SlewRate()
        self.slew_y = SlewRate()
        self.servo = SlewRate()

    def refresh(self) -> None:
        pass

    def sanity(self) -> list[str]:
        return []

    def reset(self) -> None:
        self.throttle = (_NAN, _NAN)
        self.steering = _NAN

    def _motors(self, now_us: int, values: tuple[float, ...]) -> None:
        control = values + (_NAN,) * (NUM_MOTORS - len(values))
        rev = int(self._params["CA_R_REV"]) if "CA_R_REV" in self._params else 0
        self._motors_pub.publish(ActuatorMotors(now_us, now_us, rev, control))

    def _servo(self, now_us: int, value: float) -> None:
        self._servos_pub.publish(ActuatorServos(now_us, now_us, (value,) + (_NAN,) * (NUM_SERVOS - 1)))

    def stop(self, now_us: int) -> None:
        self._motors(now_us, (0.0,) * self.n_motors)
        if self.kind == "ackermann":
            self._servo(now_us, 0.0)

    def update(self, now_us: int) -> None:
        dt = self._clock.dt(now_us)
        p = self._params
        t = self._throttle_sub.update()
        if t is not None:
            self.throttle = (t.throttle_body_x, t.throttle_body_y)
        s = self._steering_sub.update()
        if s is not None:
            self.steering = s.normalized_steering_setpoint
        accel, decel, max_thr = p["RO_ACCEL_LIM"], p["RO_DECEL_LIM"], p["RO_MAX_THR_SPEED"]
        tx, ty = self.throttle
        st = self.steering
        last = self._motors_fb.peek()
        c = last.control if last is not None else _ZERO4
        c0, c1, c2 = c[0], c[1], c[2]
        c0 = c0 if c0 == c0 else 0.0
        c1 = c1 if c1 == c1 else 0.0
        c2 = c2 if c2 == c2 else 0.0
        if self.kind == "differential":
            if tx == tx and st == st:
                ax = throttle_control(self.slew_x, tx, (c0 + c1) * 0.5, accel, decel, max_thr, dt)
                self._motors(now_us, differential_mix(ax, st))
        elif self.kind == "mecanum":
            if tx == tx and ty == ty and st == st:
                ax = throttle_control(self.slew_x, tx, (c0 + c1) * 0.5, accel, decel, max_thr, dt)
                ay = throttle_control(self.slew_y, ty, (c2 - c0) * 0.5, accel, decel, max_thr, dt)
                self._motors(now_us, mecanum_mix(ax, ay, st))
        else:
            if tx == tx:
                self._motors(now_us, (throttle_control(self.slew_x, tx, c0, accel, decel, max_thr, dt),))
            if st == st:
                self._servo(now_us, self._steer(st, dt))

    def _steer(self, steering: float, dt: float) -> float:
        p = self._params
        rate_lim, max_angle = p["RA_STR_RATE_LIM"], p["RA_MAX_STR_ANG"]
        servo = self.servo
        if rate_lim > FLT_EPSILON and max_angle > FLT_EPSILON:
            last = self._servos_fb.peek()
            current = last.control[0] if last is not None and last.control[0] == last.control[0] else 0.0
            if abs(servo.state - current) > abs(steering - current):
                servo.force(current)
            servo.slew_rate = math.radians(rate_lim) / max_angle
            servo.update(steering, dt)
        else:
            servo.force(steering)
        return servo.state
