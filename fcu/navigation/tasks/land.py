"""AUTO_LAND (PX4 navigator ``land.cpp`` + ``FlightTaskAuto`` land speed): hold the entry x/y and
descend — MPC_Z_V_AUTO_DN above MPC_LAND_ALT1 over home, blending to MPC_LAND_SPEED at
MPC_LAND_ALT2 and below — until the land detector lands and the commander disarms."""

from __future__ import annotations

from fcu.msg.offboard import TrajectorySetpoint
from fcu.navigation.tasks.base import NAN, FlightTask, TaskState, home_z


def land_speed(height_m: float, param) -> float:
    """Descent speed (m/s, down positive) at ``height_m`` above the landing point."""
    fast, slow = float(param("MPC_Z_V_AUTO_DN")), float(param("MPC_LAND_SPEED"))
    alt1, alt2 = float(param("MPC_LAND_ALT1")), float(param("MPC_LAND_ALT2"))
    if height_m >= alt1 or alt1 <= alt2:
        return fast if height_m >= alt1 else slow
    if height_m <= alt2:
        return slow
    return slow + (fast - slow) * (height_m - alt2) / (alt1 - alt2)


class AutoLand(FlightTask):
    def __init__(self) -> None:
        super().__init__()
        self._xy = (0.0, 0.0)
        self._yaw = NAN

    def activate(self, now_us: int, state: TaskState) -> None:
        super().activate(now_us, state)
        self._xy, self._yaw = (state.lpos.x, state.lpos.y), state.lpos.heading

    def update(self, now_us: int, state: TaskState) -> TrajectorySetpoint:
        height = home_z(state) - state.lpos.z
        v = land_speed(height, state.param)
        return TrajectorySetpoint(
            timestamp_us=now_us,
            position_ned=(self._xy[0], self._xy[1], NAN),
            velocity_ned=(NAN, NAN, v),
            yaw=self._yaw,
        )
