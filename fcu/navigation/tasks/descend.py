"""DESCEND (PX4 ``FlightTaskDescend``): no horizontal position control — level (zero horizontal
acceleration), heading held — and down at MPC_LAND_SPEED while the vertical velocity estimate is
valid; without it a fixed downward acceleration of 0.15 m/s² (PX4's thrust-only crash landing,
slightly below hover thrust)."""

from __future__ import annotations

from fcu.msg.offboard import TrajectorySetpoint
from fcu.navigation.tasks.base import NAN, FlightTask, TaskState

BLIND_DESCENT_ACCEL_MS2 = 0.15
"""Downward acceleration setpoint (m/s², NED +down) without a vertical velocity estimate."""


class Descend(FlightTask):
    def __init__(self) -> None:
        super().__init__()
        self._yaw = NAN

    def activate(self, now_us: int, state: TaskState) -> None:
        super().activate(now_us, state)
        self._yaw = state.lpos.heading

    def update(self, now_us: int, state: TaskState) -> TrajectorySetpoint:
        if state.lpos.v_z_valid:
            vz, az = float(state.param("MPC_LAND_SPEED")), NAN
        else:
            vz, az = NAN, BLIND_DESCENT_ACCEL_MS2
        return TrajectorySetpoint(
            timestamp_us=now_us,
            velocity_ned=(NAN, NAN, vz),
            acceleration_ned=(0.0, 0.0, az),
            yaw=self._yaw,
        )
