"""The rover modules ``rover_differential``, ``rover_ackermann``, ``rover_mecanum`` (PX4 v1.16
``src/modules/rover_*``): one scheduler module per steering type, built from the shared stages.

Each tick (100 Hz, PX4's 10 ms):

1. read vehicle_status (nav_state, arming), vehicle_control_mode, the attitude / local position /
   angular velocity estimate;
2. on a nav_state change reset the mode state and every stage (a stage forgets its setpoint);
3. the mode publishes its setpoints (:class:`fcu.control.rover.modes.DriveModes`): Manual, Acro,
   Stabilized, Position from ``manual_control_setpoint``; Mission, RTL, Hold (AUTO_LOITER) from
   ``position_setpoint_triplet``; Offboard from each new ``trajectory_setpoint``; any other
   mode stops the rover;
4. armed: the stages run in PX4's order, each only with its control-mode flag:
   position (flag_control_position_enabled) → attitude (attitude) → rate (rates) → speed
   (velocity) → actuators (allocation). A stage that has a finite setpoint overwrites the
   setpoints below it, which is the seed's hierarchy: a setpoint published directly on a rover_*
   topic survives only where no higher stage runs with a finite setpoint (hence the NaNs the
   Offboard table asks for). With the direct_actuator flag no stage publishes and
   actuator_motors / actuator_servos come from the user. If a running stage's parameters are
   not set up (``sanity_failures``, PX4's runSanityChecks) the rover is stopped instead;
5. disarmed: every stage is reset and zero commands are published (PX4: reset and stop; the
   output module turns them into disarmed values).

Offboard's flags select the stages as the commander's Offboard table does: position → all;
velocity → speed, attitude, rate, actuators; attitude → attitude, rate, actuators; body_rate →
rate, actuators; thrust_and_torque → actuators only; direct_actuator → none.
"""

from __future__ import annotations

from fcu.bus import Bus
from fcu.control.rover.actuators import ActControl
from fcu.control.rover.modes import DriveModes
from fcu.control.rover.position import PosControl
from fcu.control.rover.stages import AckermannRateControl, AttControl, SpeedControl, WheelRateControl
from fcu.control.rover.state import RoverState
from fcu.msg.status import NavState, VehicleControlMode
from fcu.msg.topics import (
    manual_control_setpoint,
    offboard_control_mode,
    position_setpoint_triplet,
    trajectory_setpoint,
    vehicle_angular_velocity,
    vehicle_attitude,
    vehicle_control_mode,
    vehicle_local_position,
    vehicle_status,
)
from fcu.params import Parameters

_AUTO = frozenset({NavState.AUTO_MISSION, NavState.AUTO_RTL, NavState.AUTO_LOITER})


