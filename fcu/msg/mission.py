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


@dataclass(slots=True)
class Mission:
    """The stored plan's state (PX4 ``msg/Mission.msg``, topic ``mission``), published by the
    MAVLink mission protocol whenever a mission, geofence or rally plan changes.

    Attributes:
        count: mission items stored.
        current_seq: the current mission item.
        land_start_index, land_index: DO_LAND_START / first NAV_LAND item (−1 = none).
        mission_id, geofence_id, safe_points_id: CRC32 of the mission, geofence and rally plans.
        fence_count, rally_count: geofence and rally items stored (not in PX4's message).
    """

    timestamp_us: int
    count: int = 0
    current_seq: int = 0
    land_start_index: int = -1
    land_index: int = -1
    mission_id: int = 0
    geofence_id: int = 0
    safe_points_id: int = 0
    fence_count: int = 0
    rally_count: int = 0
