"""Stick-driven tasks (PX4 ``FlightTaskManualPosition`` / ``ManualAltitude``, mc_att_control's
Stabilized), simplified. Without a valid manual_control_setpoint the sticks count as centred, so
POSCTL holds position, ALTCTL holds altitude with level attitude, STAB holds level at hover thrust
(the safe behaviour of a mode-fallback without RC).

Stick conventions: roll right +, pitch forward +, yaw right +, throttle −1..1 (0 = centre).
"""

from __future__ import annotations

import math

from fcu.msg.offboard import TrajectorySetpoint, VehicleAttitudeSetpoint
from fcu.navigation.tasks.base import NAN, FlightTask, TaskState

G = 9.80665


def deadzone(x: float, dz: float) -> float:
    """Stick value with a centre deadzone, rescaled to stay in [-1, 1]."""
    x = max(-1.0, min(1.0, x))
    if abs(x) <= dz:
        return 0.0
    return math.copysign((abs(x) - dz) / (1.0 - dz), x) if dz < 1.0 else 0.0


def _sticks(state: TaskState) -> tuple[float, float, float, float]:
    m = state.manual
    if m is None or not m.valid:
        return 0.0, 0.0, 0.0, 0.0
    dz = float(state.param("MPC_HOLD_DZ"))
    return deadzone(m.roll, dz), deadzone(m.pitch, dz), deadzone(m.yaw, dz), deadzone(m.throttle, dz)


def euler_to_quat(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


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
    """POSCTL: sticks → velocity (MPC_VEL_MANUAL, MPC_Z_VEL_MAX_UP/DN); centred → hold."""

    def __init__(self) -> None:
        super().__init__()
        self._xy_lock: tuple[float, float] | None = None

    def activate(self, now_us: int, state: TaskState) -> None:
        super().activate(now_us, state)
        self._xy_lock = None

    def update(self, now_us: int, state: TaskState) -> TrajectorySetpoint:
        roll, pitch, yaw_s, thr = _sticks(state)
        lp = state.lpos
        if roll == 0.0 and pitch == 0.0:
            if self._xy_lock is None:
                self._xy_lock = (lp.x, lp.y)
            px, py, vx, vy = self._xy_lock[0], self._xy_lock[1], 0.0, 0.0
        else:
            self._xy_lock = None
            vmax = float(state.param("MPC_VEL_MANUAL"))
            c, s = math.cos(lp.heading), math.sin(lp.heading)
            bx, by = pitch * vmax, roll * vmax
            px, py, vx, vy = NAN, NAN, c * bx - s * by, s * bx + c * by
        pz, vz = self._vertical(state, thr)
        yaw, yawspeed = self._heading(state, yaw_s)
        return TrajectorySetpoint(
            timestamp_us=now_us,
            position_ned=(px, py, pz),
            velocity_ned=(vx, vy, vz),
            yaw=yaw,
            yawspeed=yawspeed,
        )


class ManualAltitude(_StickTask):
    """ALTCTL: sticks → horizontal acceleration (tilt up to MPC_MAN_TILT_MAX); altitude held."""

    def update(self, now_us: int, state: TaskState) -> TrajectorySetpoint:
        roll, pitch, yaw_s, thr = _sticks(state)
        a = math.tan(math.radians(float(state.param("MPC_MAN_TILT_MAX")))) * G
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


class Stabilized(_StickTask):
    """STAB: an attitude setpoint (not a trajectory): sticks → roll/pitch up to MPC_MAN_TILT_MAX,
    throttle → thrust around MPC_THR_HOVER (centre = hover); no sticks → level at hover thrust."""

    def update(self, now_us: int, state: TaskState) -> VehicleAttitudeSetpoint:
        roll, pitch, yaw_s, thr = _sticks(state)
        tilt = math.radians(float(state.param("MPC_MAN_TILT_MAX")))
        hover = float(state.param("MPC_THR_HOVER"))
        thrust = hover + thr * (1.0 - hover) if thr >= 0 else hover * (1.0 + thr)
        yaw, yawspeed = self._heading(state, yaw_s)
        if not math.isfinite(yaw):
            yaw = state.lpos.heading
        q = euler_to_quat(roll * tilt, -pitch * tilt, yaw)
        return VehicleAttitudeSetpoint(
            timestamp_us=now_us, q_d=q, thrust_body=(0.0, 0.0, -thrust), yaw_sp_move_rate=yawspeed
        )
