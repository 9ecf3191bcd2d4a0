"""Shared rover control pieces (PX4 v1.16 ``src/lib/rover_control`` RoverControl, ``lib/pid``,
``lib/slew_rate``, ``lib/pure_pursuit``, ``math::trajectory``), as plain-float functions.

Conventions: speeds m/s, angles rad (NED yaw, −π..π), rates rad/s, dt s; throttle and steering
normalised to [−1, 1]; NaN in = NaN out ("not controlled").
"""

from __future__ import annotations

import math

FLT_EPSILON = 1.1920929e-07
_PI = math.pi
_TWO_PI = 2.0 * math.pi


def wrap_pi(a: float) -> float:
    """``a`` wrapped into [−π, π)."""
    if -_PI <= a < _PI:
        return a
    return (a + _PI) % _TWO_PI - _PI


def constrain(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else (hi if v > hi else v)


def interpolate(v: float, x0: float, x1: float, y0: float, y1: float) -> float:
    """Linear map of ``v`` from [x0, x1] to [y0, y1], clamped to the ends (PX4 math::interpolate)."""
    if v <= x0:
        return y0
    if v >= x1:
        return y1
    return y0 + (v - x0) * (y1 - y0) / (x1 - x0)


def sign(v: float) -> float:
    return 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)


def deadzone(v: float, dz: float) -> float:
    """Stick deadzone: 0 inside ±dz, the rest rescaled to reach ±1 at ±1."""
    v = constrain(v, -1.0, 1.0)
    dz = constrain(dz, 0.0, 0.99)
    out = (v - sign(v) * dz) / (1.0 - dz)
    return out if abs(v) > dz else 0.0


def superexpo(v: float, e: float, g: float) -> float:
    """Stick curve: expo ``e`` (0 linear .. 1 cubic) then super-expo ``g`` (0 .. 0.99)."""
    v = constrain(v, -1.0, 1.0)
    e = constrain(e, 0.0, 1.0)
    g = constrain(g, 0.0, 0.99)
    x = (1.0 - e) * v + e * v * v * v
    return x * (1.0 - g) / (1.0 - abs(v) * g)


class Pid:
    """PI(D) on an error, output and integral clamped (PX4 ``lib/pid`` PID; D unused by rovers).

    ``update(feedback, dt)`` returns P·e + I (clamped to ±output_limit) with e = setpoint −
    feedback, then integrates e·I·dt (clamped to ±integral_limit; a non-finite result is dropped).
    """

    __slots__ = ("kp", "ki", "integral_limit", "output_limit", "setpoint", "integral")

    def __init__(self, kp: float = 0.0, ki: float = 0.0, integral_limit: float = 1.0,
                 output_limit: float = 1.0) -> None:
        self.kp = kp
        self.ki = ki
        self.integral_limit = integral_limit
        self.output_limit = output_limit
        self.setpoint = 0.0
        self.integral = 0.0

    def update(self, feedback: float, dt: float) -> float:
        e = self.setpoint - feedback
        out = self.kp * e + self.integral
        i = self.integral + self.ki * e * dt
        if math.isfinite(i):
            self.integral = constrain(i, -self.integral_limit, self.integral_limit)
        lim = self.output_limit
        return constrain(out, -lim, lim)

    def reset_integral(self) -> None:
        self.integral = 0.0


class SlewRate:
    """A value that moves towards its input by at most ``slew_rate``·dt per update."""

    __slots__ = ("slew_rate", "state")

    def __init__(self, slew_rate: float = 0.0, state: float = 0.0) -> None:
        self.slew_rate = slew_rate
        self.state = state

    def update(self, target: float, dt: float) -> float:
        step = self.slew_rate * dt
        d = target - self.state
        self.state += constrain(d, -step, step)
        return self.state

    def force(self, value: float) -> None:
        self.state = value


class SlewRateYaw(SlewRate):
    """:class:`SlewRate` for an angle: moves the short way round, result wrapped to ±π."""

    __slots__ = ()

    def update(self, target: float, dt: float) -> float:
        step = self.slew_rate * dt
        d = wrap_pi(target - self.state)
        self.state = wrap_pi(self.state + constrain(d, -step, step))
        return self.state


