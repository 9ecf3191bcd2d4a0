"""The navigator module for fixed wing and rover (PX4 ``src/modules/navigator``): from
``vehicle_status.nav_state`` it publishes ``position_setpoint_triplet`` (global lat/lon deg,
alt m AMSL), which PX4's fixed-wing and rover position controllers follow in the auto modes.

Vehicle types: the navigator only acts when ``vehicle_status.vehicle_type`` is fixed wing or
rover; for a multicopter it publishes nothing and answers no command (the multicopter's auto
modes are :mod:`fcu.navigation.flight_mode_manager`'s flight tasks, which also publish
``mission_result`` — so a run has one of the two, never both: the navigator is in the fixed-wing
and rover app lists of :mod:`hil.startup`, the flight mode manager in the multicopter's).

Modes (PX4's navigator mode classes):

* AUTO_TAKEOFF (``takeoff.cpp``): fixed wing: TAKEOFF at the vehicle's position (NAV_TAKEOFF
  param5/6 if given) to NAV_TAKEOFF param7 (m AMSL), at least MIS_TAKEOFF_ALT above home
  ("Using minimum takeoff altitude: X m"; "Already higher than takeoff altitude"); done once
  above it: the setpoint becomes a LOITER (NAV_LOITER_RAD) around the takeoff point at that
  altitude and ``mission_result.finished`` is published, so the commander switches to Hold, which
  keeps that loiter. Rover: no takeoff (stop, done at once).
* AUTO_LOITER (``loiter.cpp``) and, for fixed wing, ORBIT: landed: IDLE. A fixed wing keeps a
  LOITER it already flies (after takeoff, mission end) or loiters around its position; a rover
  stops (IDLE). DO_REPOSITION (MAVSDK ``goto_location``; param1 ground speed m/s > 0, param3
  loiter radius m, negative = counter-clockwise, param4 yaw deg, param5/6 lat/lon deg, param7
  alt m AMSL; NaN = keep) moves the centre: fixed wing LOITER there (previous = the vehicle's
  position), rover POSITION there, then IDLE within NAV_ACC_RAD. DO_ORBIT (fixed wing: param1
  radius m, negative = counter-clockwise, param5/6/7 centre) and DO_CHANGE_ALTITUDE (param1 m
  AMSL) likewise (PX4's commander switches a fixed wing to Hold for DO_ORBIT: "for fixed wings
  the behavior of orbit is the same as loiter"; the ORBIT nav state is served the same way). Only
  while armed (and a fixed wing in the air), as PX4.
* AUTO_MISSION: :class:`fcu.navigation.nav_mission.NavMission`; plans from the ``mission``
  topic with the feasibility checks of :mod:`fcu.navigation.mission_feasibility` (and, for a
  fixed wing, the landing checks of :mod:`fcu.navigation.fw_feasibility`); MISSION_START
  param1, DO_SET_MISSION_CURRENT (ACK ACCEPTED / DENIED) and MISSION_SET_CURRENT move the current
  item.
* AUTO_RTL, fixed wing with a valid mission that has a landing pattern (DO_LAND_START) and
  RTL_TYPE 1, 2 or 4, or 3 with the pattern closer than home (PX4 ``rtl_mission_fast.cpp``): the
  mission from its DO_LAND_START on, to touchdown (``mission_result`` keeps the mission's own
  progress). Rally points are not used.
* AUTO_RTL otherwise (``rtl_direct.cpp``, home as destination): :class:`fcu.navigation.nav_rtl.NavRtl`
  — fixed wing: climb (LOITER at the entry point), LOITER over home at the return altitude
  (RTL_LOITER_RAD), LOITER down to RTL_DESCEND_ALT, RTL_LAND_DELAY s (−1: stay), POSITION over
  home, LAND at home (circular landing); rover: POSITION at home, IDLE within NAV_ACC_RAD.
* AUTO_LAND (``land.cpp``): fixed wing: LAND at the current position, touchdown at the home
  altitude, no previous (a circular approach of NAV_LOITER_RAD); rover: IDLE.
* Disarmed, no mode runs (PX4: "do not execute any state machine while we are disarmed"): the
  triplet is published invalid; a mode starts on arming (a mission that was flown to its end on
  the ground then restarts at item 0).
* Any other nav state: the triplet is published once as invalid (PX4 ``reset_triplets``).

Without a land detector (no ``vehicle_land_detected`` yet) the vehicle counts as landed while
disarmed and as flying while armed.

MAV_CMD_DO_CHANGE_SPEED (:func:`fcu.navigation.nav_mission.change_speed`) sets
``cruising_speed`` / ``cruising_throttle`` of the setpoints until the next mode change; ACK
ACCEPTED. The triplet is published when it changes.

Reads vehicle_status, vehicle_global_position, vehicle_local_position, home_position,
vehicle_land_detected, mission, vehicle_command. Publishes position_setpoint_triplet,
mission_result, vehicle_command (internal: Return, set home), vehicle_command_ack, mavlink_log.
"""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.msg import topics as t
from fcu.msg.commands import MavlinkLog, Severity, VehicleCmdResult, VehicleCommand, VehicleCommandAck
from fcu.msg.position_setpoint import (
    NAN,
    SETPOINT_TYPE_IDLE,
    SETPOINT_TYPE_LOITER,
    SETPOINT_TYPE_POSITION,
    SETPOINT_TYPE_TAKEOFF,
    PositionSetpoint,
    PositionSetpointTriplet,
)
from fcu.msg.status import VEHICLE_TYPE_FIXED_WING, VEHICLE_TYPE_ROVER, NavState
from fcu.navigation.fw_feasibility import check_fixed_wing_landing
from fcu.navigation.mission_plan import MissionPlan, issue_command
from fcu.navigation.nav_mission import NavMission, change_speed
from fcu.navigation.nav_rtl import NavRtl
from fcu.navigation.nav_setpoints import (
    NavContext,
    acceptance,
    here,
    horizontal_distance,
    idle,
    land_here,
    loiter,
    setpoint,
)
from fcu.navigation.tasks.base import MPC_DEFAULTS
from fcu.params import Parameters, UnknownParameter

