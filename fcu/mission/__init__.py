"""Missions: PX4's plan storage (mission, geofence, rally) and its MAVLink mission protocol.

Pure classes, no bus: :class:`~fcu.mission.store.MissionStore` (one per vehicle),
:class:`~fcu.mission.protocol.MissionManager` (one per link); the MAVLink glue is
:mod:`fcu.mavlink.mission_protocol`. Missions are flown by the navigator
(:mod:`fcu.navigation.tasks.mission`), geofences enforced by :mod:`fcu.navigation.geofence`.
"""

from fcu.mission.items import StoredItem, WireItem, format_item, parse_item
from fcu.mission.protocol import MissionManager
from fcu.mission.store import MissionStore

__all__ = ["MissionManager", "MissionStore", "StoredItem", "WireItem", "format_item", "parse_item"]
