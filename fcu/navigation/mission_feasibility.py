"""Mission feasibility (PX4 ``navigator/MissionFeasibility/FeasibilityChecker.cpp``, the
multicopter checks), run by the navigator whenever a new mission is loaded.

:func:`check_mission` returns ``(valid, texts)``; a mission is valid when every item passes.
Checks and PX4's texts (STATUSTEXT CRITICAL):

* a relative-altitude position item without home: "Mission rejected: No home pos, WP N uses
  rel alt";
* a command the navigator cannot fly: "Mission rejected: item N: unsupported cmd: C";
* a first item NAV_LAND while landed: "Mission rejected: starts with landing";
* a takeoff at or below home: "Mission rejected: Takeoff altitude below home altitude!"; a
  takeoff after a position item: "Mission rejected: takeoff not first waypoint item";
* VTOL items on a multicopter: "Mission rejected: Mission contains VTOL items but vehicle is not a
  VTOL";
* MIS_TKO_LAND_REQ 1–4 (takeoff / landing required);
* the first position item farther than MIS_DIST_1WP from the vehicle: the warning "First
  waypoint too far away: Dm, M max" (it does not invalidate the mission, as in PX4's newest
  version);
* a position item outside the geofence (``fence_check``): "Geofence violation for waypoint N"
  (PX4 ``Geofence::checkPointAgainstAllGeofences`` during the feasibility run).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from fcu.geo import MapProjection
from fcu.mission.items import (
    CMD_DO_JUMP,
    CMD_DO_LAND_START,
    CMD_NAV_LAND,
    CMD_NAV_LOITER_TIME,
    CMD_NAV_LOITER_TO_ALT,
    CMD_NAV_LOITER_UNLIM,
    CMD_NAV_RETURN_TO_LAUNCH,
    CMD_NAV_TAKEOFF,
    CMD_NAV_VTOL_LAND,
    CMD_NAV_VTOL_TAKEOFF,
    CMD_NAV_WAYPOINT,
    StoredItem,
)

CMD_NAV_DELAY = 93
CMD_DO_CHANGE_SPEED = 178
CMD_DO_SET_HOME = 179
CMD_DO_VTOL_TRANSITION = 3000

POSITION_COMMANDS = frozenset((CMD_NAV_WAYPOINT, CMD_NAV_LOITER_UNLIM, CMD_NAV_LOITER_TIME, CMD_NAV_LAND,
                               CMD_NAV_TAKEOFF, CMD_NAV_LOITER_TO_ALT, CMD_NAV_VTOL_TAKEOFF,
                               CMD_NAV_VTOL_LAND))
"""PX4 ``MissionBlock::item_contains_position``."""

SUPPORTED_COMMANDS = frozenset((
    0, CMD_NAV_WAYPOINT, CMD_NAV_LOITER_UNLIM, CMD_NAV_LOITER_TIME, CMD_NAV_RETURN_TO_LAUNCH, CMD_NAV_LAND,
    CMD_NAV_TAKEOFF, CMD_NAV_LOITER_TO_ALT, CMD_NAV_VTOL_TAKEOFF, CMD_NAV_VTOL_LAND, CMD_NAV_DELAY, 4501,
    42600, 211, CMD_DO_JUMP, CMD_DO_CHANGE_SPEED, CMD_DO_SET_HOME, CMD_DO_LAND_START, 2003, 203, 2000,
    2001, 2500, 2501, 200, 204, 205, 1000, 187, 201, 195, 196, 197, 206, 260, 214, 530, 531, 532,
    CMD_DO_VTOL_TRANSITION,
))
"""Commands PX4's ``checkMissionItemValidity`` lets through (the rest: "unsupported cmd")."""

_VTOL = frozenset((CMD_NAV_VTOL_TAKEOFF, CMD_NAV_VTOL_LAND, CMD_DO_VTOL_TRANSITION))

