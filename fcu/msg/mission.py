"""Navigator progress (PX4 ``msg/MissionResult.msg``, the fields the commander uses)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(slots=True)
class MissionResult:
    """Published by navigation (topic ``mission_result``).

    Attributes:
        finished: the current navigator item is done (takeoff altitude reached, or the mission
            flown to its end → the commander switches AUTO_TAKEOFF / AUTO_MISSION to
            AUTO_LOITER, as PX4's ``checkForMissionUpdate``).
        valid: the stored mission passed the feasibility checks and has items (the
            commander's ``auto_mission_missing`` is ``not valid``).
        instance_count: increases with every new mission the navigator loaded.
        seq_total: mission items; seq_current: the item being flown; seq_reached: the last
            item reached (−1 = none yet), as MISSION_CURRENT / MISSION_ITEM_REACHED report.
        mission_id: CRC32 of the mission these numbers refer to.
        started: the mission has been entered since it was loaded (MISSION_STATE NOT_STARTED
            vs PAUSED); complete: its last item was reached.
    """

    timestamp_us: int
    finished: bool = False
    valid: bool = False
    instance_count: int = 0
    seq_total: int = 0
    seq_current: int = 0
    seq_reached: int = -1
    mission_id: int = 0
    started: bool = False
    complete: bool = False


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
        items, fence: copies of the stored mission and geofence items
            (:class:`fcu.mission.items.StoredItem`; PX4's navigator reads them from dataman).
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
    items: tuple[Any, ...] = field(default=())
    fence: tuple[Any, ...] = field(default=())


@dataclass(slots=True)
class OrbitStatus:
    """PX4 ``msg/OrbitStatus.msg`` (topic ``orbit_status``), published by the Orbit task and sent
    as ORBIT_EXECUTION_STATUS.

    Attributes:
        radius: m, positive clockwise, negative counter-clockwise.
        frame: MAV_FRAME of x/y/z (0 = global: lat/lon deg, alt m AMSL).
        x, y: centre latitude / longitude (deg); z: altitude m AMSL.
        yaw_behaviour: ORBIT_YAW_BEHAVIOUR.
    """

    timestamp_us: int
    radius: float = 0.0
    frame: int = 0
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    yaw_behaviour: int = 0


@dataclass(slots=True)
class GeofenceResult:
    """PX4 ``msg/GeofenceResult.msg`` (topic ``geofence_result``), from the navigator's geofence.

    Attributes:
        geofence_max_dist_triggered: GF_MAX_HOR_DIST exceeded.
        geofence_max_alt_triggered: GF_MAX_VER_DIST exceeded.
        geofence_custom_fence_triggered: outside every inclusion / inside an exclusion fence.
        geofence_action: GF_ACTION (0 none, 1 warning, 2 hold, 3 return, 4 terminate, 5 land).
        home_required: a fence needs home (GF_MAX_HOR_DIST / GF_MAX_VER_DIST > 0).
        primary_geofence_breached: any of the three.
    """

    timestamp_us: int
    geofence_max_dist_triggered: bool = False
    geofence_max_alt_triggered: bool = False
    geofence_custom_fence_triggered: bool = False
    geofence_action: int = 0
    home_required: bool = False
    primary_geofence_breached: bool = False
