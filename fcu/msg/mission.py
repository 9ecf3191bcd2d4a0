"""Navigator progress (PX4 ``msg/MissionResult.msg``, the fields the commander uses)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(slots=True)
class MissionResult:
    """Published by navigation (topic ``mission_result``).

    Attributes:
        finished: the current navigator item is done (takeoff altitude reached → the commander
            switches AUTO_TAKEOFF to AUTO_LOITER, as PX4's ``checkForMissionUpdate``).
        valid: a valid mission is loaded (never, in this emulator).
    """

    timestamp_us: int
    finished: bool = False
    valid: bool = False
    instance_count: int = 0
    seq_total: int = 0