_TKO_LAND_TEXTS = {
    1: "Mission rejected: Takeoff waypoint required.",
    2: "Mission rejected: Landing waypoint/pattern required.",
    3: "Mission rejected: Takeoff or Landing item missing.",
}


def item_amsl(it: StoredItem, home_alt: float) -> float:
    """The item's altitude in m AMSL (relative items need ``home_alt``; NaN without it)."""
    return it.altitude + home_alt if it.altitude_is_relative else it.altitude


def check_mission(items: Sequence[StoredItem], *, home_alt: float, landed: bool,
                  position: tuple[float, float] | None, param: Callable[[str], float | int],
                  fence_check: Callable[[float, float, float], bool] | None = None
                  ) -> tuple[bool, list[str]]:
    """PX4's feasibility run over ``items``.

    Args:
        home_alt: home altitude m AMSL (NaN = no home).
        landed: the land detector's state.
        position: the vehicle's (lat, lon) in degrees, or None.
        param: parameter lookup (MIS_TKO_LAND_REQ, MIS_DIST_1WP).
        fence_check: ``(lat, lon, alt_amsl) -> inside`` for the geofence check, or None.
    Returns:
        (valid, texts): texts are the STATUSTEXTs PX4 sends for this mission.
    """
    texts: list[str] = []
    if not items:
        return False, texts
    found_position = has_takeoff = landing = first_found = False
    for i, it in enumerate(items):
        cmd, n = it.nav_cmd, i + 1
        has_pos = cmd in POSITION_COMMANDS
        if it.altitude_is_relative and not math.isfinite(home_alt) and has_pos:
            return False, [*texts, f"Mission rejected: No home pos, WP {n} uses rel alt"]
        if cmd not in SUPPORTED_COMMANDS:
            return False, [*texts, f"Mission rejected: item {n}: unsupported cmd: {cmd}"]
        if i == 0 and cmd == CMD_NAV_LAND and landed:
            return False, [*texts, "Mission rejected: starts with landing"]
        if cmd in (CMD_NAV_TAKEOFF, CMD_NAV_VTOL_TAKEOFF):
            rel = it.altitude if it.altitude_is_relative else it.altitude - home_alt
            if not rel > 1.1920929e-07:
                return False, [*texts, "Mission rejected: Takeoff altitude below home altitude!"]
            has_takeoff = True
            if found_position:
                return False, [*texts, "Mission rejected: takeoff not first waypoint item"]
        if cmd in _VTOL:
            return False, [*texts, "Mission rejected: Mission contains VTOL items but vehicle is not a VTOL"]
        found_position = found_position or has_pos
        landing = landing or cmd == CMD_NAV_LAND
        if has_pos and not first_found and position is not None:
            first_found = True
            limit = float(param("MIS_DIST_1WP"))
            if limit > 0:
                d = distance_m(position[0], position[1], it.lat, it.lon)
                if d >= limit:
                    texts.append(f"First waypoint too far away: {int(d)}m, {int(limit)} max")
        if has_pos and fence_check is not None and math.isfinite(home_alt) and \
                not fence_check(it.lat, it.lon, item_amsl(it, home_alt)):
            return False, [*texts, f"Geofence violation for waypoint {n}"]
    req = int(param("MIS_TKO_LAND_REQ"))
    if req == 1 and not has_takeoff or req == 2 and not landing or req == 3 and not (has_takeoff and landing):
        return False, [*texts, _TKO_LAND_TEXTS[req]]
    if req in (4, 5) and has_takeoff != landing:
        text = "Mission rejected: Add Landing item or remove Takeoff." if has_takeoff else \
            "Mission rejected: Add Takeoff item or remove Landing."
        return False, [*texts, text]
    return True, texts


def distance_m(lat1: float, lon1: float, lat2: float, lon2: float) -> float:
    """Horizontal distance (m) between two points (PX4 ``get_distance_to_next_waypoint``)."""
    n, e = MapProjection(lat1, lon1).project(lat2, lon2)
    return math.hypot(n, e)
