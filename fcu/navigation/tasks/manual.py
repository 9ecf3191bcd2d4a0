"""Stick-driven modes (multicopter): Position and Altitude (PX4 ``FlightTaskManualPosition`` /
``FlightTaskManualAltitude``), Stabilized (``mc_att_control``'s stick → attitude) and Acro
(``mc_rate_control``'s stick → body rates).

Without a valid manual_control_setpoint the sticks count as centred, so POSCTL holds position,
ALTCTL holds altitude with level attitude, STAB holds level at hover thrust (the safe behaviour
of a mode fallback without RC) and ACRO commands zero rates at zero thrust (PX4 lets no vehicle
without manual control into Acro).

Stick conventions: roll right +, pitch forward +, yaw right +, throttle −1..1 (0 = centre).
PX4's shaping (``Sticks.cpp``, ``lib/mathlib/math/Functions.hpp``): ``expo_deadzone(x, e, dz)``
= expo(deadzone(x, dz), e) with expo(x, e) = (1 − e)·x + e·x³, deadzone MPC_HOLD_DZ;
horizontal MPC_XY_MAN_EXPO, vertical MPC_Z_MAN_EXPO, yaw MPC_YAW_EXPO. Acro uses
``superexpo(x, e, g)`` = expo(x, e)·(1 − g)/(1 − |x|·g) with MC_ACRO_EXPO(_Y) and
MC_ACRO_SUPEXPO(Y).

- Position: horizontal velocity = stick·MPC_VEL_MANUAL in the heading frame, slewed at
  MPC_ACC_HOR; centred sticks brake at MPC_ACC_HOR, then lock the position where it stopped.
  Vertical: climb rate = stick·MPC_Z_VEL_MAX_UP/DN, centred → altitude lock. Yaw rate =
  stick·MPC_MAN_Y_MAX, centred → heading lock.
- Altitude: horizontal sticks → tilt up to MPC_MAN_TILT_MAX as an acceleration setpoint
  (g·tan(tilt)), vertical and yaw as Position.
- Stabilized: attitude setpoint q = yaw(ψ_sp)·axis-angle(roll·tilt_max, −pitch·tilt_max) with
  the tilt vector limited to MPC_MAN_TILT_MAX; ψ_sp integrates the yaw-rate stick (reset to
  the heading while landed); thrust from the throttle curve: MPC_THR_CURVE 0 → piecewise
  linear through (−1, MPC_MANTHR_MIN), (0, MPC_THR_HOVER), (1, MPC_THR_MAX), 1 → linear
  MPC_MANTHR_MIN..MPC_THR_MAX; the minimum is 0 while landed.
- Acro: body rates = superexpo(roll, −pitch, yaw)·(MC_ACRO_R_MAX, P_MAX, Y_MAX) deg/s, thrust
  = (throttle + 1)/2 straight to the rate controller.
"""

from __future__ import annotations

import math

from fcu.msg.offboard import TrajectorySetpoint, VehicleAttitudeSetpoint, VehicleRatesSetpoint
from fcu.navigation.tasks.base import NAN, FlightTask, TaskState

G = 9.80665


def deadzone(x: float, dz: float) -> float:
    """Stick value with a centre deadzone, rescaled to stay in [-1, 1] (PX4 ``math::deadzone``)."""
    x = max(-1.0, min(1.0, x))
    if abs(x) <= dz:
        return 0.0
    return math.copysign((abs(x) - dz) / (1.0 - dz), x) if dz < 1.0 else 0.0


def expo(x: float, e: float) -> float:
    x = max(-1.0, min(1.0, x))
    e = max(0.0, min(1.0, e))
    return (1.0 - e) * x + e * x * x * x


def expo_deadzone(x: float, e: float, dz: float) -> float:
    return expo(deadzone(x, dz), e)


def superexpo(x: float, e: float, g: float) -> float:
    x = max(-1.0, min(1.0, x))
    g = max(0.0, min(0.99, g))
    return expo(x, e) * (1.0 - g) / (1.0 - abs(x) * g)


def _sticks(state: TaskState) -> tuple[float, float, float, float]:
    """(roll, pitch, yaw, throttle) after PX4's deadzone + expo; zeros without manual control."""
    m = state.manual
    if m is None or not m.valid:
        return 0.0, 0.0, 0.0, 0.0
    p = state.param
    dz = float(p("MPC_HOLD_DZ"))
    xy = float(p("MPC_XY_MAN_EXPO"))
    return (expo_deadzone(m.roll, xy, dz), expo_deadzone(m.pitch, xy, dz),
            expo_deadzone(m.yaw, float(p("MPC_YAW_EXPO")), dz),
            expo_deadzone(m.throttle, float(p("MPC_Z_MAN_EXPO")), dz))


