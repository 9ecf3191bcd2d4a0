"""AUTO_LOITER / Hold (PX4 navigator ``loiter.cpp``): hold the position where Hold was entered,
or fly to a DO_REPOSITION target (at MPC_XY_CRUISE) and hold there."""

from __future__ import annotations

import math

from fcu.msg.offboard import TrajectorySetpoint
from fcu.navigation.tasks.base import NAN, FlightTask, TaskState, approach


class AutoLoiter(FlightTask):
    def __init__(self) -> None:
        super().__init__()
        self.hold_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self.yaw = NAN
        self._sp: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self._last_us = 0

    def activate(self, now_us: int, state: TaskState) -> None:
        super().activate(now_us, state)
        lp = state.lpos
        self.hold_ned = self._sp = (lp.x, lp.y, lp.z)
        self.yaw = lp.heading
        self._last_us = now_us

    def reposition(self, target_ned: tuple[float, float, float], yaw: float = NAN) -> None:
        """New hold point (m, local NED); NaN components keep the current hold value."""
        self.hold_ned = tuple(
            t if math.isfinite(t) else h for t, h in zip(target_ned, self.hold_ned, strict=True)
        )
        if math.isfinite(yaw):
            self.yaw = yaw

    def update(self, now_us: int, state: TaskState) -> TrajectorySetpoint:
        dt = max(0.0, (now_us - self._last_us) * 1e-6)
        self._last_us = now_us
        sx, sy, sz = self._sp
        hx, hy, hz = self.hold_ned
        dxy = math.hypot(hx - sx, hy - sy)
        step = float(state.param("MPC_XY_CRUISE")) * dt
        if dxy > step:
            sx, sy = sx + (hx - sx) * step / dxy, sy + (hy - sy) * step / dxy
        else:
            sx, sy = hx, hy
        vz = float(state.param("MPC_Z_V_AUTO_UP") if hz < sz else state.param("MPC_Z_V_AUTO_DN"))
        sz = approach(sz, hz, vz * dt)
        self._sp = (sx, sy, sz)
        return TrajectorySetpoint(timestamp_us=now_us, position_ned=self._sp, yaw=self.yaw)