CMD_NAV_TAKEOFF = 22
CMD_DO_ORBIT = 34
CMD_DO_CHANGE_SPEED = 178
CMD_DO_CHANGE_ALTITUDE = 186
CMD_DO_REPOSITION = 192
CMD_DO_SET_MISSION_CURRENT = 224
CMD_MISSION_START = 300

REPOSITION_TIMEOUT_US = 1_000_000
"""A DO_REPOSITION / DO_ORBIT waits this long for the commander's switch to Hold / Orbit."""

_NAV_TYPES = (VEHICLE_TYPE_FIXED_WING, VEHICLE_TYPE_ROVER)
_FOREIGN_DEFAULTS: dict[str, float | int] = {**MPC_DEFAULTS, "FW_LND_ANG": 5.0}
"""Other modules' parameters the navigator reads, for stores that lack them (unit tests)."""


class Navigator:
    """Module "navigator" (20 Hz). Constructor: ``(bus, params, rate_hz=20.0)``.

    ``triplet`` is the last published ``position_setpoint_triplet``; ``mission`` the mission
    sequencer; ``rtl`` the return state machine.
    """

    name = "navigator"

    def __init__(self, bus: Bus, params: Parameters, rate_hz: float = 20.0) -> None:
        self.rate_hz = rate_hz
        self._bus = bus
        self._params = params
        self._status = bus.subscribe(t.vehicle_status)
        self._gpos = bus.subscribe(t.vehicle_global_position)
        self._lpos = bus.subscribe(t.vehicle_local_position)
        self._home = bus.subscribe(t.home_position)
        self._land = bus.subscribe(t.vehicle_land_detected)
        self._cmd = bus.subscribe(t.vehicle_command)
        self._plan = MissionPlan(bus)
        self.mission = NavMission()
        self.rtl = NavRtl()
        self._rtl_mission: NavMission | None = None
        self.triplet = PositionSetpointTriplet(0)
        self._dirty = False
        self._invalid_sent = True
        self._key: tuple[int, bool] | None = None
        self._takeoff_alt = NAN
        self._takeoff_latlon = (NAN, NAN)
        self._takeoff_done = False
        self._finished = False
        self._reposition: tuple[int, int, tuple[float, ...]] | None = None
        self._rover_goal = False
        self.cruise_override = NAN
        """m/s from MAV_CMD_DO_CHANGE_SPEED (NaN = default); cleared on a mode change."""
        self.throttle_override = NAN
        """[0, 1] from MAV_CMD_DO_CHANGE_SPEED param3 (NaN = default); cleared on a mode change."""

    def param(self, name: str) -> float | int:
        try:
            return self._params[name]
        except UnknownParameter:
            if name in _FOREIGN_DEFAULTS:
                return _FOREIGN_DEFAULTS[name]
            raise

    # --- inputs --------------------------------------------------------------------------
    def _context(self, now_us: int, status) -> NavContext | None:
        g = self._gpos.get()
        if g is None or not g.lat_lon_valid:
            return None
        lp = self._lpos.get()
        h = self._home.get()
        land = self._land.get()
        home_ok = h is not None and h.valid_alt and h.valid_hpos
        return NavContext(
            now_us=now_us, lat=g.lat, lon=g.lon, alt=g.alt,
            vx=lp.vx if lp is not None else 0.0, vy=lp.vy if lp is not None else 0.0,
            home_lat=h.lat if home_ok else NAN, home_lon=h.lon if home_ok else NAN,
            home_alt=h.alt if home_ok else NAN, home_valid=home_ok,
            landed=not status.armed if land is None else land.landed, armed=status.armed,
            vehicle_type=status.vehicle_type, param=self.param)

    def _ack(self, c: VehicleCommand, result: VehicleCmdResult) -> None:
        self._bus.publish(t.vehicle_command_ack, VehicleCommandAck(
            c.timestamp_us, c.command, int(result), target_system=c.source_system,
            target_component=c.source_component, from_external=c.from_external))

    def _read_commands(self, now_us: int, armed: bool) -> None:
        while (c := self._cmd.update()) is not None:
            cmd = c.command
            if cmd == CMD_NAV_TAKEOFF:
                self._takeoff_alt = c.param7 if math.isfinite(c.param7) else NAN
                self._takeoff_latlon = (c.param5, c.param6)
            elif cmd in (CMD_DO_REPOSITION, CMD_DO_ORBIT, CMD_DO_CHANGE_ALTITUDE):
                if armed:
                    self._reposition = (cmd, now_us, (c.param1, c.param2, c.param3, c.param4, c.param5,
                                                      c.param6, c.param7))
            elif cmd == CMD_DO_CHANGE_SPEED:
                self.cruise_override, self.throttle_override = change_speed(
                    c.param2, c.param3, self.throttle_override)
                self._apply_cruise()
                self._ack(c, VehicleCmdResult.ACCEPTED)
            elif cmd == CMD_MISSION_START and math.isfinite(c.param1) and c.param1 >= 0:
                self.mission.set_current(int(c.param1))
            elif cmd == CMD_DO_SET_MISSION_CURRENT:
                ok = self._plan.valid and math.isfinite(c.param1) and c.param1 >= 0 and \
                    self.mission.set_current(int(c.param1), reset_jumps=c.param2 > 0.5)
                self._ack(c, VehicleCmdResult.ACCEPTED if ok else VehicleCmdResult.DENIED)

    def _apply_cruise(self) -> None:
        tr = self.triplet
        for sp in (tr.previous, tr.current, tr.next):
            if sp.valid:
                sp.cruising_speed, sp.cruising_throttle = self.cruise_override, self.throttle_override
        self._dirty = True

    def _read_mission(self, now_us: int, ctx: NavContext | None) -> None:
        """New plans and current-item changes; feasibility when the plan, home or landed change."""
        self._plan.read(self.mission)
        if ctx is None:
            return
        extra = (lambda items: check_fixed_wing_landing(items, ctx.home_alt, self.param)) if ctx.fixed_wing \
            else None
        self._plan.check(now_us, ctx.home_alt, ctx.landed, (ctx.lat, ctx.lon), self.param, extra)

    # --- outputs -------------------------------------------------------------------------
    def _log(self, now_us: int, text: str, severity: int) -> None:
        self._bus.publish(t.mavlink_log, MavlinkLog(timestamp_us=now_us, text=text, severity=severity))

    def _set(self, prev: PositionSetpoint | None, cur: PositionSetpoint,
             nxt: PositionSetpoint | None) -> None:
        tr = self.triplet
        cruise = self.cruise_override
        new = (prev if prev is not None else PositionSetpoint(), cur,
               nxt if nxt is not None else PositionSetpoint())
        throttle = self.throttle_override
        for sp in new:
            if sp.valid:
                if math.isfinite(cruise):
                    sp.cruising_speed = cruise
                if math.isfinite(throttle):
                    sp.cruising_throttle = throttle
        tr.previous, tr.current, tr.next = new
        self._dirty = True

    def _publish(self, now_us: int) -> None:
        if not self._dirty:
            return
        self._dirty = False
        tr = self.triplet
        self.triplet = PositionSetpointTriplet(now_us, tr.previous, tr.current, tr.next)
        self._bus.publish(t.position_setpoint_triplet, self.triplet)
        self._invalid_sent = not tr.current.valid

    def _publish_result(self, now_us: int) -> None:
        self._plan.publish_result(now_us, self.mission, self._finished)

    def _issue(self, now_us: int, command: int, params: tuple[float, ...]) -> None:
        issue_command(self._bus, now_us, command, params, int(self.param("MAV_SYS_ID")),
                      int(self.param("MAV_COMP_ID")))

    # --- modes ---------------------------------------------------------------------------
    def _activate(self, nav_state: int, ctx: NavContext) -> None:
        self._finished = False
        cur = self.triplet.current
        if nav_state == NavState.AUTO_TAKEOFF:
            self._takeoff_start(ctx)
        elif nav_state in (NavState.AUTO_LOITER, NavState.ORBIT):
            if ctx.landed and not ctx.rover or not ctx.armed:
                self._set(None, idle(ctx), None)
            elif ctx.fixed_wing and cur.valid and cur.type == SETPOINT_TYPE_LOITER:
                self._set(None, cur, None)
            elif ctx.fixed_wing:
                self._set(None, loiter(ctx, ctx.lat, ctx.lon, ctx.alt), None)
            else:
                self._set(None, idle(ctx), None)
        elif nav_state == NavState.AUTO_MISSION:
            self.mission.activate(ctx)
        elif nav_state == NavState.AUTO_RTL:
            self._rtl_mission = self._mission_landing(ctx)
            if self._rtl_mission is not None:
                self._rtl_mission.activate(ctx)
                return
            self.rtl.activate(ctx)
            for text, sev in self.rtl.texts:
                self._log(ctx.now_us, text, sev)
            self.rtl.texts.clear()
            self._set(*self.rtl.triplet)
        elif nav_state == NavState.AUTO_LAND:
            self._set(None, land_here(ctx) if ctx.fixed_wing and not ctx.landed else idle(ctx), None)

    def _mission_landing(self, ctx: NavContext) -> NavMission | None:
        """The mission landing a fixed-wing return flies (RTL_TYPE 1, 2, 4: the mission's landing
        pattern when it has one; 3: when its start is closer than home), or None for the direct
        return home."""
        rtl_type = int(self.param("RTL_TYPE"))
        m = self.mission
        entry = m.landing_entry() if self._plan.valid and ctx.fixed_wing and rtl_type != 0 else None
        if entry is None:
            return None
        if rtl_type == 3 and ctx.home_valid:
            to_home = horizontal_distance(ctx.lat, ctx.lon, ctx.home_lat, ctx.home_lon)
            if to_home <= horizontal_distance(ctx.lat, ctx.lon, entry.lat, entry.lon):
                return None
        landing = NavMission()
        landing.load(m.items, m.mission_id, m.land_start)
        return landing

    def _takeoff_start(self, ctx: NavContext) -> None:
        self._takeoff_done = False
        requested, self._takeoff_alt = self._takeoff_alt, NAN
        lat, lon = self._takeoff_latlon
        self._takeoff_latlon = (NAN, NAN)
        if ctx.rover:
            self._takeoff_done = self._finished = True
            self._set(None, idle(ctx), None)
            return
        min_alt = float(self.param("MIS_TAKEOFF_ALT"))
        min_amsl = ctx.base_alt() + min_alt
        if math.isfinite(requested) and ctx.home_valid:
            alt = requested
            if alt < min_amsl:
                if alt < min_amsl - 0.1:
                    text = f"Using minimum takeoff altitude: {min_alt:.2f} m"
                    self._log(ctx.now_us, text, Severity.CRITICAL)
                alt = min_amsl
        else:
            alt = min_amsl
            self._log(ctx.now_us, f"Using minimum takeoff altitude: {min_alt:.2f} m", Severity.INFO)
        if alt < ctx.alt:
            alt = ctx.alt
            self._log(ctx.now_us, "Already higher than takeoff altitude", Severity.CRITICAL)
        if not (math.isfinite(lat) and math.isfinite(lon)):
            lat, lon = ctx.lat, ctx.lon
        self._set(None, setpoint(SETPOINT_TYPE_TAKEOFF, lat, lon, alt), None)

    def _update_mode(self, nav_state: int, ctx: NavContext) -> None:
        tr = self.triplet
        if nav_state == NavState.AUTO_TAKEOFF:
            cur = tr.current
            if not self._takeoff_done and cur.type == SETPOINT_TYPE_TAKEOFF and ctx.alt > cur.alt:
                self._takeoff_done = self._finished = True
                self._set(None, loiter(ctx, cur.lat, cur.lon, cur.alt), None)
        elif nav_state in (NavState.AUTO_LOITER, NavState.ORBIT):
            self._update_loiter(nav_state, ctx)
        elif nav_state == NavState.AUTO_MISSION:
            m = self.mission
            new = m.update(ctx, tr.previous, tr.current, tr.next)
            if new is not None:
                self._set(*new)
            self._finished = m.finished
            for text, sev in m.texts:
                self._log(ctx.now_us, text, sev)
            m.texts.clear()
            for command, params in m.commands:
                self._issue(ctx.now_us, command, params)
            m.commands.clear()
        elif nav_state == NavState.AUTO_RTL and self._rtl_mission is not None:
            rm = self._rtl_mission
            new = rm.update(ctx, tr.previous, tr.current, tr.next)
            if new is not None:
                self._set(*new)
            rm.texts.clear()
            rm.commands.clear()
        elif nav_state == NavState.AUTO_RTL:
            if self.rtl.update(ctx):
                self._set(*self.rtl.triplet)
            for text, sev in self.rtl.texts:
                self._log(ctx.now_us, text, sev)
            self.rtl.texts.clear()
        elif nav_state == NavState.AUTO_LAND:
            if ctx.landed and tr.current.type != SETPOINT_TYPE_IDLE:
                self._set(None, setpoint(SETPOINT_TYPE_IDLE, tr.current.lat, tr.current.lon, tr.current.alt),
                          None)

    def _update_loiter(self, nav_state: int, ctx: NavContext) -> None:
        rep = self._reposition
        if rep is not None:
            cmd, t_us, p = rep
            if nav_state in (NavState.AUTO_LOITER, NavState.ORBIT):
                self._reposition = None
                self._apply_reposition(cmd, p, ctx)
            elif ctx.now_us - t_us > REPOSITION_TIMEOUT_US:
                self._reposition = None
        cur = self.triplet.current
        if ctx.rover and self._rover_goal and cur.type == SETPOINT_TYPE_POSITION and \
                horizontal_distance(ctx.lat, ctx.lon, cur.lat, cur.lon) <= acceptance(ctx):
            self._rover_goal = False
            self._set(None, setpoint(SETPOINT_TYPE_IDLE, cur.lat, cur.lon, cur.alt), None)

    def _apply_reposition(self, cmd: int, p: tuple[float, ...], ctx: NavContext) -> None:
        """DO_REPOSITION / DO_ORBIT / DO_CHANGE_ALTITUDE (PX4 navigator's reposition triplet)."""
        if ctx.fixed_wing and ctx.landed:
            return
        cur = self.triplet.current
        loitering = cur.valid and cur.type == SETPOINT_TYPE_LOITER
        base_lat, base_lon = (cur.lat, cur.lon) if loitering else (ctx.lat, ctx.lon)
        usable = cur.valid and math.isfinite(cur.alt) and cur.type != SETPOINT_TYPE_IDLE
        base_alt = cur.alt if usable else ctx.alt
        speed = NAN
        radius = cur.loiter_radius if loitering else NAN
        ccw = loitering and cur.loiter_direction_counter_clockwise
        if cmd == CMD_DO_CHANGE_ALTITUDE:
            lat, lon = base_lat, base_lon
            alt = p[0] if math.isfinite(p[0]) else base_alt
        else:
            lat = p[4] if math.isfinite(p[4]) else base_lat
            lon = p[5] if math.isfinite(p[5]) else base_lon
            alt = p[6] if math.isfinite(p[6]) else base_alt
            if cmd == CMD_DO_REPOSITION:
                speed = p[0] if math.isfinite(p[0]) and p[0] > 0 else NAN
                if math.isfinite(p[2]) and abs(p[2]) > 1e-3:
                    radius, ccw = abs(p[2]), p[2] < 0
            elif math.isfinite(p[0]) and abs(p[0]) > 1e-3:
                radius, ccw = abs(p[0]), p[0] < 0
        if math.isfinite(speed):
            self.cruise_override = speed
        prev = here(ctx, SETPOINT_TYPE_POSITION)
        yaw = math.radians(p[3]) if cmd == CMD_DO_REPOSITION and math.isfinite(p[3]) else NAN
        if ctx.rover:
            self._rover_goal = True
            self._set(prev, setpoint(SETPOINT_TYPE_POSITION, lat, lon, alt, yaw=yaw), None)
        else:
            sp = loiter(ctx, lat, lon, alt, radius=radius, ccw=ccw)
            sp.yaw = yaw
            self._set(prev, sp, None)

    # --- cycle ---------------------------------------------------------------------------
    def update(self, now_us: int) -> None:
        status = self._status.get()
        if status is None or status.vehicle_type not in _NAV_TYPES:
            while self._cmd.update() is not None:
                pass
            return
        self._read_commands(now_us, status.armed)
        ctx = self._context(now_us, status)
        self._read_mission(now_us, ctx)
        if ctx is None:
            self._publish_result(now_us)
            return
        nav_state = status.nav_state
        key = (nav_state, status.armed)
        active = nav_state in (NavState.AUTO_TAKEOFF, NavState.AUTO_LOITER, NavState.AUTO_MISSION,
                               NavState.AUTO_RTL, NavState.AUTO_LAND) or \
            nav_state == NavState.ORBIT and ctx.fixed_wing
        if key != self._key:
            if self._key is not None and nav_state != self._key[0]:
                self.cruise_override = self.throttle_override = NAN
            self._key = key
            self._rover_goal = False
            if active and status.armed:
                self._activate(nav_state, ctx)
            elif active:
                self._finished = False
                self._set(None, PositionSetpoint(), None)
        if not active:
            if not self._invalid_sent:
                self._set(None, PositionSetpoint(), None)
        elif status.armed:
            self._update_mode(nav_state, ctx)
        self._publish(now_us)
        self._publish_result(now_us)
