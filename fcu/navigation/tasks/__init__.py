"""Flight tasks (PX4 ``flight_mode_manager/tasks`` + navigator modes), life cycle
``activate(now_us, state)`` then ``update(now_us, state) -> TrajectorySetpoint | None``."""

from fcu.navigation.tasks.base import FlightTask, TaskState
from fcu.navigation.tasks.descend import Descend
from fcu.navigation.tasks.land import AutoLand
from fcu.navigation.tasks.loiter import AutoLoiter
from fcu.navigation.tasks.manual import Acro, ManualAltitude, ManualPosition, Stabilized
from fcu.navigation.tasks.rtl import AutoRtl, RtlPhase
from fcu.navigation.tasks.takeoff import AutoTakeoff

__all__ = [
    "Acro",
    "AutoLand",
    "AutoLoiter",
    "AutoRtl",
    "AutoTakeoff",
    "Descend",
    "FlightTask",
    "ManualAltitude",
    "ManualPosition",
    "RtlPhase",
    "Stabilized",
    "TaskState",
]
