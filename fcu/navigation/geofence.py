"""The navigator's geofence (PX4 ``navigator/geofence.cpp``), module "navigator_geofence".

:class:`Geofence` holds the uploaded fence (MAV_MISSION_TYPE_FENCE: inclusion / exclusion
polygons — consecutive vertices, the first carrying the vertex count — and circles, param1 radius
m) and answers :meth:`Geofence.inside` as PX4's ``checkPointAgainstAllGeofences``: a point is
inside when it is in at least one inclusion fence (if there is any) and in no exclusion fence;
polygons by the crossing-number test on lat/lon (``insidePolygon``), circles by distance.

:class:`GeofenceModule` (10 Hz) checks the global position estimate (GF_SOURCE 0) against the
fence and, with home, GF_MAX_HOR_DIST (horizontal distance to home) and GF_MAX_VER_DIST (height
above home), and publishes ``geofence_result`` with GF_ACTION. The commander turns a breach into
PX4's failsafe action (:mod:`fcu.commander.checks.mission`, :mod:`fcu.commander.failsafe`).
GF_PREDICT (breach prediction) and pre-geofence margins are not modelled: a breach is reported
when the estimate is outside, not before.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from fcu.bus import Bus
from fcu.geo import MapProjection
from fcu.mission.items import (
    CMD_NAV_FENCE_CIRCLE_EXCLUSION,
    CMD_NAV_FENCE_CIRCLE_INCLUSION,
    CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
    CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION,
    StoredItem,
)
from fcu.msg import topics as t
from fcu.msg.mission import GeofenceResult
from fcu.params import Parameters


@dataclass(frozen=True, slots=True)
class Polygon:
    vertices: tuple[tuple[float, float], ...]
    inclusion: bool


@dataclass(frozen=True, slots=True)
class Circle:
    lat: float
    lon: float
    radius_m: float
    inclusion: bool


def inside_polygon(lat: float, lon: float, vertices: Sequence[tuple[float, float]]) -> bool:
    """Crossing-number test (PX4 ``Geofence::insidePolygon``, lat/lon as plane coordinates)."""
    c = False
    n = len(vertices)
    for i in range(n):
        la_i, lo_i = vertices[i]
        la_j, lo_j = vertices[i - 1]
        if (lo_i > lon) != (lo_j > lon) and \
                lat < (la_j - la_i) * (lon - lo_i) / (lo_j - lo_i) + la_i:
            c = not c
    return c


class Geofence:
    """The stored fence; :meth:`load` takes the fence plan's items."""

    def __init__(self) -> None:
        self.polygons: list[Polygon] = []
        self.circles: list[Circle] = []

    def load(self, items: Sequence[StoredItem]) -> None:
        self.polygons, self.circles = [], []
        i = 0
        while i < len(items):
            it = items[i]
            cmd = it.nav_cmd
            if cmd in (CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION, CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION):
                n = max(1, it.u16)
                verts = tuple((v.lat, v.lon) for v in items[i:i + n])
                if n >= 3 and len(verts) == n:
                    self.polygons.append(Polygon(verts, cmd == CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION))
                i += n
                continue
            if cmd in (CMD_NAV_FENCE_CIRCLE_INCLUSION, CMD_NAV_FENCE_CIRCLE_EXCLUSION):
                inclusion = cmd == CMD_NAV_FENCE_CIRCLE_INCLUSION
                self.circles.append(Circle(it.lat, it.lon, it.params[0], inclusion))
            i += 1

    @property
    def empty(self) -> bool:
        return not self.polygons and not self.circles

    def inside(self, lat: float, lon: float) -> bool:
        """PX4 ``checkPointAgainstAllGeofences`` (horizontal part)."""
        had_inclusion = inside_inclusion = False
        for p in self.polygons:
            hit = inside_polygon(lat, lon, p.vertices)
            if p.inclusion:
                had_inclusion = True
                inside_inclusion = inside_inclusion or hit
            elif hit:
                return False
        for c in self.circles:
            n, e = MapProjection(c.lat, c.lon).project(lat, lon)
            hit = math.hypot(n, e) < c.radius_m
            if c.inclusion:
                had_inclusion = True
                inside_inclusion = inside_inclusion or hit
            elif hit:
                return False
        return inside_inclusion or not had_inclusion


class GeofenceModule:
    """Module "navigator_geofence" (10 Hz): ``mission`` (fence items), ``vehicle_global_position``,
    ``home_position`` in; ``geofence_result`` out (on change and at 1 Hz)."""

    name = "navigator_geofence"

    def __init__(self, bus: Bus, params: Parameters, rate_hz: float = 10.0) -> None:
        self.rate_hz = rate_hz
        self._bus = bus
        self._params = params
        self.fence = Geofence()
        self._mission = bus.subscribe(t.mission)
        self._gpos = bus.subscribe(t.vehicle_global_position)
        self._home = bus.subscribe(t.home_position)
        self._fence_id: int | None = None
        self._last: tuple = ()
        self._last_us = -10**9

    def check(self, lat: float, lon: float, alt: float) -> tuple[bool, bool, bool]:
        """(max horizontal distance, max altitude, custom fence) triggered at a point."""
        p = self._params
        home = self._home.get()
        hor = ver = False
        if home is not None and home.valid_hpos:
            max_hor = float(p["GF_MAX_HOR_DIST"])
            if max_hor > 0:
                n, e = MapProjection(home.lat, home.lon).project(lat, lon)
                hor = math.hypot(n, e) > max_hor
        if home is not None and home.valid_alt:
            max_ver = float(p["GF_MAX_VER_DIST"])
            ver = max_ver > 0 and alt - home.alt > max_ver
        custom = not self.fence.empty and not self.fence.inside(lat, lon)
        return hor, ver, custom

    def update(self, now_us: int) -> None:
        plan = self._mission.get()
        if plan is not None and plan.geofence_id != self._fence_id:
            self._fence_id = plan.geofence_id
            self.fence.load(plan.fence)
        g = self._gpos.get()
        if g is None or not g.lat_lon_valid:
            hor = ver = custom = False
        else:
            hor, ver, custom = self.check(g.lat, g.lon, g.alt)
        action = int(self._params["GF_ACTION"])
        home_required = float(self._params["GF_MAX_HOR_DIST"]) > 0 or \
            float(self._params["GF_MAX_VER_DIST"]) > 0
        key = (hor, ver, custom, action, home_required)
        if key == self._last and now_us - self._last_us < 1_000_000:
            return
        self._last, self._last_us = key, now_us
        self._bus.publish(t.geofence_result, GeofenceResult(
            now_us, hor, ver, custom, action, home_required, hor or ver or custom))
