"""The flight_mode_manager module: picks the flight task for ``vehicle_status.nav_state`` and
publishes its ``trajectory_setpoint`` (PX4 ``flight_mode_manager`` + the navigator modes).

* Tasks run only while armed; a task is (re)activated on every nav-state change and on arming.
* OFFBOARD: nothing is published — the MAVLink receiver publishes the setpoints.
* MANUAL, TERMINATION: nothing (no position control). STAB publishes a
  ``vehicle_attitude_setpoint`` and ACRO a ``vehicle_rates_setpoint`` from the sticks (PX4's
  mc_att_control / mc_rate_control do that; here the controllers only follow setpoints).
* AUTO_TAKEOFF reports completion on ``mission_result`` (finished = True); the commander then
  switches to Hold, as PX4's navigator → commander path, and Hold keeps the takeoff point.
* The navigator part of NAV_TAKEOFF (param7 altitude, m AMSL), DO_REPOSITION (param5/6/7 lat,
  lon deg and alt m AMSL, NaN = keep) and DO_CHANGE_ALTITUDE (param1 alt m AMSL, NaN = keep:
  hold where the vehicle is at the new altitude; as PX4's navigator, only while armed) is read
  from ``vehicle_command`` here; the commander answers those commands (and switches to Hold).

Reads vehicle_status, vehicle_local_position, home_position, vehicle_land_detected,
manual_control_setpoint, vehicle_command. Publishes trajectory_setpoint,
vehicle_attitude_setpoint (STAB only), vehicle_rates_setpoint (ACRO only), mission_result,
mavlink_log.
"""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.geo import MapProjection
from fcu.msg import topics as t
from fcu.msg.commands import MavlinkLog
from fcu.msg.estimate import VehicleLocalPosition
from fcu.msg.mission import MissionResult
from fcu.msg.offboard import TrajectorySetpoint, VehicleAttitudeSetpoint, VehicleRatesSetpoint
from fcu.msg.status import NavState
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
from fcu.params import Parameters, UnknownParameter

CMD_NAV_TAKEOFF = 22
CMD_DO_CHANGE_ALTITUDE = 186
CMD_DO_REPOSITION = 192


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
        }
        self.active: FlightTask | None = None
        self._active_key: tuple[int, bool] | None = None
        self._status = bus.subscribe(t.vehicle_status)
        self._lpos = bus.subscribe(t.vehicle_local_position)
        self._home = bus.subscribe(t.home_position)
        self._land = bus.subscribe(t.vehicle_land_detected)
        self._manual = bus.subscribe(t.manual_control_setpoint)
        self._cmd = bus.subscribe(t.vehicle_command)
        self._finished_sent = False
        self._pending_reposition: tuple[float, float, float, float] | None = None

    def param(self, name: str) -> float | int:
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

    def _armed(self) -> bool:
        status = self._status.get()
        return status is not None and status.armed

    def update(self, now_us: int) -> None:
        status = self._status.get()
        lpos = self._lpos.get()
        self._read_commands(lpos)
        if status is None or lpos is None:
            return
        key = (status.nav_state, status.armed)
        task = self.tasks.get(status.nav_state) if status.armed else None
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
        if key != self._active_key:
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
            return
        if self._pending_reposition is not None and isinstance(task, AutoLoiter):
            x, y, z, yaw = self._pending_reposition
            task.reposition((x, y, z), yaw)
        self._pending_reposition = None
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
        if task.finished and not self._finished_sent:
            bus.publish(t.mission_result, MissionResult(timestamp_us=now_us, finished=True))
            self._finished_sent = True
