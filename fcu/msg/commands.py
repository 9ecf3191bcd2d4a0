"""Commands and replies (PX4 ``msg/VehicleCommand.msg``, ``VehicleCommandAck.msg``) and
operator-facing text (``mavlink_log`` → STATUSTEXT)."""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

_NAN = float("nan")


class VehicleCmdResult(IntEnum):
    """MAV_RESULT values used in vehicle_command_ack."""

    ACCEPTED = 0
    TEMPORARILY_REJECTED = 1
    DENIED = 2
    UNSUPPORTED = 3
    FAILED = 4
    IN_PROGRESS = 5
    CANCELLED = 6


@dataclass(slots=True)
class VehicleCommand:
    """A command for the vehicle (topic ``vehicle_command``, queued).

    param1..param7 as in MAVLink COMMAND_LONG / COMMAND_INT (param5/param6 are lat/lon in deg
    for COMMAND_INT); NaN where the sender left a param unused. source_* identify the sender,
    from_external is True for anything that arrived over a link.
    """

    timestamp_us: int
    command: int
    param1: float = _NAN
    param2: float = _NAN
    param3: float = _NAN
    param4: float = _NAN
    param5: float = _NAN
    param6: float = _NAN
    param7: float = _NAN
    target_system: int = 1
    target_component: int = 1
    source_system: int = 255
    source_component: int = 0
    confirmation: int = 0
    from_external: bool = True
    frame: int = 0


@dataclass(slots=True)
class VehicleCommandAck:
    """Reply to a vehicle_command (topic ``vehicle_command_ack``, queued)."""

    timestamp_us: int
    command: int
    result: int
    result_param1: int = 0
    result_param2: int = 0
    target_system: int = 0
    target_component: int = 0
    from_external: bool = True


class Severity(IntEnum):
    """MAV_SEVERITY values."""

    EMERGENCY = 0
    ALERT = 1
    CRITICAL = 2
    ERROR = 3
    WARNING = 4
    NOTICE = 5
    INFO = 6
    DEBUG = 7


@dataclass(slots=True)
class MavlinkLog:
    """A text for the operator (topic ``mavlink_log``, queued): sent as STATUSTEXT."""

    timestamp_us: int
    text: str
    severity: int = Severity.INFO
