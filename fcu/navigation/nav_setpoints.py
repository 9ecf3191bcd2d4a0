"""Shared pieces of the fixed-wing / rover navigator (:mod:`fcu.navigation.navigator`): what it
knows of the vehicle each cycle (:class:`NavContext`), setpoint constructors and PX4's
acceptance radii (``Navigator::get_altitude_acceptance_radius``, ``get_acceptance_radius``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from fcu.geo import MapProjection
from fcu.msg.position_setpoint import (
    NAN,
    SETPOINT_TYPE_IDLE,
    SETPOINT_TYPE_LAND,
    SETPOINT_TYPE_LOITER,
    PositionSetpoint,
)
from fcu.msg.status import VEHICLE_TYPE_FIXED_WING, VEHICLE_TYPE_ROVER

INF = math.inf


@dataclass(slots=True)
class NavContext:
    """The vehicle as the navigator sees it in one cycle.

    Attributes:
        now_us: time of the cycle.
        lat, lon: deg; alt: m AMSL (vehicle_global_position).
        vx, vy: m/s NED ground velocity (vehicle_local_position; 0 when unknown).
        home_lat, home_lon: deg; home_alt: m AMSL; home_valid: home position known (all three).
        landed: land detector's landed flag.
        armed: the vehicle is armed.
        vehicle_type: VEHICLE_TYPE_* of vehicle_status.
        param: parameter lookup by name.
    """

    now_us: int
    lat: float
    lon: float
    alt: float
    vx: float
    vy: float
    home_lat: float
    home_lon: float
    home_alt: float
    home_valid: bool
    landed: bool
    armed: bool
    vehicle_type: int
    param: Callable[[str], float | int]

    @property
    def fixed_wing(self) -> bool:
        return self.vehicle_type == VEHICLE_TYPE_FIXED_WING

    @property
    def rover(self) -> bool:
        return self.vehicle_type == VEHICLE_TYPE_ROVER

    def loiter_radius(self) -> float:
        """NAV_LOITER_RAD, m."""
        return float(self.param("NAV_LOITER_RAD"))

    def base_alt(self) -> float:
        """Home altitude m AMSL, or the vehicle's when home is unknown."""
        return self.home_alt if self.home_valid else self.alt


def horizontal_distance(lat1: float, lon1: float, lat2: float, lon2: float) -> float:
    """m between two points (PX4 ``get_distance_to_next_waypoint``)."""
    n, e = MapProjection(lat1, lon1).project(lat2, lon2)
    return math.hypot(n, e)


def vector_ne(lat1: float, lon1: float, lat2: float, lon2: float) -> tuple[float, float]:
    """(north, east) m from point 1 to point 2."""
    return MapProjection(lat1, lon1).project(lat2, lon2)


def setpoint(type_: int, lat: float, lon: float, alt: float, **fields: float | bool) -> PositionSetpoint:
    """A valid setpoint of ``type_`` (SETPOINT_TYPE_*) at lat/lon deg, alt m AMSL."""
    return PositionSetpoint(valid=True, type=type_, lat=lat, lon=lon, alt=alt, **fields)


def loiter(ctx: NavContext, lat: float, lon: float, alt: float, radius: float = NAN,
           ccw: bool = False, cruising_speed: float = NAN) -> PositionSetpoint:
    """A loiter circle; ``radius`` NaN or 0 = NAV_LOITER_RAD, negative = counter-clockwise."""
    if math.isfinite(radius) and abs(radius) > 1e-3:
        ccw = ccw or radius < 0
        radius = abs(radius)
    else:
        radius = ctx.loiter_radius()
    return setpoint(SETPOINT_TYPE_LOITER, lat, lon, alt, loiter_radius=radius,
                    loiter_direction_counter_clockwise=ccw, cruising_speed=cruising_speed)


def here(ctx: NavContext, type_: int, alt: float = NAN) -> PositionSetpoint:
    """A setpoint of ``type_`` at the vehicle's position (``alt`` NaN = the vehicle's altitude)."""
    return setpoint(type_, ctx.lat, ctx.lon, ctx.alt if math.isnan(alt) else alt)


def idle(ctx: NavContext) -> PositionSetpoint:
    """Stop / do nothing at the vehicle's position (landed vehicles, a rover that arrived)."""
    return here(ctx, SETPOINT_TYPE_IDLE)


def land_here(ctx: NavContext) -> PositionSetpoint:
    """Land at the vehicle's horizontal position, touchdown at the home altitude (the vehicle's
    when home is unknown), loiter radius NAV_LOITER_RAD for a circular fixed-wing approach."""
    return setpoint(SETPOINT_TYPE_LAND, ctx.lat, ctx.lon, ctx.base_alt(), loiter_radius=ctx.loiter_radius())


def altitude_acceptance(ctx: NavContext, next_sp: PositionSetpoint | None = None,
                        on_landing_approach: bool = False) -> float:
    """m: NAV_FW_ALT_RAD for fixed wing (NAV_FW_ALTL_RAD when the next setpoint is a landing,
    infinite on a mission landing approach), infinite for a rover."""
    if ctx.rover or on_landing_approach:
        return INF
    if next_sp is not None and next_sp.valid and next_sp.type == SETPOINT_TYPE_LAND:
        return float(ctx.param("NAV_FW_ALTL_RAD"))
    return float(ctx.param("NAV_FW_ALT_RAD"))


def acceptance(ctx: NavContext) -> float:
    """Horizontal acceptance radius, m (NAV_ACC_RAD)."""
    return float(ctx.param("NAV_ACC_RAD"))


def passed(ctx: NavContext, prev: PositionSetpoint, cur: PositionSetpoint) -> bool:
    """Fixed wing: the vehicle is past ``cur`` along the track ``prev`` → ``cur`` (PX4 treats this
    as reached: line-segment following)."""
    if not prev.valid or not ctx.fixed_wing:
        return False
    pn, pe = vector_ne(prev.lat, prev.lon, cur.lat, cur.lon)
    if math.hypot(pn, pe) < 1e-6:
        return False
    vn, ve = vector_ne(cur.lat, cur.lon, ctx.lat, ctx.lon)
    return pn * vn + pe * ve > 0.0
