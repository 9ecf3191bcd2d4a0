"""Flight-task base (PX4 ``tasks/FlightTask/FlightTask.hpp``).

A task is activated when its nav state is entered (``activate``) and then updated every
flight_mode_manager cycle; it returns a ``TrajectorySetpoint`` in local NED (NaN = not
controlled) or None to publish nothing. Texts for the operator go to ``texts``; ``finished``
says the navigator item is done (published as ``mission_result.finished``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from fcu.msg.estimate import VehicleLocalPosition
from fcu.msg.manual import ManualControlSetpoint
from fcu.msg.status import HomePosition

NAN = math.nan

MPC_DEFAULTS: dict[str, float] = {
    "MPC_TKO_SPEED": 1.5,
    "MPC_LAND_SPEED": 0.7,
    "MPC_XY_CRUISE": 5.0,
    "MPC_Z_V_AUTO_UP": 3.0,
    "MPC_Z_V_AUTO_DN": 1.5,
    "MPC_LAND_ALT1": 10.0,
    "MPC_LAND_ALT2": 5.0,
    "MPC_VEL_MANUAL": 10.0,
    "MPC_Z_VEL_MAX_UP": 3.0,
    "MPC_Z_VEL_MAX_DN": 1.5,
    "MPC_HOLD_DZ": 0.1,
    "MPC_MAN_Y_MAX": 150.0,
    "MPC_THR_HOVER": 0.5,
    "MPC_MAN_TILT_MAX": 35.0,
    "MPC_ACC_HOR": 3.0,
    "MPC_MANTHR_MIN": 0.08,
    "MPC_THR_MAX": 1.0,
    "MPC_XY_MAN_EXPO": 0.6,
    "MPC_Z_MAN_EXPO": 0.6,
    "MPC_YAW_EXPO": 0.6,
    "MPC_THR_CURVE": 0,
    "MC_ACRO_R_MAX": 720.0,
    "MC_ACRO_P_MAX": 720.0,
    "MC_ACRO_Y_MAX": 540.0,
    "MC_ACRO_EXPO": 0.69,
    "MC_ACRO_EXPO_Y": 0.69,
    "MC_ACRO_SUPEXPO": 0.7,
    "MC_ACRO_SUPEXPOY": 0.7,
    "MPC_YAWRAUTO_MAX": 60.0,
    "MC_ORBIT_RAD_MAX": 1000.0,
    "MC_ORBIT_YAW_MOD": 0,
    "MIS_DIST_1WP": 10000.0,
    "MIS_TKO_LAND_REQ": 0,
}
"""Fallbacks for controller parameters when a store lacks them (unit tests with a bare lookup)."""


@dataclass(slots=True)
class TaskState:
    """What a task sees each cycle.

    Attributes:
        lpos: local position estimate (NED, m).
        home: home position or None.
        landed: land detector's landed flag.
        manual: manual control setpoint if one is valid, else None (centred sticks).
        param: parameter lookup by name.
    """

    lpos: VehicleLocalPosition
    param: Callable[[str], float | int]
    home: HomePosition | None = None
    landed: bool = True
    manual: ManualControlSetpoint | None = None
    ref_valid: bool = field(default=True)


class FlightTask:
    """Base class: holds ``finished`` and ``texts``; subclasses implement activate/update."""

    def __init__(self) -> None:
        self.finished = False
        self.texts: list[tuple[str, int]] = []

    def activate(self, now_us: int, state: TaskState) -> None:
        self.finished = False

    def update(self, now_us: int, state: TaskState):  # -> TrajectorySetpoint | None
        return None

    def handover(self) -> tuple[float, float, float] | None:
        """Where a following Hold should hold (m, local NED), or None for "where it is entered"
        (PX4 keeps the takeoff item's position as the loiter point after a takeoff)."""
        return None


def approach(current: float, target: float, max_step: float) -> float:
    """``current`` moved toward ``target`` by at most ``max_step``."""
    d = target - current
    if d > max_step:
        return current + max_step
    if d < -max_step:
        return current - max_step
    return target


def home_z(state: TaskState) -> float:
    """Home altitude as local z (m, NED); the current z if home is unknown."""
    h = state.home
    return h.z if h is not None and h.valid_lpos else state.lpos.z