def stabilized_attitude(roll_rad: float, pitch_rad: float, yaw: float) -> tuple[float, float, float, float]:
    """q = yaw rotation · axis-angle (roll_rad, pitch_rad, 0) (PX4's Stabilized construction)."""
    angle = math.hypot(roll_rad, pitch_rad)
    if angle > 1e-9:
        s = math.sin(angle / 2) / angle
        rw, rx, ry = math.cos(angle / 2), roll_rad * s, pitch_rad * s
    else:
        rw, rx, ry = 1.0, 0.0, 0.0
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    # (cy, 0, 0, sy) · (rw, rx, ry, 0)
    return (cy * rw, cy * rx - sy * ry, cy * ry + sy * rx, sy * rw)


def throttle_curve(throttle: float, state: TaskState) -> float:
    """Stabilized collective thrust (0..1) for a throttle stick in −1..1."""
    p = state.param
    t_min = 0.0 if state.landed else float(p("MPC_MANTHR_MIN"))
    t_max = float(p("MPC_THR_MAX"))
    x = max(-1.0, min(1.0, throttle))
    if int(p("MPC_THR_CURVE")) == 1:
        return t_min + (x + 1.0) * 0.5 * (t_max - t_min)
    hover = float(p("MPC_THR_HOVER"))
    return t_min + (x + 1.0) * (hover - t_min) if x < 0.0 else hover + x * (t_max - hover)


