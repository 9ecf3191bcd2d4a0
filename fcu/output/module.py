"""The output module: actuator_motors / actuator_servos → every output driver, each cycle.

Reads ``actuator_motors``, ``actuator_servos``, ``actuator_armed`` (if anyone publishes it; else
``vehicle_status``: armed, and nav_state TERMINATION → termination) and runs one
:class:`~fcu.output.mixer.OutputMixer` per output group that any driver uses (PWM_MAIN,
UAVCAN_EC, UAVCAN_SV). Publishes ``actuator_outputs`` (one message per cycle for each group
that has at least one output function; the first group if none has) and,
at 10 Hz, ``esc_status`` from drivers that receive ESC telemetry.

Also reads ``vehicle_command`` (its own queue) for MAV_CMD_DO_SET_ACTUATOR (187): with param7
(index) 0, param1..6 become the values of the "Offboard Actuator Set 1..6" functions (301..306),
as PX4's FunctionActuatorSet; live while armed or prearmed; nobody ACKs it (PX4's commander
ignores it as handled elsewhere). When the vehicle arms while a real output is not allowed to
arm (no ``arm=1``), a warning STATUSTEXT names it (PX4 itself has no such permission).

In direct_actuator offboard mode PX4 feeds ActuatorMotors/ActuatorServos from the external
side straight into these outputs; since this module only reads those topics, that path needs
nothing special here (the allocator simply does not publish).
"""

from __future__ import annotations

from collections.abc import Sequence

from fcu.bus import Bus
from fcu.msg.commands import MavlinkLog, Severity
from fcu.msg.outputs import NUM_ACTUATOR_OUTPUTS, ActuatorOutputs, OutputPrearmStatus
from fcu.msg.status import NavState
from fcu.msg.topics import (
    actuator_armed,
    actuator_motors,
    actuator_outputs,
    actuator_servos,
    actuator_test,
    esc_status,
    mavlink_log,
    output_prearm_status,
    vehicle_command,
    vehicle_status,
)
from fcu.output.command import OutputCommand
from fcu.output.mixer import ArmState, ChannelConfig, OutputMixer

GROUP_ORDER = ("PWM_MAIN", "UAVCAN_EC", "UAVCAN_SV")

RIG_FILE_FOR_GROUP = {
    "PWM_MAIN": "config/rigs/pi_sysfs_pwm_2esc.params",
    "UAVCAN_EC": "config/rigs/dronecan_4esc.params",
    "UAVCAN_SV": "config/rigs/dronecan_4esc.params",
}
"""A rig file in this repository that maps output functions for a group."""
ESC_STATUS_PERIOD_US = 100_000
PREARM_PERIOD_US = 100_000
"""The pre-arm state is evaluated at 10 Hz (PX4 runs its health checks at 10 Hz)."""
PREARM_REPUBLISH_US = 1_000_000
CMD_DO_SET_ACTUATOR = 187
NUM_ACTUATOR_SETS = 6
_NAN = float("nan")
_EPS = 1.1920929e-07


def _c_index(x: float) -> int:
    """``(int)(x + 0.5f)``; NaN/inf → −1 (no index)."""
    return int(x + 0.5) if x - x == 0.0 else -1