def _slew_towards(slew: SlewRate, rate: float, target: float, current: float, dt: float) -> None:
    """Slew ``slew`` to ``target`` at ``rate``, but never end further from ``current`` than the
    target itself is (then jump to the target)."""
    slew.slew_rate = rate
    slew.update(target, dt)
    if abs(slew.state - current) > abs(target - current):
        slew.force(target)


def throttle_control(slew: SlewRate, throttle_sp: float, current_throttle: float, accel_lim: float,
                     decel_lim: float, max_thr_speed: float, dt: float) -> float:
    """Throttle with RO_ACCEL_LIM / RO_DECEL_LIM applied as throttle slew rates (limit /
    RO_MAX_THR_SPEED per second) relative to the last motor command ``current_throttle``."""
    if not (math.isfinite(throttle_sp) and math.isfinite(current_throttle) and math.isfinite(dt)):
        return math.nan
    accelerating = ((throttle_sp * current_throttle >= 0.0 or decel_lim <= FLT_EPSILON)
                    and abs(throttle_sp) > abs(current_throttle))
    if accelerating and accel_lim > FLT_EPSILON and max_thr_speed > FLT_EPSILON:
        _slew_towards(slew, accel_lim / max_thr_speed, throttle_sp, current_throttle, dt)
    elif not accelerating and decel_lim > FLT_EPSILON and max_thr_speed > FLT_EPSILON:
        _slew_towards(slew, decel_lim / max_thr_speed, throttle_sp, current_throttle, dt)
    else:
        slew.force(throttle_sp)
    return slew.state


def attitude_control(slew: SlewRateYaw, pid: Pid, yaw_slew_rate: float, vehicle_yaw: float,
                     yaw_sp: float, dt: float) -> float:
    """Yaw-rate setpoint (rad/s) for a yaw setpoint: the setpoint slewed at ``yaw_slew_rate``
    (rad/s, ≤ 0 = off), then P on the wrapped yaw error."""
    if not (math.isfinite(yaw_sp) and math.isfinite(vehicle_yaw) and math.isfinite(dt)):
        return math.nan
    yaw_sp = wrap_pi(yaw_sp)
    vehicle_yaw = wrap_pi(vehicle_yaw)
    if yaw_slew_rate > FLT_EPSILON:
        slew.slew_rate = yaw_slew_rate
        slew.update(yaw_sp, dt)
        if abs(wrap_pi(slew.state - vehicle_yaw)) > abs(wrap_pi(yaw_sp - vehicle_yaw)):
            slew.force(yaw_sp)
    else:
        slew.force(yaw_sp)
    pid.setpoint = wrap_pi(slew.state - vehicle_yaw)
    return pid.update(0.0, dt)


def speed_control(slew: SlewRate, pid: Pid, speed_sp: float, vehicle_speed: float, accel_lim: float,
                  decel_lim: float, max_thr_speed: float, dt: float) -> float:
    """Normalised throttle for a speed setpoint: the setpoint slewed by RO_ACCEL_LIM /
    RO_DECEL_LIM, feed-forward speed / RO_MAX_THR_SPEED, plus PI on the speed error (integral
    reset while the slewed setpoint is 0); clamped to ±1."""
    if not (math.isfinite(speed_sp) and math.isfinite(vehicle_speed) and math.isfinite(dt)):
        return math.nan
    accelerating = ((speed_sp * vehicle_speed >= 0.0 or speed_sp * slew.state >= 0.0
                     or decel_lim <= FLT_EPSILON) and abs(speed_sp) >= abs(vehicle_speed))
    if accelerating and accel_lim > FLT_EPSILON:
        _slew_towards(slew, accel_lim, speed_sp, vehicle_speed, dt)
    elif not accelerating and decel_lim > FLT_EPSILON:
        _slew_towards(slew, decel_lim, speed_sp, vehicle_speed, dt)
    else:
        slew.force(speed_sp)
    sp = slew.state
    out = interpolate(sp, -max_thr_speed, max_thr_speed, -1.0, 1.0) if max_thr_speed > FLT_EPSILON else 0.0
    if abs(sp) > FLT_EPSILON:
        pid.setpoint = sp
        out += pid.update(vehicle_speed, dt)
    else:
        pid.reset_integral()
    return constrain(out, -1.0, 1.0)