def _wrap_pi(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class _StickTask(FlightTask):
    def __init__(self) -> None:
        super().__init__()
        self._z_lock = NAN
        self._yaw_lock = NAN

    def activate(self, now_us: int, state: TaskState) -> None:
        super().activate(now_us, state)
        self._z_lock = NAN
        self._yaw_lock = NAN

    def _vertical(self, state: TaskState, throttle: float) -> tuple[float, float]:
        """(z position, z velocity) setpoint, m and m/s NED."""
        if throttle == 0.0:
            if not math.isfinite(self._z_lock):
                self._z_lock = state.lpos.z
            return self._z_lock, 0.0
        self._z_lock = NAN
        vmax = float(state.param("MPC_Z_VEL_MAX_UP" if throttle > 0 else "MPC_Z_VEL_MAX_DN"))
        return NAN, -throttle * vmax

    def _heading(self, state: TaskState, yaw_stick: float) -> tuple[float, float]:
        """(yaw, yawspeed) setpoint, rad and rad/s."""
        if yaw_stick == 0.0:
            if not math.isfinite(self._yaw_lock):
                self._yaw_lock = state.lpos.heading
            return self._yaw_lock, 0.0
        self._yaw_lock = NAN
        return NAN, yaw_stick * math.radians(float(state.param("MPC_MAN_Y_MAX")))


class ManualPosition(_StickTask):
    """POSCTL: sticks → horizontal velocity (MPC_VEL_MANUAL) reached with at most MPC_ACC_HOR
    (the slew is the acceleration feed-forward);
    centred sticks brake at MPC_ACC_HOR and lock the position once the velocity setpoint is
    zero (PX4's acceleration-based Position mode brakes, then holds where it stopped);
    vertical and yaw as :class:`_StickTask`."""

    def __init__(self) -> None:
        super().__init__()
        self._xy_lock: tuple[float, float] | None = None
        self._vel_xy = (0.0, 0.0)
        self._last_us = 0

    def activate(self, now_us: int, state: TaskState) -> None:
        super().activate(now_us, state)
        self._xy_lock = None
        lp = state.lpos
        self._vel_xy = (lp.vx, lp.vy) if lp.v_xy_valid else (0.0, 0.0)
        self._last_us = now_us

    def update(self, now_us: int, state: TaskState) -> TrajectorySetpoint:
        roll, pitch, yaw_s, thr = _sticks(state)
        lp = state.lpos
        dt = max(0.0, min(0.1, (now_us - self._last_us) * 1e-6))
        self._last_us = now_us
        if roll == 0.0 and pitch == 0.0 and self._vel_xy == (0.0, 0.0):
            if self._xy_lock is None:
                self._xy_lock = (lp.x, lp.y)
            px, py, vx, vy = self._xy_lock[0], self._xy_lock[1], 0.0, 0.0
            ax = ay = NAN
        else:
            self._xy_lock = None
            vmax = float(state.param("MPC_VEL_MANUAL"))
            c, s = math.cos(lp.heading), math.sin(lp.heading)
            bx, by = pitch * vmax, roll * vmax
            tx, ty = c * bx - s * by, s * bx + c * by
            vx0, vy0 = self._vel_xy
            dx, dy = tx - vx0, ty - vy0
            step = float(state.param("MPC_ACC_HOR")) * dt
            d = math.hypot(dx, dy)
            if d > step:
                vx, vy = vx0 + dx * step / d, vy0 + dy * step / d
            else:
                vx, vy = tx, ty
            self._vel_xy = (vx, vy)
            ax, ay = ((vx - vx0) / dt, (vy - vy0) / dt) if dt > 0.0 else (0.0, 0.0)
            px = py = NAN
        pz, vz = self._vertical(state, thr)
        yaw, yawspeed = self._heading(state, yaw_s)
        return TrajectorySetpoint(
            timestamp_us=now_us,
            position_ned=(px, py, pz),
            velocity_ned=(vx, vy, vz),
            acceleration_ned=(ax, ay, NAN),
            yaw=yaw,
            yawspeed=yawspeed,
        )


class ManualAltitude(_StickTask):
    """ALTCTL: sticks → horizontal acceleration (tilt up to MPC_MAN_TILT_MAX); altitude held."""

    def update(self, now_us: int, state: TaskState) -> TrajectorySetpoint:
        m = state.manual
        dz = float(state.param("MPC_HOLD_DZ"))
        roll = deadzone(m.roll, dz) if m is not None and m.valid else 0.0
        pitch = deadzone(m.pitch, dz) if m is not None and m.valid else 0.0
        _, _, yaw_s, thr = _sticks(state)
        a = math.tan(math.radians(float(state.param("MPC_MAN_TILT_MAX")))) * G
        n = math.hypot(roll, pitch)
        if n > 1.0:
            roll, pitch = roll / n, pitch / n
        c, s = math.cos(state.lpos.heading), math.sin(state.lpos.heading)
        bx, by = pitch * a, roll * a
        pz, vz = self._vertical(state, thr)
        yaw, yawspeed = self._heading(state, yaw_s)
        return TrajectorySetpoint(
            timestamp_us=now_us,
            position_ned=(NAN, NAN, pz),
            velocity_ned=(NAN, NAN, vz),
            acceleration_ned=(c * bx - s * by, s * bx + c * by, NAN),
            yaw=yaw,
            yawspeed=yawspeed,
        )


class Stabilized(FlightTask):
    """STAB: an attitude setpoint, as PX4's mc_att_control makes it from the sticks."""

    def __init__(self) -> None:
        super().__init__()
        self._yaw_sp = NAN
        self._last_us = 0

    def activate(self, now_us: int, state: TaskState) -> None:
        super().activate(now_us, state)
        self._yaw_sp = state.lpos.heading
        self._last_us = now_us

    def update(self, now_us: int, state: TaskState) -> VehicleAttitudeSetpoint:
        m = state.manual
        valid = m is not None and m.valid
        p = state.param
        dt = max(0.0, min(0.1, (now_us - self._last_us) * 1e-6))
        self._last_us = now_us
        tilt_max = math.radians(float(p("MPC_MAN_TILT_MAX")))
        roll = m.roll if valid else 0.0  # type: ignore[union-attr]
        pitch = m.pitch if valid else 0.0  # type: ignore[union-attr]
        throttle = m.throttle if valid else 0.0  # type: ignore[union-attr]
        yaw_stick = m.yaw if valid else 0.0  # type: ignore[union-attr]
        yawspeed = expo_deadzone(yaw_stick, float(p("MPC_YAW_EXPO")), float(p("MPC_HOLD_DZ"))) * math.radians(
            float(p("MPC_MAN_Y_MAX")))
        thrust = throttle_curve(throttle, state)
        if state.landed or not math.isfinite(self._yaw_sp):
            self._yaw_sp = state.lpos.heading
        else:
            self._yaw_sp = _wrap_pi(self._yaw_sp + yawspeed * dt)
        vx, vy = roll * tilt_max, -pitch * tilt_max
        n = math.hypot(vx, vy)
        if n > tilt_max:
            vx, vy = vx * tilt_max / n, vy * tilt_max / n
        return VehicleAttitudeSetpoint(
            timestamp_us=now_us, q_d=stabilized_attitude(vx, vy, self._yaw_sp),
            thrust_body=(0.0, 0.0, -thrust), yaw_sp_move_rate=yawspeed,
        )


class Acro(FlightTask):
    """ACRO: a body-rate setpoint from the sticks (PX4 mc_rate_control's manual branch)."""

    def update(self, now_us: int, state: TaskState) -> VehicleRatesSetpoint:
        m = state.manual
        if m is None or not m.valid:
            return VehicleRatesSetpoint(now_us, 0.0, 0.0, 0.0, (0.0, 0.0, 0.0))
        p = state.param
        e, g = float(p("MC_ACRO_EXPO")), float(p("MC_ACRO_SUPEXPO"))
        ey, gy = float(p("MC_ACRO_EXPO_Y")), float(p("MC_ACRO_SUPEXPOY"))
        return VehicleRatesSetpoint(
            now_us,
            superexpo(m.roll, e, g) * math.radians(float(p("MC_ACRO_R_MAX"))),
            superexpo(-m.pitch, e, g) * math.radians(float(p("MC_ACRO_P_MAX"))),
            superexpo(m.yaw, ey, gy) * math.radians(float(p("MC_ACRO_Y_MAX"))),
            (0.0, 0.0, -(m.throttle + 1.0) * 0.5),
        )
