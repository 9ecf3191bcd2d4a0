"""The flight_mode_manager module: picks the flight task for ``vehicle_status.nav_state`` and
publishes its ``trajectory_setpoint`` (PX4 ``flight_mode_manager`` + the navigator modes).

* Tasks run only while armed; a task is (re)activated on every nav-state change and on arming.
* OFFBOARD: nothing is published — the MAVLink receiver publishes the setpoints.
* MANUAL, TERMINATION: nothing (no position control). STAB publishes a
  ``vehicle_attitude_setpoint`` and ACRO a ``vehicle_rates_setpoint`` from the sticks (PX4's
  mc_att_control / mc_rate_control do that; here the controllers only follow setpoints).
* AUTO_TAKEOFF reports completion on ``mission_result`` (finished = True); the commander then
  switches to Hold, as PX4's navigator → commander path, and Hold keeps the takeoff point.
* AUTO_MISSION flies the stored plan (:mod:`fcu.navigation.tasks.mission`): each new ``mission``
  publication is checked for feasibility (:mod:`fcu.navigation.mission_feasibility`, PX4's
  texts) and loaded; a changed current item (MISSION_SET_CURRENT) moves the mission there.
  MISSION_START param1 (first item) and DO_SET_MISSION_CURRENT (ACK ACCEPTED / DENIED, as PX4's
  navigator) set the current item. ``mission_result`` carries validity and progress (published
  on change) for the commander and MISSION_CURRENT / MISSION_ITEM_REACHED; the mission's Return
  item and DO_SET_HOME go to the commander as internal ``vehicle_command``.
* MAV_CMD_DO_CHANGE_SPEED (param2 m/s > 0; else the default) sets the horizontal cruise speed
  of the auto tasks (Hold's reposition, Return, Mission, Orbit's approach) until the next mode
  change; ACK ACCEPTED (the navigator answers it, as in PX4).
* ORBIT runs :class:`fcu.navigation.tasks.orbit.Orbit`; DO_ORBIT applies its parameters (the
  commander switches the mode) and ``orbit_status`` is published while it runs.
* The navigator part of NAV_TAKEOFF (param7 altitude, m AMSL), DO_REPOSITION (param5/6/7 lat,
  lon deg and alt m AMSL, NaN = keep) and DO_CHANGE_ALTITUDE (param1 alt m AMSL, NaN = keep:
  hold where the vehicle is at the new altitude; as PX4's navigator, only while armed) is read
  from ``vehicle_command`` here; the commander answers those commands (and switches to Hold).

Reads vehicle_status, vehicle_local_position, home_position, vehicle_land_detected,
manual_control_setpoint, vehicle_command, mission. Publishes trajectory_setpoint,
vehicle_attitude_setpoint (STAB only), vehicle_rates_setpoint (ACRO only), mission_result,
orbit_status, vehicle_command (internal), vehicle_command_ack (DO_SET_MISSION_CURRENT),
mavlink_log.
"""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.geo import MapProjection
from fcu.msg import topics as t
from fcu.msg.commands import MavlinkLog, VehicleCmdResult, VehicleCommandAck
from fcu.msg.estimate import VehicleLocalPosition
from fcu.msg.offboard import TrajectorySetpoint, VehicleAttitudeSetpoint, VehicleRatesSetpoint
from fcu.msg.status import NavState
from fcu.navigation.mission_plan import MissionPlan, issue_command
from fcu.navigation.tasks import (
    Acro,
    AutoLand,
    AutoLoiter,
    AutoRtl,
    AutoTakeoff,
    Descend,
    FlightTask,
    ManualAltitude,
    ManualPosition,
    Stabilized,
    TaskState,
)
from fcu.navigation.tasks.base import MPC_DEFAULTS
from fcu.navigation.tasks.mission import AutoMission
from fcu.navigation.tasks.orbit import Orbit
from fcu.params import Parameters, UnknownParameter

CMD_NAV_TAKEOFF = 22
CMD_DO_ORBIT = 34
CMD_DO_CHANGE_SPEED = 178
CMD_DO_CHANGE_ALTITUDE = 186
CMD_DO_REPOSITION = 192
CMD_DO_SET_MISSION_CURRENT = 224
CMD_MISSION_START = 300