def rate_control(slew: SlewRate, pid: Pid, yaw_rate_sp: float, vehicle_yaw_rate: float,
                 max_thr_speed: float, yaw_rate_corr: float, yaw_accel_lim: float, yaw_decel_lim: float,
                 wheel_track: float, dt: float) -> float:
    """Normalised left/right speed difference for a yaw-rate setpoint (differential, mecanum):
    the setpoint slewed by the yaw acceleration/deceleration limits (rad/s², ≤ 0 = off),
    feed-forward ω·track/2·RO_YAW_RATE_CORR mapped through RO_MAX_THR_SPEED, plus PI; ±1."""
    if abs(yaw_rate_sp) >= abs(vehicle_yaw_rate) and yaw_accel_lim > FLT_EPSILON:
        _slew_towards(slew, yaw_accel_lim, yaw_rate_sp, vehicle_yaw_rate, dt)
    elif abs(yaw_rate_sp) < abs(vehicle_yaw_rate) and yaw_decel_lim > FLT_EPSILON:
        _slew_towards(slew, yaw_decel_lim, yaw_rate_sp, vehicle_yaw_rate, dt)
    else:
        slew.force(yaw_rate_sp)
    sp = slew.state
    out = 0.0
    if wheel_track > FLT_EPSILON and max_thr_speed > FLT_EPSILON:
        out = interpolate(sp * wheel_track * 0.5 * yaw_rate_corr, -max_thr_speed, max_thr_speed, -1.0, 1.0)
    if abs(sp) > FLT_EPSILON:
        pid.setpoint = sp
        out += pid.update(vehicle_yaw_rate, dt)
    else:
        pid.reset_integral()
    return constrain(out, -1.0, 1.0)


def max_speed_from_distance(jerk: float, accel: float, distance: float, final_speed: float) -> float:
    """Largest speed (m/s) from which the vehicle can still slow to ``final_speed`` within
    ``distance`` (m) with deceleration ``accel`` and jerk ``jerk`` (PX4 math::trajectory)."""
    b = 4.0 * accel * accel / jerk
    c = -2.0 * accel * max(distance, 0.0) - final_speed * final_speed
    return max(0.5 * (-b + math.sqrt(b * b - 4.0 * c)), final_speed)


def pure_pursuit_bearing(lookahead_gain: float, lookahead_max: float, lookahead_min: float,
                         target_ned: tuple[float, float], start_ned: tuple[float, float],
                         pos_ned: tuple[float, float], speed: float) -> float:
    """Bearing (rad NED) to steer along the line start → target (PX4 ``PurePursuit``).

    Lookahead distance L = clamp(gain·|speed|, min, max). Within L of the target: straight at the
    target; further than L from the line: towards the nearest point on it; otherwise towards the
    point on the line, ahead of the vehicle, at distance L.
    """
    tn, te = target_ned
    sn, se = start_ned
    pn, pe = pos_ned
    if not all(math.isfinite(v) for v in (tn, te, pn, pe)):
        return math.nan
    la = constrain(lookahead_gain * abs(speed), lookahead_min, lookahead_max)
    dn, de = tn - pn, te - pe
    if not (math.isfinite(sn) and math.isfinite(se)) or math.hypot(dn, de) <= la:
        return math.atan2(de, dn)
    ln, le = tn - sn, te - se
    seg = math.hypot(ln, le)
    if seg < FLT_EPSILON:
        return math.atan2(de, dn)
    un, ue = ln / seg, le / seg
    along = (pn - sn) * un + (pe - se) * ue
    cn, ce = sn + along * un, se + along * ue
    cross = math.hypot(pn - cn, pe - ce)
    if cross >= la:
        return math.atan2(ce - pe, cn - pn)
    ahead = math.sqrt(la * la - cross * cross)
    return math.atan2(ce + ahead * ue - pe, cn + ahead * un - pn)
