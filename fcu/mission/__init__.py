"""Missions: PX4's plan storage (mission, geofence, rally) and its MAVLink mission protocol.

Pure classes, no bus: :class:`~fcu.mission.store.MissionStore` (one per vehicle),
:class:`~fcu.mission.protocol.MissionManager` (one per link); the MAVLink glue is
:mod:`fcu.mavlink.mission_protocol`. Mission execution is not implemented.
"""

from fcu.mission.items import StoredItem, WireItem, format_item, parse_item
from fcu.mission.protocol import MissionManager
from fcu.mission.store import MissionStore

__all__ = ["MissionManager", "MissionStore", "StoredItem", "WireItem", "format_item", "parse_item"]
