"""AUTO_RTL of the fixed-wing / rover navigator (PX4 navigator ``rtl_direct.cpp``, home as the
destination), as ``position_setpoint_triplet`` setpoints.

Fixed wing, phases (``phase``, PX4's ``RTLState``):

* CLIMB (entered below the return altitude): LOITER (NAV_LOITER_RAD) at the entry point at the
  return altitude (PX4's loiter-to-altitude); left within NAV_ACC_RAD + radius and NAV_FW_ALT_RAD.
* RETURN (MOVE_TO_LOITER): LOITER over home at the return altitude with RTL_LOITER_RAD, previous
  = where the return starts; left within NAV_ACC_RAD + radius and NAV_FW_ALT_RAD.
* DESCEND (LOITER_DOWN): LOITER over home at RTL_DESCEND_ALT above home (never above the return
  altitude), next = the LAND at home; left within NAV_ACC_RAD + radius and NAV_FW_ALT_RAD.
* HOLD (LOITER_HOLD): keep loitering RTL_LAND_DELAY s; −1: for good ("RTL: completed, loitering").
* TO_LAND (MOVE_TO_LAND_HOVER): POSITION at home at the loiter altitude, no previous; reached
  within NAV_ACC_RAD.
* LAND: LAND at home, touchdown at the home altitude, no previous (fw_pos_control's circular
  landing, NAV_LOITER_RAD); "RTL: land at destination".

Landed when Return starts: IDLE (PX4: no return from the ground). Return altitude (m above home):
the multicopter's rule (:func:`fcu.navigation.tasks.rtl.return_height`: RTL_RETURN_ALT,
RTL_CONE_ANG, RTL_MIN_DIST; PX4's ``computeReturnAltitude`` is common to all vehicle types).
Text on start: "RTL: start return at N m (M m above destination)" (rounded up, as PX4).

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
from fcu.navigation.nav_setpoints import (
    NavContext,
    acceptance,
    here,
    horizontal_distance,
    idle,
    loiter,
    setpoint,
)
from fcu.navigation.tasks.rtl import return_height


class RtlPhase(Enum):
    CLIMB = 1
    RETURN = 2
    DESCEND = 3
    HOLD = 4
    TO_LAND = 5
    LAND = 6
    DRIVE = 7
    IDLE = 8


class NavRtl:
    """The return: :meth:`activate` on entering AUTO_RTL, :meth:`update` each cycle (True when
    ``triplet`` — (previous, current, next) — changed); ``texts`` for the operator."""

    def __init__(self) -> None:
        self.phase = RtlPhase.IDLE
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
        none = PositionSetpoint()
        if ctx.rover:
            self.phase = RtlPhase.DRIVE
            start = here(ctx, SETPOINT_TYPE_POSITION)
            self.triplet = (start, setpoint(SETPOINT_TYPE_POSITION, hlat, hlon, halt), none)
            return
        dist = horizontal_distance(ctx.lat, ctx.lon, hlat, hlon)
        height = return_height(dist, ctx.alt - halt, ctx.param)
        self.return_alt = halt + height
        self.descend_alt = min(halt + float(ctx.param("RTL_DESCEND_ALT")), self.return_alt)
        self.texts.append((f"RTL: start return at {math.ceil(self.return_alt)} m "
                           f"({math.ceil(height)} m above destination)", Severity.INFO))
        if ctx.landed:
            self.phase = RtlPhase.IDLE
            self.triplet = (none, idle(ctx), none)
        elif ctx.alt < self.return_alt:
            self.phase = RtlPhase.CLIMB
            self.triplet = (none, loiter(ctx, ctx.lat, ctx.lon, self.return_alt), none)
        else:
            self._go(RtlPhase.RETURN, ctx)

    def _go(self, phase: RtlPhase, ctx: NavContext) -> None:
        self.phase = phase
        hlat, hlon, halt = self._home
        none = PositionSetpoint()
        radius = float(ctx.param("RTL_LOITER_RAD"))
        if phase == RtlPhase.RETURN:
            start = here(ctx, SETPOINT_TYPE_POSITION)
            self.triplet = (start, loiter(ctx, hlat, hlon, self.return_alt, radius), none)
        elif phase == RtlPhase.DESCEND:
            land = setpoint(SETPOINT_TYPE_LAND, hlat, hlon, halt)
            self.triplet = (none, loiter(ctx, hlat, hlon, self.descend_alt, radius), land)
        elif phase == RtlPhase.HOLD:
            self._hold_start_us = ctx.now_us
            if float(ctx.param("RTL_LAND_DELAY")) < 0:
                self.texts.append(("RTL: completed, loitering", Severity.INFO))
        elif phase == RtlPhase.TO_LAND:
            self.triplet = (none, setpoint(SETPOINT_TYPE_POSITION, hlat, hlon, self.descend_alt), none)
        elif phase == RtlPhase.LAND:
            self.texts.append(("RTL: land at destination", Severity.INFO))
            land = setpoint(SETPOINT_TYPE_LAND, hlat, hlon, halt, loiter_radius=ctx.loiter_radius())
            self.triplet = (none, land, none)

    def update(self, ctx: NavContext) -> bool:
        phase = self.phase
        cur = self.triplet[1]
        d_xy = horizontal_distance(ctx.lat, ctx.lon, cur.lat, cur.lon)
        acc = acceptance(ctx)
        if phase == RtlPhase.DRIVE:
            if d_xy > acc:
                return False
            self.phase = RtlPhase.IDLE
            self.triplet = (PositionSetpoint(), setpoint(SETPOINT_TYPE_IDLE, cur.lat, cur.lon, cur.alt),
                            PositionSetpoint())
            return True
        on_circle = d_xy <= acc + cur.loiter_radius and \
            abs(ctx.alt - cur.alt) <= float(ctx.param("NAV_FW_ALT_RAD"))
        if phase == RtlPhase.CLIMB and on_circle:
            self._go(RtlPhase.RETURN, ctx)
        elif phase == RtlPhase.RETURN and on_circle:
            self._go(RtlPhase.DESCEND, ctx)
        elif phase == RtlPhase.DESCEND and on_circle:
            self._go(RtlPhase.HOLD, ctx)
            return False
        elif phase == RtlPhase.HOLD:
            delay = float(ctx.param("RTL_LAND_DELAY"))
            if delay < 0 or ctx.now_us - self._hold_start_us < delay * 1e6:
                return False
            self._go(RtlPhase.TO_LAND, ctx)
        elif phase == RtlPhase.TO_LAND and d_xy <= acc:
            self._go(RtlPhase.LAND, ctx)
        else:
            return False
        return True