class RoverModule:
    """A rover module; use :class:`RoverDifferential`, :class:`RoverAckermann` or
    :class:`RoverMecanum`.

    Args:
        bus, params: the run's bus and parameter store (RO_*, RD_/RA_/RM_*, PP_*, NAV_ACC_RAD,
            CA_R_REV).
        rate_hz: scheduler rate, default PX4's 100 Hz.

    Attributes:
        pos_control, att_control, rate_control, speed_control, act_control: the stages.
        modes: the setpoint generation.
        state: the vehicle as last read.
        sanity_failures: parameters that stopped the rover at the last armed tick ([] = none).
    """

    name = "rover"
    kind = "differential"

    def __init__(self, bus: Bus, params: Parameters, rate_hz: float = 100.0) -> None:
        self.rate_hz = rate_hz
        self._params = params
        self._gen = params.generation
        kind = self.kind
        self.state = RoverState()
        self.modes = DriveModes(bus, params, kind)
        self.pos_control = PosControl(bus, params, kind)
        self.att_control = AttControl(bus, params)
        if kind == "ackermann":
            self.rate_control: WheelRateControl | AckermannRateControl = AckermannRateControl(bus, params)
        else:
            track = "RM_WHEEL_TRACK" if kind == "mecanum" else "RD_WHEEL_TRACK"
            self.rate_control = WheelRateControl(bus, params, track)
        self.speed_control = SpeedControl(bus, params, kind)
        self.act_control = ActControl(bus, params, kind)
        self._stages = (self.pos_control, self.att_control, self.rate_control, self.speed_control,
                        self.act_control)
        self._status = bus.subscribe(vehicle_status)
        self._mode = bus.subscribe(vehicle_control_mode)
        self._att = bus.subscribe(vehicle_attitude)
        self._lpos = bus.subscribe(vehicle_local_position)
        self._rates = bus.subscribe(vehicle_angular_velocity)
        self._manual = bus.subscribe(manual_control_setpoint)
        self._ocm = bus.subscribe(offboard_control_mode)
        self._traj = bus.subscribe(trajectory_setpoint)
        self._triplet = bus.subscribe(position_setpoint_triplet)
        self.nav_state = -1
        self.control_mode = VehicleControlMode(0)
        self.sanity_failures: list[str] = []
        self._stage_failures: tuple[list[str], ...] = tuple(stage.sanity() for stage in self._stages)

    def reset(self) -> None:
        """Forget every setpoint and integrator (mode change, disarm)."""
        self.modes.reset()
        for stage in self._stages:
            stage.reset()

    def _read(self) -> None:
        if self._params.generation != self._gen:
            self._gen = self._params.generation
            for stage in self._stages:
                stage.refresh()
            self._stage_failures = tuple(stage.sanity() for stage in self._stages)
        st = self.state
        att = self._att.update()
        if att is not None:
            st.set_attitude(att)
        lp = self._lpos.update()
        if lp is not None:
            st.set_local_position(lp)
        rates = self._rates.update()
        if rates is not None:
            st.set_rates(rates)
        mode = self._mode.update()
        if mode is not None:
            self.control_mode = mode
        status = self._status.update()
        if status is not None and status.nav_state != self.nav_state:
            self.nav_state = status.nav_state
            self.reset()

    def _generate(self, now_us: int) -> None:
        nav = self.nav_state
        modes = self.modes
        if nav == NavState.OFFBOARD:
            traj = self._traj.update()
            if traj is not None:
                modes.offboard(now_us, self._ocm.peek(), traj, self.state)
            return
        if nav in _AUTO:
            updated = self._triplet.update() is not None
            modes.auto(now_us, self._triplet.peek(), self.state, updated)
            self.pos_control.acceptance_radius = modes.acceptance_radius
            return
        manual = self._manual.peek()
        if manual is None or nav not in (NavState.MANUAL, NavState.ACRO, NavState.STAB, NavState.POSCTL):
            modes.stop(now_us)
        elif nav == NavState.MANUAL:
            modes.manual(now_us, manual)
        elif nav == NavState.ACRO:
            modes.acro(now_us, manual)
        elif nav == NavState.STAB:
            modes.stabilized(now_us, manual, self.state)
        else:
            modes.position(now_us, manual, self.state)

    def _running(self, m: VehicleControlMode) -> tuple[bool, bool, bool, bool, bool]:
        return (m.flag_control_position_enabled, m.flag_control_attitude_enabled,
                m.flag_control_rates_enabled, m.flag_control_velocity_enabled,
                m.flag_control_allocation_enabled)

    def update(self, now_us: int) -> None:
        self._read()
        self._generate(now_us)
        m = self.control_mode
        if not m.flag_armed:
            self.reset()
            self.sanity_failures = []
            self.act_control.stop(now_us)
            return
        pos, att, rate, speed, act = running = self._running(m)
        sf = self._stage_failures
        if any(on and f for on, f in zip(running, sf, strict=True)):
            self.sanity_failures = [n for on, f in zip(running, sf, strict=True) if on for n in f]
            self.act_control.stop(now_us)
            return
        if self.sanity_failures:
            self.sanity_failures = []
        st = self.state
        if pos:
            self.pos_control.update(now_us, st)
        if att:
            self.att_control.update(now_us, st)
        if rate:
            self.rate_control.update(now_us, st)
        if speed:
            self.speed_control.update(now_us, st)
        if act:
            self.act_control.update(now_us)


class RoverDifferential(RoverModule):
    """Module ``rover_differential`` (skid steer; CA_AIRFRAME 6, airframe 10048)."""

    name = "rover_differential"
    kind = "differential"


class RoverAckermann(RoverModule):
    """Module ``rover_ackermann`` (steered front wheels; CA_AIRFRAME 5, airframe 10045)."""

    name = "rover_ackermann"
    kind = "ackermann"


class RoverMecanum(RoverModule):
    """Module ``rover_mecanum`` (holonomic; CA_AIRFRAME 13, airframe 10049)."""

    name = "rover_mecanum"
    kind = "mecanum"


CA_AIRFRAME_ROVERS: dict[int, type[RoverModule]] = {5: RoverAckermann, 6: RoverDifferential, 13: RoverMecanum}
"""PX4 v1.16 CA_AIRFRAME values of the rover types (5 Rover (Ackermann), 6 Rover (Differential),
13 Rover (Mecanum))."""


def rover_module_for(params: Parameters) -> type[RoverModule]:
    """The rover module an airframe asks for. PX4 starts it from the airframe's start script
    (``rc.rover_<type>_defaults`` sets VEHICLE_TYPE and CA_AIRFRAME); here CA_AIRFRAME decides,
    differential when it names no rover type."""
    airframe = int(params["CA_AIRFRAME"]) if "CA_AIRFRAME" in params else 6
    return CA_AIRFRAME_ROVERS.get(airframe, RoverDifferential)
