"""AUTO_MISSION of the fixed-wing / rover navigator (PX4 navigator ``mission.cpp``,
``mission_base.cpp``, ``mission_block.cpp``): the stored mission as ``position_setpoint_triplet``
(previous = where the current leg starts, current = the item, next = the following position item).

Items (``mission_item_to_position_setpoint`` / ``is_mission_item_reached``):

* NAV_WAYPOINT → POSITION; reached within NAV_ACC_RAD (fixed wing: or once past it along the
  previous → current track) and the altitude acceptance (NAV_FW_ALT_RAD, NAV_FW_ALTL_RAD before a
  NAV_LAND, none on a landing approach after DO_LAND_START and for rovers). No hold time (that is
  a multicopter's).
* NAV_LOITER_UNLIM / NAV_LOITER_TIME / NAV_LOITER_TO_ALT → LOITER (param3 radius, negative =
  counter-clockwise, 0 = NAV_LOITER_RAD); reached within NAV_ACC_RAD + radius and the altitude
  acceptance; then LOITER_TIME holds param1 s, LOITER_UNLIM is never left. A rover drives to a
  loiter item's point (POSITION).
* NAV_TAKEOFF → fixed wing: TAKEOFF to the item's altitude (at least MIS_TAKEOFF_ALT above
  home), reached once above it; rover: POSITION reached within NAV_ACC_RAD.
* NAV_LAND → fixed wing: LAND at the item (touchdown altitude = the item's), previous = the
  approach (the item before it); reached when the land detector lands. Rover: POSITION, then stop.
* DO_LAND_START marks the landing sequence (the altitude acceptance is off from there to the
  NAV_LAND, as PX4's ``fw_on_mission_landing``); DO_CHANGE_SPEED (:func:`change_speed`) sets the
  cruising speed / throttle of the following setpoints; DO_SET_HOME and
  NAV_RETURN_TO_LAUNCH are issued to the commander; DO_JUMP as the multicopter mission
  (``getNonJumpItem``); NAV_DELAY holds param1 s; other DO_ items pass.

A fixed wing on the ground whose first position item is not a takeoff takes off first (TAKEOFF to
the item's altitude, at least MIS_TAKEOFF_ALT). After the last item: "Mission finished, landed"
(IDLE) or "Mission finished, loitering" (fixed wing: LOITER at the last setpoint; rover: stop) and
``finished``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from fcu.mission.items import (
    CMD_DO_JUMP,
    CMD_DO_LAND_START,
    CMD_NAV_LAND,
    CMD_NAV_LOITER_TIME,
    CMD_NAV_LOITER_TO_ALT,
    CMD_NAV_LOITER_UNLIM,
    CMD_NAV_RETURN_TO_LAUNCH,
    CMD_NAV_TAKEOFF,
    CMD_NAV_WAYPOINT,
    FRAME_MISSION,
    StoredItem,
)
from fcu.msg.commands import Severity
from fcu.msg.position_setpoint import (
    NAN,
    SETPOINT_TYPE_IDLE,
    SETPOINT_TYPE_LAND,
    SETPOINT_TYPE_LOITER,
    SETPOINT_TYPE_POSITION,
    SETPOINT_TYPE_TAKEOFF,
    PositionSetpoint,
)
from fcu.navigation.mission_feasibility import (
    CMD_DO_CHANGE_SPEED,
    CMD_DO_SET_HOME,
    CMD_NAV_DELAY,
    POSITION_COMMANDS,
    item_amsl,
)
from fcu.navigation.mission_jumps import MAX_JUMP_ITERATION, MissionSequence, resolve_jumps
from fcu.navigation.nav_setpoints import (
    NavContext,
    acceptance,
    altitude_acceptance,
    here,
    horizontal_distance,
    idle,
    loiter,
    passed,
    setpoint,
)

_LOITERS = (CMD_NAV_LOITER_UNLIM, CMD_NAV_LOITER_TIME, CMD_NAV_LOITER_TO_ALT)


def change_speed(speed: float, throttle_pct: float, throttle: float) -> tuple[float, float]:
    """(cruising speed m/s, cruising throttle 0..1) after a DO_CHANGE_SPEED with param2 ``speed``
    and param3 ``throttle_pct`` (PX4 navigator): a speed > 0 is taken and the throttle kept; else
    the speed returns to the default (NaN) and a throttle > 0 % is taken, else the default too."""
    if math.isfinite(speed) and speed > 0:
        return speed, throttle
    return NAN, throttle_pct / 100.0 if math.isfinite(throttle_pct) and throttle_pct > 0 else NAN


class NavMission(MissionSequence):
    """Mission sequencing for fixed wing and rover. The navigator loads plans with :meth:`load`,
    moves the current item with :meth:`set_current`, calls :meth:`activate` on entering the mode
    and :meth:`update` each cycle; progress in ``current``, ``reached``, ``started``,
    ``complete``, ``finished``; ``commands`` collects (command, params) for the commander and
    ``texts`` the operator messages."""

    def __init__(self) -> None:
        self._init_sequence()
        self.finished = False
        self.cruise = NAN
        """m/s from DO_CHANGE_SPEED items (NaN = the controller's default)."""
        self.throttle = NAN
        """[0, 1] from DO_CHANGE_SPEED items (param3 %; NaN = the controller's default)."""
        self.texts: list[tuple[str, int]] = []
        self._land_start = -1
        self._takeoff_first = False
        self._reached_us = -1
        self._hold_s = 0.0
        self._delay = False

    # --- plan ----------------------------------------------------------------------------
    def load(self, items: Sequence[StoredItem], mission_id: int, current_seq: int) -> None:
        """A new mission: start at ``current_seq`` with fresh jump counters (speed changes and
        ``finished`` cleared, DO_LAND_START located)."""
        super().load(items, mission_id, current_seq)
        self.finished = False
        self.cruise = self.throttle = NAN
        self._land_start = next((i for i, it in enumerate(self.items) if it.nav_cmd == CMD_DO_LAND_START), -1)

    @property
    def land_start(self) -> int:
        """Index of the mission's DO_LAND_START (−1: none)."""
        return self._land_start

    def landing_entry(self) -> StoredItem | None:
        """The first position item after DO_LAND_START (where a mission landing starts), or None."""
        if self._land_start < 0:
            return None
        return next((it for it in self.items[self._land_start + 1:] if it.nav_cmd in POSITION_COMMANDS), None)

    def set_current(self, seq: int, reset_jumps: bool = False) -> bool:
        """MISSION_SET_CURRENT / DO_SET_MISSION_CURRENT / MISSION_START param1; False if ``seq``
        is not in the mission (``finished`` cleared otherwise)."""
        if not super().set_current(seq, reset_jumps):
            return False
        self.finished = False
        return True

    # --- life cycle ----------------------------------------------------------------------
    def activate(self, ctx: NavContext) -> None:
        if self.complete and ctx.landed:
            self.current, self.reached, self.complete = 0, -1, False
            self._jumps = [0] * len(self.items)
        self.finished = False
        self.started = True
        self._entered = False
        self._takeoff_first = False

    def update(self, ctx: NavContext, prev: PositionSetpoint, cur: PositionSetpoint,
               nxt: PositionSetpoint) -> tuple[PositionSetpoint, PositionSetpoint, PositionSetpoint] | None:
        """The new (previous, current, next) when they change, else None. ``prev``/``cur``/``nxt``
        are the triplet last published."""
        new = self._update(ctx, prev, cur, nxt)
        if new is not None:
            for sp in new[1:]:
                if sp.valid:
                    sp.cruising_speed, sp.cruising_throttle = self.cruise, self.throttle
        return new

    def _update(self, ctx: NavContext, prev: PositionSetpoint, cur: PositionSetpoint, nxt: PositionSetpoint):
        if not self._entered:
            self._entered = True
            if self.complete or not self.items:
                return self._end(ctx, cur)
            return self._enter(ctx, self.current, cur)
        if self.complete:
            return None
        it = self.items[self.current]
        if self._takeoff_first:
            if ctx.alt > cur.alt:
                self._takeoff_first = False
                return self._position_item(ctx, it, cur)
            return None
        if not self._item_reached(ctx, it, prev, cur, nxt):
            return None
        return self._advance(ctx, cur)

    # --- items ---------------------------------------------------------------------------
    def _advance(self, ctx: NavContext, cur: PositionSetpoint):
        self.reached = self.current
        it = self.items[self.current]
        if it.nav_cmd == CMD_NAV_RETURN_TO_LAUNCH:
            self.commands.append((CMD_NAV_RETURN_TO_LAUNCH, ()))
            self.complete = True
            return None
        return self._enter(ctx, self.current + 1, cur)

    def _enter(self, ctx: NavContext, idx: int, cur: PositionSetpoint):
        """Run the non-position items from ``idx`` on; the setpoints of the first position item."""
        for _ in range(len(self.items) + MAX_JUMP_ITERATION):
            resolved = resolve_jumps(self.items, self._jumps, idx)
            if resolved is None:
                return self._end(ctx, cur)
            self.current = resolved
            it = self.items[resolved]
            self._reached_us, self._hold_s, self._delay = -1, 0.0, False
            self._takeoff_first = False
            if it.nav_cmd in POSITION_COMMANDS:
                if ctx.fixed_wing and ctx.landed and it.nav_cmd not in (CMD_NAV_TAKEOFF, CMD_NAV_LAND):
                    self._takeoff_first = True
                    alt = max(self._alt(ctx, it), ctx.base_alt() + float(ctx.param("MIS_TAKEOFF_ALT")))
                    return (PositionSetpoint(), setpoint(SETPOINT_TYPE_TAKEOFF, ctx.lat, ctx.lon, alt),
                            PositionSetpoint())
                return self._position_item(ctx, it, cur)
            if it.nav_cmd == CMD_NAV_RETURN_TO_LAUNCH:
                self.reached = resolved
                self.commands.append((CMD_NAV_RETURN_TO_LAUNCH, ()))
                self.complete = True
                return None
            if it.nav_cmd == CMD_NAV_DELAY:
                self._delay, self._hold_s = True, max(0.0, it.params[0])
                self._reached_us = ctx.now_us
                return None
            if it.nav_cmd == CMD_DO_CHANGE_SPEED:
                speed = it.params[1]
                self.cruise, self.throttle = change_speed(speed, it.params[2], self.throttle)
            elif it.nav_cmd == CMD_DO_SET_HOME:
                lat, lon, alt = (it.params[4], it.params[5], it.params[6]) if it.frame == FRAME_MISSION else \
                    (it.lat, it.lon, it.altitude)
                self.commands.append((CMD_DO_SET_HOME, (it.params[0], NAN, NAN, NAN, lat, lon, alt)))
            self.reached = resolved
            idx = resolved + 1
        return self._end(ctx, cur)

    def _alt(self, ctx: NavContext, it: StoredItem) -> float:
        return item_amsl(it, ctx.home_alt if ctx.home_valid else ctx.alt)

    def _item_setpoint(self, ctx: NavContext, it: StoredItem) -> PositionSetpoint:
        cmd, alt = it.nav_cmd, self._alt(ctx, it)
        if cmd in _LOITERS and ctx.fixed_wing:
            return loiter(ctx, it.lat, it.lon, alt, radius=it.params[2])
        if cmd == CMD_NAV_TAKEOFF and ctx.fixed_wing:
            alt = max(alt, ctx.base_alt() + float(ctx.param("MIS_TAKEOFF_ALT")))
            lat, lon = (it.lat, it.lon) if it.lat or it.lon else (ctx.lat, ctx.lon)
            return setpoint(SETPOINT_TYPE_TAKEOFF, lat, lon, alt)
        if cmd == CMD_NAV_LAND and ctx.fixed_wing:
            return setpoint(SETPOINT_TYPE_LAND, it.lat, it.lon, alt, loiter_radius=ctx.loiter_radius())
        acc = it.params[1] if cmd == CMD_NAV_WAYPOINT and it.params[1] > 0 else NAN
        return setpoint(SETPOINT_TYPE_POSITION, it.lat, it.lon, alt, acceptance_radius=acc)

    def _next_setpoint(self, ctx: NavContext) -> PositionSetpoint:
        for it in self.items[self.current + 1:]:
            if it.nav_cmd == CMD_DO_JUMP:
                break
            if it.nav_cmd in POSITION_COMMANDS:
                return self._item_setpoint(ctx, it)
        return PositionSetpoint()

    def _position_item(self, ctx: NavContext, it: StoredItem, cur: PositionSetpoint):
        prev = cur if cur.valid and cur.type != SETPOINT_TYPE_IDLE else here(ctx, SETPOINT_TYPE_POSITION)
        if prev.type == SETPOINT_TYPE_TAKEOFF:
            prev = setpoint(SETPOINT_TYPE_POSITION, prev.lat, prev.lon, prev.alt)
        return prev, self._item_setpoint(ctx, it), self._next_setpoint(ctx)

    def _on_landing_approach(self, ctx: NavContext) -> bool:
        return ctx.fixed_wing and 0 <= self._land_start < self.current and \
            any(it.nav_cmd == CMD_NAV_LAND for it in self.items[self.current:])

    def _item_reached(self, ctx: NavContext, it: StoredItem, prev: PositionSetpoint, cur: PositionSetpoint,
                      nxt: PositionSetpoint) -> bool:
        now = ctx.now_us
        if self._delay:
            return now - self._reached_us >= self._hold_s * 1e6
        if self._reached_us < 0:
            if not self._position_reached(ctx, it, prev, cur, nxt):
                return False
            self._reached_us = now
            if it.nav_cmd == CMD_NAV_LOITER_TIME:
                self._hold_s = max(0.0, it.params[0])
            elif it.nav_cmd == CMD_NAV_LOITER_UNLIM:
                self._hold_s = math.inf
        return now - self._reached_us >= self._hold_s * 1e6

    def _position_reached(self, ctx: NavContext, it: StoredItem, prev: PositionSetpoint,
                          cur: PositionSetpoint, nxt: PositionSetpoint) -> bool:
        cmd = it.nav_cmd
        if cmd == CMD_NAV_LAND and ctx.fixed_wing:
            return ctx.landed
        if cmd == CMD_NAV_TAKEOFF and ctx.fixed_wing:
            return ctx.alt > cur.alt
        d_xy = horizontal_distance(ctx.lat, ctx.lon, cur.lat, cur.lon)
        d_z = abs(ctx.alt - cur.alt) if math.isfinite(cur.alt) else 0.0
        alt_acc = altitude_acceptance(ctx, nxt, self._on_landing_approach(ctx))
        acc = acceptance(ctx)
        if cur.type == SETPOINT_TYPE_LOITER:
            return d_xy <= acc + cur.loiter_radius and d_z <= alt_acc
        return (d_xy <= acc or passed(ctx, prev, cur)) and d_z <= alt_acc

    def _end(self, ctx: NavContext, cur: PositionSetpoint):
        if ctx.fixed_wing and not ctx.landed:
            self.texts.append(("Mission finished, loitering", Severity.INFO))
            c = cur if cur.valid and cur.type != SETPOINT_TYPE_IDLE else here(ctx, SETPOINT_TYPE_POSITION)
            is_loiter = c.type == SETPOINT_TYPE_LOITER
            current = loiter(ctx, c.lat, c.lon, c.alt, radius=c.loiter_radius if is_loiter else NAN,
                             ccw=is_loiter and c.loiter_direction_counter_clockwise)
        else:
            text = "Mission finished, landed" if ctx.landed else "Mission finished, loitering"
            self.texts.append((text, Severity.INFO))
            current = setpoint(SETPOINT_TYPE_IDLE, cur.lat, cur.lon, cur.alt) if ctx.rover and cur.valid \
                else idle(ctx)
        self._jumps = [0] * len(self.items)
        self.complete = self.finished = True
        return PositionSetpoint(), current, PositionSetpoint()