class FlightModeManager:
    """Module "flight_mode_manager" (50 Hz). Constructor: ``(bus, params, rate_hz=50.0)``."""

    name = "flight_mode_manager"

    def __init__(self, bus: Bus, params: Parameters, rate_hz: float = 50.0) -> None:
        self.rate_hz = rate_hz
        self._bus = bus
        self._params = params
        self.tasks: dict[int, FlightTask] = {
            NavState.POSCTL: ManualPosition(),
            NavState.POSITION_SLOW: ManualPosition(),
            NavState.ALTCTL: ManualAltitude(),
            NavState.STAB: Stabilized(),
            NavState.ACRO: Acro(),
            NavState.AUTO_LOITER: AutoLoiter(),
            NavState.AUTO_TAKEOFF: AutoTakeoff(),
            NavState.AUTO_LAND: AutoLand(),
            NavState.AUTO_RTL: AutoRtl(),
            NavState.DESCEND: Descend(),
            NavState.AUTO_MISSION: AutoMission(),
            NavState.ORBIT: Orbit(),
        }
        self.mission: AutoMission = self.tasks[NavState.AUTO_MISSION]  # type: ignore[assignment]
        self.orbit: Orbit = self.tasks[NavState.ORBIT]  # type: ignore[assignment]
        self.active: FlightTask | None = None
        self._active_key: tuple[int, bool, bool] | None = None
        self._status = bus.subscribe(t.vehicle_status)
        self._lpos = bus.subscribe(t.vehicle_local_position)
        self._home = bus.subscribe(t.home_position)
        self._land = bus.subscribe(t.vehicle_land_detected)
        self._manual = bus.subscribe(t.manual_control_setpoint)
        self._cmd = bus.subscribe(t.vehicle_command)
        self._finished_sent = False
        self._pending_reposition: tuple[float, float, float, float] | None = None
        self._pending_orbit: tuple[float, ...] | None = None
        self._plan = MissionPlan(bus)
        self._gpos = bus.subscribe(t.vehicle_global_position)
        self.cruise_override = math.nan
        """m/s from MAV_CMD_DO_CHANGE_SPEED (NaN = MPC_XY_CRUISE); cleared on a mode change."""

    def param(self, name: str) -> float | int:
        if name == "MPC_XY_CRUISE" and math.isfinite(self.cruise_override):
            return self.cruise_override
        try:
            return self._params[name]
        except UnknownParameter:
            if name in MPC_DEFAULTS:
                return MPC_DEFAULTS[name]
            raise

    def _read_commands(self, lpos: VehicleLocalPosition | None) -> None:
        takeoff: AutoTakeoff = self.tasks[NavState.AUTO_TAKEOFF]  # type: ignore[assignment]
        while (c := self._cmd.update()) is not None:
            if c.command == CMD_NAV_TAKEOFF:
                takeoff.requested_alt_amsl = c.param7 if math.isfinite(c.param7) else math.nan
            elif c.command == CMD_DO_REPOSITION and lpos is not None:
                x = y = math.nan
                if math.isfinite(c.param5) and math.isfinite(c.param6) and lpos.xy_global:
                    x, y = MapProjection(lpos.ref_lat, lpos.ref_lon).project(c.param5, c.param6)
                z = -(c.param7 - lpos.ref_alt) if math.isfinite(c.param7) and lpos.z_global else math.nan
                yaw = math.radians(c.param4) if math.isfinite(c.param4) else math.nan
                self._pending_reposition = (x, y, z, yaw)
            elif c.command == CMD_DO_CHANGE_ALTITUDE and lpos is not None and self._armed():
                z = -(c.param1 - lpos.ref_alt) if math.isfinite(c.param1) and lpos.z_global else lpos.z
                self._pending_reposition = (lpos.x, lpos.y, z, math.nan)
            elif c.command == CMD_DO_ORBIT:
                self._pending_orbit = (c.param1, c.param2, c.param3, c.param4, c.param5, c.param6, c.param7)
            elif c.command == CMD_DO_CHANGE_SPEED:
                # PX4 navigator: param2 > 0 sets the cruise speed of the auto modes, else default
                self.cruise_override = c.param2 if math.isfinite(c.param2) and c.param2 > 0 else math.nan
                self._bus.publish(t.vehicle_command_ack, VehicleCommandAck(
                    c.timestamp_us, c.command, int(VehicleCmdResult.ACCEPTED), target_system=c.source_system,
                    target_component=c.source_component, from_external=c.from_external))
            elif c.command == CMD_MISSION_START and math.isfinite(c.param1) and c.param1 >= 0:
                self.mission.set_current(int(c.param1))
            elif c.command == CMD_DO_SET_MISSION_CURRENT:
                ok = self._plan.valid and math.isfinite(c.param1) and c.param1 >= 0 and \
                    self.mission.set_current(int(c.param1), reset_jumps=c.param2 > 0.5)
                self._bus.publish(t.vehicle_command_ack, VehicleCommandAck(
                    c.timestamp_us, c.command,
                    int(VehicleCmdResult.ACCEPTED if ok else VehicleCmdResult.DENIED),
                    target_system=c.source_system, target_component=c.source_component,
                    from_external=c.from_external))

    def _read_mission(self, now_us: int, state: TaskState) -> None:
        """New plans and current-item changes; feasibility when the plan, home or landed change."""
        self._plan.read(self.mission)
        home = state.home
        home_alt = home.alt if home is not None and home.valid_alt else math.nan
        g = self._gpos.get()
        position = (g.lat, g.lon) if g is not None and g.lat_lon_valid else None
        self._plan.check(now_us, home_alt, state.landed, position, self.param)

    def _publish_result(self, now_us: int, task: FlightTask | None) -> None:
        self._plan.publish_result(now_us, self.mission, task is not None and task.finished)

    def _issue(self, now_us: int, command: int, params: tuple[float, ...]) -> None:
        issue_command(self._bus, now_us, command, params, int(self.param("MAV_SYS_ID")),
                      int(self.param("MAV_COMP_ID")))

    def _armed(self) -> bool:
        status = self._status.get()
        return status is not None and status.armed

    def update(self, now_us: int) -> None:
        status = self._status.get()
        lpos = self._lpos.get()
        self._read_commands(lpos)
        if lpos is None:
            return
        land = self._land.get()
        manual = self._manual.get()
        state = TaskState(
            lpos=lpos,
            param=self.param,
            home=self._home.get(),
            landed=True if land is None else land.landed,
            manual=manual if manual is not None and manual.valid else None,
            ref_valid=lpos.z_global,
        )
        self._read_mission(now_us, state)
        if status is None:
            self._publish_result(now_us, None)
            return
        # a failsafe Hold while already in Hold (e.g. a geofence breach during a reposition)
        # holds where the vehicle is, as PX4's navigator re-activates its loiter
        key = (status.nav_state, status.armed, status.failsafe and status.nav_state == NavState.AUTO_LOITER)
        task = self.tasks.get(status.nav_state) if status.armed else None
        if key != self._active_key:
            if self._active_key is not None and key[0] != self._active_key[0]:
                self.cruise_override = math.nan
            previous = self.active
            self._active_key = key
            self.active = task
            self._finished_sent = False
            if task is not None:
                task.texts.clear()
                task.activate(now_us, state)
                hold = previous.handover() if previous is not None else None
                if hold is not None and isinstance(task, AutoLoiter):
                    task.reposition(hold)
        if task is None:
            self._pending_orbit = None
            self._publish_result(now_us, None)
            return
        if self._pending_reposition is not None and isinstance(task, AutoLoiter):
            x, y, z, yaw = self._pending_reposition
            task.reposition((x, y, z), yaw)
        self._pending_reposition = None
        if self._pending_orbit is not None and isinstance(task, Orbit):
            task.apply_command(self._pending_orbit, state)
            self._pending_orbit = None
        sp = task.update(now_us, state)
        bus = self._bus
        for text, sev in task.texts:
            bus.publish(t.mavlink_log, MavlinkLog(timestamp_us=now_us, text=text, severity=sev))
        task.texts.clear()
        if isinstance(sp, TrajectorySetpoint):
            bus.publish(t.trajectory_setpoint, sp)
        elif isinstance(sp, VehicleAttitudeSetpoint):
            bus.publish(t.vehicle_attitude_setpoint, sp)
        elif isinstance(sp, VehicleRatesSetpoint):
            bus.publish(t.vehicle_rates_setpoint, sp)
        if task is self.orbit and task.status is not None:
            bus.publish(t.orbit_status, task.status)
        for command, params in self.mission.commands:
            self._issue(now_us, command, params)
        self.mission.commands.clear()
        self._publish_result(now_us, task)