class OutputModule:
    """Drives every configured output driver from the actuator topics.

    Args:
        bus: the topic bus.
        params: the parameter store (fcu.output.params declared).
        drivers: opened output drivers (``drivers.output.open_output``); each has ``groups``,
            ``configure(group, ChannelConfig)``, ``write(OutputCommand)``, ``poll(now_us)``.
        rate_hz: output cycle rate (PX4: the rate-loop rate, 400 Hz).
    """

    name = "output"

    def __init__(self, bus: Bus, params, drivers: Sequence, rate_hz: float = 400.0) -> None:
        self.bus = bus
        self.params = params
        self.drivers = list(drivers)
        self.rate_hz = rate_hz
        self._motors = bus.subscribe(actuator_motors)
        self._servos = bus.subscribe(actuator_servos)
        self._status = bus.subscribe(vehicle_status)
        self._armed = bus.subscribe(actuator_armed)
        self._tests = bus.subscribe(actuator_test)
        self._commands = bus.subscribe(vehicle_command)
        self.actuator_set: tuple[float, ...] = (_NAN,) * NUM_ACTUATOR_SETS
        """Offboard Actuator Set 1..6 values (MAV_CMD_DO_SET_ACTUATOR), NaN = not set."""
        self._was_armed = False
        self._start_reported = False
        used = {g for d in self.drivers for g in d.groups}
        self.groups: tuple[str, ...] = tuple(g for g in GROUP_ORDER if g in used)
        self._normalized = any(getattr(d, "wants_normalized", False) for d in self.drivers)
        self._esc_sources = [d for d in self.drivers if hasattr(d, "esc_status")]
        self.mixers: dict[str, OutputMixer] = {}
        self.arm = ArmState()
        self._param_gen = -1
        self._next_esc_us = 0
        self._next_prearm_us = 0
        self._prearm_sent_us = -PREARM_REPUBLISH_US
        self._prearm: tuple[str, ...] | None = None
        self._health_sources = [d for d in self.drivers if hasattr(d, "prearm_reasons")]
        self._health: dict[str, tuple[str, ...]] = {}
        self._load_params()

    def _load_params(self) -> None:
        p = self.params
        self._param_gen = p.generation
        fac = float(p["THR_MDL_FAC"])
        for g in self.groups:
            cfg = ChannelConfig.from_params(p, g)
            m = self.mixers.get(g)
            if m is None:
                self.mixers[g] = m = OutputMixer(cfg, fac)
            else:
                m.set_config(cfg, self.arm.armed)
                m.thr_mdl_fac = fac
            for d in self.drivers:
                if g in d.groups:
                    d.configure(g, m.config)
        active = tuple(g for g in self.groups if self.mixers[g].config.highest_enabled() >= 0)
        self._published_groups = active or self.groups[:1]

    def unmapped_warnings(self) -> list[str]:
        """One text per driver none of whose groups has an output function mapped: such a
        driver only ever sends disarmed values (PX4 drives no channel without a function)."""
        out = []
        for d in self.drivers:
            if not getattr(d, "real", False):
                continue
            if any(self.mixers[g].config.highest_enabled() >= 0 for g in d.groups if g in self.mixers):
                continue
            names = " / ".join(f"{g}_FUNCn" for g in d.groups)
            out.append(f"{d.name}: no output function mapped ({names} all 0), it sends disarmed values "
                       f"only; set them, e.g. --params-file {RIG_FILE_FOR_GROUP[d.groups[0]]}")
        return out

    def _arm_state(self) -> ArmState:
        a = self._armed.get()
        if a is not None:
            return ArmState(a.armed, a.prearmed, a.lockdown, a.kill, a.termination)
        s = self._status.get()
        if s is None:
            return ArmState()
        return ArmState(armed=s.armed, termination=s.nav_state == NavState.TERMINATION)

    def update(self, now_us: int) -> None:
        if self.params.generation != self._param_gen:
            self._load_params()
        arm = self.arm = self._arm_state()
        m = self._motors.get()
        s = self._servos.get()
        motors = m.control if m is not None else None
        rev = m.reversible_flags if m is not None else 0
        servos = s.control if s is not None else None
        tests = []
        if self._tests.updated():
            while (t := self._tests.update()) is not None:
                tests.append(t)
        if self._commands.updated():
            while (c := self._commands.update()) is not None:
                if c.command == CMD_DO_SET_ACTUATOR and _c_index(c.param7) == 0:
                    self.actuator_set = (c.param1, c.param2, c.param3, c.param4, float(c.param5),
                                         float(c.param6))
        if not self._start_reported:
            self._start_reported = True
            for text in self.unmapped_warnings():
                self.bus.publish(mavlink_log, MavlinkLog(now_us, text, Severity.WARNING))
        if now_us >= self._next_prearm_us:
            self._next_prearm_us = now_us + PREARM_PERIOD_US
            self._publish_prearm(now_us)
        if arm.armed != self._was_armed:
            self._was_armed = arm.armed
            if arm.armed:
                for reason in self.prearm_check():
                    self.bus.publish(mavlink_log, MavlinkLog(now_us, reason, Severity.WARNING))
        values: dict[str, tuple[float, ...]] = {}
        stops: dict[str, bool] = {}
        aset = self.actuator_set
        for g, mixer in self.mixers.items():
            values[g] = mixer.update(now_us, motors, rev, servos, arm, tests, aset)
            stops[g] = mixer.stop_motors
        stop = not arm.armed or arm.lockdown or arm.kill
        live = arm.armed and not (arm.lockdown or arm.kill or arm.termination)
        gated_m: tuple[float, ...] = ()
        gated_s: tuple[float, ...] = ()
        if self._normalized:
            if motors is not None:
                if live:
                    gated_m = tuple(_NAN if (c < -_EPS and not rev & (1 << k)) else c
                                    for k, c in enumerate(motors))
                else:
                    gated_m = (_NAN,) * len(motors)
            if servos is not None:
                if live or (arm.prearmed and not arm.lockdown and not arm.kill):
                    gated_s = tuple(servos)
                else:
                    gated_s = (_NAN,) * len(servos)
        cmd = OutputCommand(now_us, values, stop, arm.armed, gated_m, gated_s, stops)
        for d in self.drivers:
            d.write(cmd)
            d.poll(now_us)
        pad = NUM_ACTUATOR_OUTPUTS
        for g, v in values.items():
            if g not in self._published_groups:
                continue
            n = len(v)
            out = v + (0.0,) * (pad - n) if n < pad else v[:pad]
            self.bus.publish(actuator_outputs, ActuatorOutputs(now_us, n, out, g))
        if self._esc_sources and now_us >= self._next_esc_us:
            self._next_esc_us = now_us + ESC_STATUS_PERIOD_US
            for d in self._esc_sources:
                st = d.esc_status(now_us)
                if st is not None:
                    self.bus.publish(esc_status, st)
                    break

    def prearm_check(self) -> list[str]:
        """:meth:`not_ready` plus the real outputs with no function mapped (warned at arming)."""
        return self.not_ready() + self.unmapped_warnings()

    def not_ready(self) -> list[str]:
        """Reasons arming must be refused (empty = OK): a real output not configured to arm,
        closed, or not ready by its own account (a driver's optional ``prearm_reasons()``, e.g.
        a CAN bus that is down). Published as ``output_prearm_status``; the commander's
        ``OutputCheck`` turns each into a pre-arm failure."""
        out = []
        for d in self.drivers:
            if getattr(d, "real", False) and not d.allow_arm:
                out.append(f"Output {d.name} not enabled for arming (add arm=1)")
            if d.closed:
                out.append(f"Output {d.name} closed")
            ready = getattr(d, "prearm_reasons", None)
            if ready is not None:
                out.extend(ready())
        return out

    def _publish_prearm(self, now_us: int) -> None:
        for d in self._health_sources:
            now = tuple(d.prearm_reasons())
            was = self._health.get(d.name, ())
            if now != was:
                self._health[d.name] = now
                for r in now:
                    if r not in was:
                        self.bus.publish(mavlink_log, MavlinkLog(now_us, r, Severity.CRITICAL))
                if was and not now:
                    self.bus.publish(mavlink_log, MavlinkLog(now_us, f"Output {d.name} ready again",
                                                             Severity.INFO))
        reasons = tuple(self.not_ready())
        if reasons != self._prearm or now_us - self._prearm_sent_us >= PREARM_REPUBLISH_US:
            self._prearm = reasons
            self._prearm_sent_us = now_us
            self.bus.publish(output_prearm_status, OutputPrearmStatus(now_us, reasons))

    def close(self) -> None:
        """Disarm and close every driver; one that fails does not keep the others open."""
        errors = []
        for d in self.drivers:
            try:
                d.close()
            except Exception as exc:  # noqa: BLE001 - the next driver must still be closed
                errors.append(exc)
        if errors:
            raise errors[0]
