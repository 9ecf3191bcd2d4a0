"""DESCEND (PX4 ``FlightTaskDescend``): no position; descend at MPC_LAND_SPEED with zero
horizontal acceleration (level), heading held."""

from __future__ import annotations

from fcu.msg.offboard import TrajectorySetpoint
from fcu.navigation.tasks.base import NAN, FlightTask, TaskState


class Descend(FlightTask):
    def __init__(self) -> None:
        super().__init__()
        self._yaw = NAN

    def activate(self, now_us: int, state: TaskState) -> None:
        super().activate(now_us, state)
        self._yaw = state.lpos.heading

    def update(self, now_us: int, state: TaskState) -> TrajectorySetpoint:
        return TrajectorySetpoint(
            timestamp_us=now_us,
            velocity_ned=(NAN, NAN, float(state.param("MPC_LAND_SPEED"))),
            acceleration_ned=(0.0, 0.0, NAN),
            yaw=self._yaw,
        )
