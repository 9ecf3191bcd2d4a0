"""AUTO_RTL of the fixed-wing / rover navigator (PX4 navigator ``rtl_direct.cpp``, RTL_TYPE 0 with
home as the destination), as ``position_setpoint_triplet`` setpoints.

Fixed wing, phases (``phase``):

* CLIMB: LOITER (NAV_LOITER_RAD) at the entry point up to the return altitude (PX4's
  LOITER_TO_ALT); left within NAV_FW_ALT_RAD of it. Skipped when already that high.
* RETURN: LOITER over home at the return altitude, previous = where the return starts; left
  within NAV_ACC_RAD + the loiter radius of home.
* DESCEND: LOITER over home at RTL_DESCEND_ALT above home (never above the return altitude);
  left within NAV_FW_ALT_RAD of it.
* HOLD: keep loitering RTL_LAND_DELAY s (−1: stay in the loiter).
* LAND: LAND at home, touchdown at the home altitude, no previous: the position controller's
  circular landing on the loiter circle over home (no straight approach is defined).

Return altitude (m above home): the multicopter's rule (:func:`fcu.navigation.tasks.rtl.return_height`:
RTL_RETURN_ALT, RTL_CONE_ANG, RTL_MIN_DIST; PX4 ``RTL::computeReturnAltitude`` is common to all
vehicle types). Texts: "RTL: start return at N m (M m above destination)", "RTL: land at
destination".

Rover: POSITION at home (previous = where it starts), IDLE (stop) within NAV_ACC_RAD.
"""

from __future__ import annotations

import math
from enum import Enum

from fcu.msg.commands import Severity
from fcu.msg.position_setpoint import (
    SETPOINT_TYPE_IDLE,
    SETPOINT_TYPE_LAND,
    SETPOINT_TYPE_POSITION,
    PositionSetpoint,
)
from fcu.navigation.nav_setpoints import NavContext, acceptance, here, horizontal_distance, loiter, setpoint
from fcu.navigation.tasks.rtl import return_height


class RtlPhase(Enum):
    CLIMB = 1
    RETURN = 2
    DESCEND = 3
    HOLD = 4
    LAND = 5
    DRIVE = 6
    ARRIVED = 7


class NavRtl:
    """The return: :meth:`activate` on entering AUTO_RTL, :meth:`update` each cycle (True when
    ``triplet`` — (previous, current, next) — changed); ``texts`` for the operator."""

    def __init__(self) -> None:
        self.phase = RtlPhase.CLIMB
        self.triplet: tuple[PositionSetpoint, PositionSetpoint, PositionSetpoint] = (
            PositionSetpoint(), PositionSetpoint(), PositionSetpoint())
        self.texts: list[tuple[str, int]] = []
        self.return_alt = math.nan
        """m AMSL."""
        self.descend_alt = math.nan
        """m AMSL."""
        self._home = (0.0, 0.0, 0.0)
        self._hold_start_us = 0

    def activate(self, ctx: NavContext) -> None:
        if ctx.home_valid:
            self._home = (ctx.home_lat, ctx.home_lon, ctx.home_alt)
        else:
            self._home = (ctx.lat, ctx.lon, ctx.alt)
        hlat, hlon, halt = self._home
        start = here(ctx, SETPOINT_TYPE_POSITION)
        if ctx.rover:
            self.phase = RtlPhase.DRIVE
            self.triplet = (start, setpoint(SETPOINT_TYPE_POSITION, hlat, hlon, halt), PositionSetpoint())
            return
        dist = horizontal_distance(ctx.lat, ctx.lon, hlat, hlon)
        height = return_height(dist, ctx.alt - halt, ctx.param)
        self.return_alt = halt + height
        self.descend_alt = halt + min(float(ctx.param("RTL_DESCEND_ALT")), height)
        text = f"RTL: start return at {int(self.return_alt)} m ({int(height)} m above destination)"
        self.texts.append((text, Severity.INFO))
        if ctx.alt < self.return_alt - float(ctx.param("NAV_FW_ALT_RAD")):
            self.phase = RtlPhase.CLIMB
            none = PositionSetpoint()
            self.triplet = (none, loiter(ctx, ctx.lat, ctx.lon, self.return_alt), none)
        else:
            self._go(RtlPhase.RETURN, ctx)

    def _go(self, phase: RtlPhase, ctx: NavContext) -> None:
        self.phase = phase
        hlat, hlon, halt = self._home
        none = PositionSetpoint()
        if phase == RtlPhase.RETURN:
            self.triplet = (here(ctx, SETPOINT_TYPE_POSITION), loiter(ctx, hlat, hlon, self.return_alt), none)
        elif phase == RtlPhase.DESCEND:
            self.triplet = (none, loiter(ctx, hlat, hlon, self.descend_alt), none)
        elif phase == RtlPhase.HOLD:
            self._hold_start_us = ctx.now_us
        elif phase == RtlPhase.LAND:
            self.texts.append(("RTL: land at destination", Severity.INFO))
            radius = self.triplet[1].loiter_radius
            self.triplet = (none, setpoint(SETPOINT_TYPE_LAND, hlat, hlon, halt, loiter_radius=radius), none)

    def update(self, ctx: NavContext) -> bool:
        phase = self.phase
        cur = self.triplet[1]
        if phase == RtlPhase.DRIVE:
            if horizontal_distance(ctx.lat, ctx.lon, cur.lat, cur.lon) <= acceptance(ctx):
                self.phase = RtlPhase.ARRIVED
                self.triplet = (PositionSetpoint(), setpoint(SETPOINT_TYPE_IDLE, cur.lat, cur.lon, cur.alt),
                                PositionSetpoint())
                return True
            return False
        alt_acc = float(ctx.param("NAV_FW_ALT_RAD"))
        d_xy = horizontal_distance(ctx.lat, ctx.lon, cur.lat, cur.lon)
        if phase == RtlPhase.CLIMB and ctx.alt >= self.return_alt - alt_acc:
            self._go(RtlPhase.RETURN, ctx)
            return True
        if phase == RtlPhase.RETURN and d_xy <= acceptance(ctx) + cur.loiter_radius:
            if self.descend_alt < self.return_alt - 0.1:
                self._go(RtlPhase.DESCEND, ctx)
            else:
                self._go(RtlPhase.HOLD, ctx)
            return True
        if phase == RtlPhase.DESCEND and abs(ctx.alt - self.descend_alt) <= alt_acc:
            self._go(RtlPhase.HOLD, ctx)
            return False
        if phase == RtlPhase.HOLD:
            delay = float(ctx.param("RTL_LAND_DELAY"))
            if delay >= 0 and ctx.now_us - self._hold_start_us >= delay * 1e6:
                self._go(RtlPhase.LAND, ctx)
                return True
        return False
