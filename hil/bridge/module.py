"""The bridge's two scheduler modules: what the simulator sends in, what the autopilot commands out.

:class:`SimulatorSense` runs first in each tick (a world sense module, before the estimator):
it publishes every message the link received (see :mod:`hil.bridge.protocol` for the topics,
frames and units), tells the operator what happens to the simulator (console and STATUSTEXT),
says once which estimation source the run uses, and declares the simulator lost when it stops.

:class:`SimulatorAct` runs after the allocator (the world act module): it turns
``actuator_motors`` / ``actuator_servos`` into the 16 HIL_ACTUATOR_CONTROLS channels and the
armed flag; in lockstep the clock sends the reply, without lockstep this module does. Like PX4's
``SimulatorMavlink::send_esc_telemetry`` it also publishes a made-up ``esc_status`` from the
controls (current 1 + 15·|u| A when armed, rpm u·6000, temperature 20 + 40·|u| °C, the battery's
voltage; ESCs up to the last channel with a function), so ESC telemetry streams have data.

**Estimation source** (printed and sent as STATUSTEXT once, 1 s of simulator time after the
first HIL_SENSOR or at the first HIL_GPS): ``sensors`` (attitude from the IMU, + mag when sent;
position from HIL_GPS, + baro when sent) when the simulator sends HIL_GPS, else ``groundtruth``
(attitude and position from HIL_STATE_QUATERNION, PX4's ground-truth option), else ``none``.
The estimator follows: with ``groundtruth`` and EMU_EKF_SRC at 0 (auto, which would fuse the IMU
for attitude as soon as HIL_SENSOR arrives) the bridge sets EMU_EKF_SRC to 1 (ground truth);
with ``sensors`` auto already fuses the sensor topics. An EMU_EKF_SRC set by the user is kept.

**A simulator that stops** (no HIL_SENSOR for the URL's ``timeout``, default 1 s wall): a
CRITICAL STATUSTEXT and console line "Simulator lost", the sensor and ground-truth topics stop
(so the estimator's outputs age and the commander's estimate checks and failsafes act, on the
wall clock the :class:`hil.clock.SimulatorClock` falls back to), a forced disarm is requested
(the vehicle has no world any more; PX4 itself would freeze in lockstep), and the controls
stay disarmed until the vehicle has been disarmed, so a simulator that reconnects never gets
live motors from an arming it did not see.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from fcu.bus import Bus
from fcu.msg.commands import MavlinkLog, VehicleCommand
from fcu.msg.outputs import CONNECTED_ESC_MAX, ESC_CONNECTION_TYPE_PPM, EscReport, EscStatus
from fcu.msg.topics import (
    actuator_armed,
    actuator_motors,
    actuator_servos,
    battery_status,
    differential_pressure,
    distance_sensor,
    esc_status,
    mavlink_log,
    sensor_accel,
    sensor_baro,
    sensor_gps,
    sensor_gyro,
    sensor_mag,
    sensor_optical_flow,
    vehicle_angular_velocity_groundtruth,
    vehicle_attitude_groundtruth,
    vehicle_command,
    vehicle_global_position_groundtruth,
    vehicle_local_position_groundtruth,
    vehicle_status,
)
from fcu.params import Parameters
from hil.bridge.link import SimulatorLink
from hil.bridge.protocol import Decoder, channel_functions, controls_from_outputs

_TOPICS = {t.name: t for t in (
    sensor_accel, sensor_gyro, sensor_mag, sensor_baro, sensor_gps, differential_pressure,
    distance_sensor, sensor_optical_flow, vehicle_angular_velocity_groundtruth,
    vehicle_attitude_groundtruth, vehicle_local_position_groundtruth,
    vehicle_global_position_groundtruth)}

EKF_SRC_AUTO, EKF_SRC_GROUNDTRUTH = 0, 1
"""EMU_EKF_SRC values (fcu.estimator.params)."""
SOURCE_DETECT_US = 1_000_000
"""Simulator time after the first HIL_SENSOR by which the estimation source is decided."""
MAV_CMD_COMPONENT_ARM_DISARM = 400
FORCE_MAGIC = 21196


def console(text: str) -> None:
    """Default operator console: one line on stdout."""
    print(f"fcu-emu: {text}", flush=True)


class SimulatorSense:
    """Publishes what the simulator sent (see the module docstring).

    Args:
        bus: the topic bus.
        link: the simulator link.
        say: where operator messages go besides STATUSTEXT (default: stdout).
        rate_hz: the tick rate (it must run every tick).
        params: the parameter store (EMU_EKF_SRC, see the module docstring); None = leave it.

    Attributes:
        decoder: the :class:`hil.bridge.protocol.Decoder` (counters of rejected fields).
        estimation_source: "sensors" | "groundtruth" | "none", or None until decided.
        seen: names of the MAVLink messages received at least once.
    """

    name = "simulator_mavlink"

    def __init__(self, bus: Bus, link: SimulatorLink, say: Callable[[str], None] = console,
                 rate_hz: float = 400.0, params: Parameters | None = None) -> None:
        self.bus = bus
        self.params = params
        self.link = link
        self.say = say
        self.rate_hz = rate_hz
        self.decoder = Decoder()
        self.estimation_source: str | None = None
        self.seen: set[str] = set()
        self._pubs = {name: bus.advertise(t) for name, t in _TOPICS.items()}
        self._log = bus.advertise(mavlink_log)
        self._command = bus.advertise(vehicle_command)
        self._status = bus.subscribe(vehicle_status)
        self._generation = 0
        self._first_sensor_us: int | None = None
        self._start_wall = time.monotonic()
        self._waiting_said = False
        self._handlers = {
            "HIL_SENSOR": self.decoder.sensor_messages,
            "HIL_GPS": self.decoder.gps_messages,
            "HIL_STATE_QUATERNION": self.decoder.groundtruth_messages,
            "DISTANCE_SENSOR": self.decoder.distance_messages,
            "HIL_OPTICAL_FLOW": self.decoder.optical_flow_messages,
        }

    def _tell(self, severity: int, text: str, now_us: int) -> None:
        self.say(text)
        self._log.publish(MavlinkLog(now_us, text, severity))

    def update(self, now_us: int) -> None:
        link = self.link
        if not link.lockstep:
            link.poll(now_us)
            if link.started and not link.lost and time.monotonic() - link.last_sensor_wall > link.timeout_s:
                link.mark_lost(f"no HIL_SENSOR for {link.timeout_s:g} s")
        if link.connection_generation != self._generation:
            self._generation = link.connection_generation
            self.decoder.reset()
        pubs, handlers, seen = self._pubs, self._handlers, self.seen
        lockstep = link.lockstep
        for m, sample_us in link.take_inbox():
            kind = m.get_type()
            seen.add(kind)
            handler = handlers.get(kind)
            if handler is None:
                continue
            if sample_us > now_us or not lockstep:  # real time: the simulator's clock is not ours
                sample_us = now_us
            for name, msg in handler(m, now_us, sample_us):
                pubs[name].publish(msg)
            if kind == "HIL_SENSOR" and self._first_sensor_us is None:
                self._first_sensor_us = now_us
        while link.events:
            severity, text = link.events.popleft()
            if text.startswith("Simulator lost"):
                text += "; outputs disarmed"
                self._disarm(now_us)
            self._tell(severity, text, now_us)
        silent_s = time.monotonic() - self._start_wall
        if not link.started and not self._waiting_said and silent_s > link.timeout_s:
            self._waiting_said = True
            self._tell(4, f"No HIL_SENSOR from the simulator yet ({link.description}); "
                       "waiting, outputs disarmed", now_us)
        if self.estimation_source is None and self._first_sensor_us is not None:
            if "HIL_GPS" in seen or now_us - self._first_sensor_us >= SOURCE_DETECT_US:
                self._announce_source(now_us)

    def _announce_source(self, now_us: int) -> None:
        seen = self.seen
        p = self.params
        forced = int(p["EMU_EKF_SRC"]) if p is not None and "EMU_EKF_SRC" in p else EKF_SRC_AUTO
        if forced == EKF_SRC_GROUNDTRUTH:
            self.estimation_source = "groundtruth"
            self._tell(6, "Estimation: ground truth (HIL_STATE_QUATERNION; EMU_EKF_SRC 1 set)", now_us)
            return
        if "HIL_GPS" in seen:
            self.estimation_source = "sensors"
            published = self._published()
            text = "Estimation: sensors (attitude: IMU" + (" + mag" if "sensor_mag" in published else "")
            text += ", position: HIL_GPS" + (" + baro" if "sensor_baro" in published else "") + ")"
        elif "HIL_STATE_QUATERNION" in seen:
            self.estimation_source = "groundtruth"
            text = "Estimation: ground truth (HIL_STATE_QUATERNION; the simulator sends no HIL_GPS)"
            if p is not None and "EMU_EKF_SRC" in p and forced == EKF_SRC_AUTO:
                p.set("EMU_EKF_SRC", EKF_SRC_GROUNDTRUTH)
            elif forced != EKF_SRC_AUTO:
                text = ("Estimation: sensors only (EMU_EKF_SRC set): no position, the simulator sends "
                        "no HIL_GPS")
                self.estimation_source = "sensors"
        else:
            self.estimation_source = "none"
            text = "Estimation: none (the simulator sends neither HIL_GPS nor HIL_STATE_QUATERNION)"
        self._tell(6, text, now_us)

    def _published(self) -> set[str]:
        return {name for name, t in _TOPICS.items() if self.bus.generation(t) > 0}

    def _disarm(self, now_us: int) -> None:
        status = self._status.get()
        if status is not None and status.armed:
            self._command.publish(VehicleCommand(
                now_us, MAV_CMD_COMPONENT_ARM_DISARM, 0.0, float(FORCE_MAGIC), source_system=1,
                source_component=1, from_external=False))


class SimulatorAct:
    """Sets the reply's controls from the actuator topics (see the module docstring).

    Args:
        bus, params: the topic bus and parameters (PWM_MAIN_FUNCn, CA_ROTOR_COUNT, THR_MDL_FAC).
        link: the simulator link.
        rate_hz: the tick rate.

    Attributes:
        functions: the output function of each of the 16 channels.
        controls: the last controls set.
    """

    name = "simulator_mavlink_tx"

    def __init__(self, bus: Bus, params: Parameters, link: SimulatorLink, rate_hz: float = 400.0) -> None:
        self.params = params
        self.link = link
        self.rate_hz = rate_hz
        self._motors = bus.subscribe(actuator_motors)
        self._servos = bus.subscribe(actuator_servos)
        self._armed = bus.subscribe(actuator_armed)
        self._status = bus.subscribe(vehicle_status)
        self._battery = bus.subscribe(battery_status)
        self._esc_pub = bus.advertise(esc_status)
        self._esc_counter = 0
        self._gen = -1
        self._hold_disarmed = False
        self._losses = 0
        self.functions: tuple[int, ...] = ()
        self.controls: tuple[float, ...] = ()
        self._fac = 0.0

    def _load(self) -> None:
        p = self.params
        self._gen = p.generation
        funcs = [int(p[f"PWM_MAIN_FUNC{i}"]) if f"PWM_MAIN_FUNC{i}" in p else 0 for i in range(1, 17)]
        rotors = int(p["CA_ROTOR_COUNT"]) if "CA_ROTOR_COUNT" in p else 4
        servos = int(p["CA_SV_CS_COUNT"]) if "CA_SV_CS_COUNT" in p else 0
        self.functions = channel_functions(funcs, rotors, servos)
        self._fac = float(p["THR_MDL_FAC"]) if "THR_MDL_FAC" in p else 0.0

    def update(self, now_us: int) -> None:
        if self.params.generation != self._gen:
            self._load()
        link = self.link
        status = self._status.get()
        armed = status is not None and status.armed
        arm = self._armed.get()
        killed = arm is not None and (arm.kill or arm.lockdown or arm.termination)
        if link.stats.losses != self._losses:
            self._losses = link.stats.losses
            self._hold_disarmed = True
        if self._hold_disarmed and not armed:
            self._hold_disarmed = False
        live = armed and not self._hold_disarmed and not link.lost
        motors = self._motors.get()
        servos = self._servos.get()
        self.controls = controls_from_outputs(
            self.functions, None if motors is None or killed else motors.control,
            0 if motors is None else motors.reversible_flags,
            None if servos is None else servos.control, live, self._fac)
        link.set_outputs(self.controls, live)
        if link.started and not link.lost:
            self._publish_esc_status(now_us, live)
        if not link.lockstep:
            link.send_replies()

    def _publish_esc_status(self, now_us: int, armed: bool) -> None:
        funcs = self.functions[:CONNECTED_ESC_MAX]
        count = max((i for i, f in enumerate(funcs) if f), default=0) + 1
        bat = self._battery.get()
        volts = bat.voltage_v if bat is not None else float("nan")
        reports = []
        for i in range(count):
            u = self.controls[i]
            reports.append(EscReport(now_us, 0, int(u * 6000), volts, 1.0 + abs(u) * 15.0 if armed else 0.0,
                                     20.0 + abs(u) * 40.0, actuator_function=funcs[i]))
        self._esc_counter += 1
        mask = (1 << count) - 1
        self._esc_pub.publish(EscStatus(now_us, self._esc_counter, count, ESC_CONNECTION_TYPE_PPM, mask, mask,
                                        tuple(reports)))
