"""The fixed-wing landing checks of PX4's mission feasibility run (``FeasibilityChecker``
``checkLandPatternValidity`` and ``checkFixedWingLandApproach``), run by the navigator after
:func:`fcu.navigation.mission_feasibility.check_mission` for a fixed wing.

* more than one DO_LAND_START: "Mission rejected: more than one land start.";
* a NAV_RETURN_TO_LAUNCH after the DO_LAND_START: "Mission rejected: land start item before RTL
  item not possible.";
* a DO_LAND_START after the item before the last NAV_LAND: "Mission rejected: invalid land start.";
* the item before a NAV_LAND (the approach entrance) not above the landing point: "Mission
  rejected: the approach waypoint must be above the landing point."; a NAV_LOITER_TO_ALT entrance
  whose circle contains the landing point: "Mission rejected: the landing point must be outside
  the orbit radius." (the approach then starts at the circle's tangent); any entrance other than a
  waypoint or loiter-to-altitude: "Mission rejected: unsupported landing approach entrance
  waypoint type. Only ORBIT_TO_ALT or WAYPOINT allowed.";
* a glide slope steeper than FW_LND_ANG (+0.1°): "Mission rejected: the landing glide slope is
  steeper than the vehicle setting of D.d degrees." and "Reduce the glide slope, lower the
  entrance altitude A meters, or increase the landing approach distance L meters.".
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from fcu.mission.items import (
    CMD_DO_LAND_START,
    CMD_NAV_LAND,
    CMD_NAV_LOITER_TO_ALT,
    CMD_NAV_RETURN_TO_LAUNCH,
    CMD_NAV_WAYPOINT,
    StoredItem,
)
from fcu.navigation.mission_feasibility import distance_m, item_amsl

R = "Mission rejected: "


def check_fixed_wing_landing(items: Sequence[StoredItem], home_alt: float,
                             param: Callable[[str], float | int]) -> tuple[bool, list[str]]:
    """(valid, texts) of the fixed-wing landing checks over ``items`` (``home_alt`` m AMSL for
    relative altitudes; ``param`` gives FW_LND_ANG in degrees)."""
    land_start = approach = -1
    last = len(items) - 1
    for i, it in enumerate(items):
        cmd = it.nav_cmd
        if cmd == CMD_DO_LAND_START:
            if land_start >= 0:
                return False, [R + "more than one land start."]
            land_start = i
        if cmd == CMD_NAV_LAND and i > 0:
            approach = i - 1
            texts = _approach(items[i - 1], it, home_alt, param)
            if texts:
                return False, texts
        elif cmd == CMD_NAV_RETURN_TO_LAUNCH and 0 <= land_start < i:
            return False, [R + "land start item before RTL item not possible."]
        if i == last and land_start >= 0 and land_start > approach:
            return False, [R + "invalid land start."]
    return True, []


def _approach(entry: StoredItem, land: StoredItem, home_alt: float,
              param: Callable[[str], float | int]) -> list[str]:
    rel = item_amsl(entry, home_alt) - item_amsl(land, home_alt)
    if not rel > 1.1920929e-07:
        return [R + "the approach waypoint must be above the landing point."]
    d = distance_m(entry.lat, entry.lon, land.lat, land.lon)
    if entry.nav_cmd == CMD_NAV_LOITER_TO_ALT:
        radius = abs(entry.params[2])
        if d <= radius:
            return [R + "the landing point must be outside the orbit radius."]
        d = math.sqrt(d * d - radius * radius)
    elif entry.nav_cmd != CMD_NAV_WAYPOINT:
        return [R + "unsupported landing approach entrance waypoint type. Only ORBIT_TO_ALT or WAYPOINT "
                    "allowed."]
    angle = float(param("FW_LND_ANG"))
    max_slope = math.tan(math.radians(angle + 0.1))
    if d > 0.0 and rel / d <= max_slope:
        return []
    whole, tenth = int(angle), int((angle - math.floor(angle)) * 10.0)
    return [R + f"the landing glide slope is steeper than the vehicle setting of {whole}.{tenth} degrees.",
            f"Reduce the glide slope, lower the entrance altitude {int(max_slope * d)} meters, or increase "
            f"the landing approach distance {math.ceil(rel / max_slope)} meters."]
