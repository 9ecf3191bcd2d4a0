"""``dronecan+<interface>://<channel>``: DroneCAN ESCs and servos over python-can, as PX4's
uavcan driver drives them (``src/drivers/uavcan/actuators/esc.cpp``, ``servo.cpp``).

On the wire, from our node (``UAVCAN_NODE_ID``, default 1):

- uavcan.equipment.esc.RawCommand (DTID 1030, priority 0) at up to 400 Hz (``rate=``), one
  ``int14`` per ESC channel up to the highest channel with a function; the mixer's
  ``UAVCAN_EC_MIN..MAX`` scaling (1 + 8190·u by default) and **zeros while disarmed/stopped**,
  so a disarmed vehicle keeps broadcasting RawCommand with zeros.
- uavcan.equipment.actuator.ArrayCommand (DTID 1010, priority 5) at 50 Hz for channels with a
  ``UAVCAN_SV_FUNCn``: actuator_id = channel index, UNITLESS, value = output/500 − 1.
- uavcan.protocol.NodeStatus (DTID 341) at 1 Hz: uptime, health OK, mode OPERATIONAL.

From the bus: uavcan.equipment.esc.Status (DTID 1034) → :meth:`esc_status` (temperature K → °C,
online if heard within 1200 ms), NodeStatus of ESC nodes → FAILURE_GENERIC on ERROR/CRITICAL.

Bus faults: a send or receive that fails (interface down, ENOBUFS, bus-off) or a SocketCAN
bus-off error frame marks the bus failed (``bus_error``): every ESC reports offline,
:meth:`prearm_reasons` tells the output module (STATUSTEXT, arming refused). Sending goes on
every cycle; the first send that succeeds again (or a "restarted" error frame) clears it.

URL options: ``arm=1`` (required to command anything but zeros), ``node_id=1..125`` (default
UAVCAN_NODE_ID), ``bitrate=`` (default UAVCAN_BITRATE; ignored by socketcan, which is set with
``ip link``), ``rate=1..400`` ESC command rate cap (Hz), ``servo_rate=1..50``,
``watchdog_ms=1..50``, ``fast=0`` (use dronecan's generic encoder instead of the hand-packed
RawCommand), ``tty_baudrate=`` and ``sleep_after_open=`` s (slcan; python-can waits 2 s after
opening by default, for adapters that reset), ``port=`` (udp_multicast).
Rates are measured on the command timestamps (emulator time), so lockstep runs are exact; the
cap keeps a fixed grid of its period and tolerates 1/8 period of scheduling jitter, so a real-time
loop running at the capped rate is not halved by jitter.
"""

from __future__ import annotations

import math

import can
import dronecan

from drivers.can.codec import (
    ARRAY_COMMAND_DTID,
    ESC_STATUS_DTID,
    NODE_STATUS_DTID,
    PRIORITY_ARRAY_COMMAND,
    PRIORITY_NODE_STATUS,
    PRIORITY_RAW_COMMAND,
    RAW_COMMAND_DTID,
    TransferDecoder,
    message_can_id,
    message_frames,
    raw_command_frames,
)
from drivers.output.base import OutputCommand, OutputDriver, parse_bool_option, watchdog_option
from drivers.url import BadDriverOption, DriverError, DriverURL, MissingDependency
from fcu.msg.outputs import (
    CONNECTED_ESC_MAX,
    ESC_CONNECTION_TYPE_CAN,
    FAILURE_GENERIC,
    EscReport,
    EscStatus,
)
from fcu.output.mixer import FUNC_MOTOR1, FUNC_MOTOR_MAX

ESC_ONLINE_TIMEOUT_US = 1_200_000
CAN_ERR_BUSOFF = 0x40
CAN_ERR_RESTARTED = 0x100
"""SocketCAN error-frame class bits (linux/can/error.h) in an error frame's id."""
KELVIN_TO_CELSIUS = -273.15
_UAVCAN = dronecan.uavcan


def _node_id(text: str) -> int:
    v = int(text)
    if not 1 <= v <= 125:
        raise ValueError("must be 1..125")
    return v


def _rate(limit: float):
    def conv(text: str) -> float:
        v = float(text)
        if not 0 < v <= limit:
            raise ValueError(f"must be in (0, {limit:g}] Hz")
        return v
    return conv


class DroneCanOutput(OutputDriver):
    """DroneCAN ESC (UAVCAN_EC group) and servo (UAVCAN_SV group) output on a python-can bus.

    Args:
        bus: an open python-can bus (shut down on close when ``own_bus``).
        node_id: our node ID (UAVCAN_NODE_ID).
        allow_arm: may command non-zero ESC values / non-disarmed servo values.
        esc_rate_hz: RawCommand rate cap (PX4: 400 Hz). servo_rate_hz: ArrayCommand rate (50 Hz).
        fast_path: hand-packed RawCommand encoder (bit-exact with dronecan's).
        watchdog_s: stall timeout; while stalled, zeros are re-broadcast every 20 ms.
    """

    scheme = "dronecan"
    real = True
    default_groups = ("UAVCAN_EC", "UAVCAN_SV")

    def __init__(self, bus: can.BusABC, *, node_id: int = 1, allow_arm: bool = False,
                 esc_rate_hz: float = 400.0, servo_rate_hz: float = 50.0, fast_path: bool = True,
                 watchdog_s: float = 0.05, own_bus: bool = True, name: str = "dronecan") -> None:
        super().__init__(name=name, allow_arm=allow_arm, watchdog_s=watchdog_s, hold_s=0.02)
        self.bus = bus
        self.own_bus = own_bus
        self.node_id = node_id
        self.esc_period_us = round(1e6 / esc_rate_hz)
        self.servo_period_us = round(1e6 / servo_rate_hz)
        self.fast_path = fast_path
        self._tid: dict[int, int] = {}
        self._due_us: dict[str, int | None] = {"esc": None, "servo": None}
        self._last_status_us: int | None = None
        self._forced = False
        self.frames_sent = 0
        self.frames_received = 0
        self.raw_commands_sent = 0
        self.last_raw_command: tuple[int, ...] = ()
        self._decoder = TransferDecoder()
        self._reports: list[EscReport] = [EscReport() for _ in range(CONNECTED_ESC_MAX)]
        self._node_health: dict[int, int] = {}
        self._status_counter = 0
        self._any_status = False
        self._n_ec = 0
        self._n_sv = 0
        self.bus_error: str | None = None
        """Why the bus is unusable (send failed, bus-off), None while it works."""
        self.bus_failures = 0
        """Times the bus went from working to failed."""
        self.bus_recoveries = 0

    @classmethod
    def from_url(cls, url: DriverURL, params=None, bus: can.BusABC | None = None,
                 **_inject) -> DroneCanOutput:
        opts = url.take({"arm": parse_bool_option, "node_id": _node_id, "bitrate": int,
                         "rate": _rate(400.0), "servo_rate": _rate(50.0), "watchdog_ms": watchdog_option,
                         "fast": parse_bool_option, "tty_baudrate": int, "port": int,
                         "sleep_after_open": float})
        interface = url.scheme.partition("+")[2]
        channel = (url.host + url.path) or url.path
        node_id = opts.get("node_id", params["UAVCAN_NODE_ID"] if params is not None else 1)
        bitrate = opts.get("bitrate", params["UAVCAN_BITRATE"] if params is not None else 1_000_000)
        own = bus is None
        if bus is None:
            if not channel:
                raise BadDriverOption(f"{url.raw}: no CAN channel (e.g. dronecan+socketcan://can0)")
            extra = {k: opts[k] for k in ("tty_baudrate", "port", "sleep_after_open") if k in opts}
            try:
                bus = can.Bus(channel=channel, interface=interface, bitrate=bitrate, **extra)
            except can.exceptions.CanInterfaceNotImplementedError as exc:
                raise MissingDependency(url.scheme, f"python-can interface {interface!r}", exc) from exc
            except (can.CanError, OSError, ValueError, ImportError) as exc:
                msg = f"{url.raw}: cannot open CAN interface {interface} {channel!r}: {exc}"
                raise DriverError(msg) from exc
        drv = cls(bus, node_id=int(node_id), allow_arm=bool(opts.get("arm", False)),
                  esc_rate_hz=float(opts.get("rate", 400.0)),
                  servo_rate_hz=float(opts.get("servo_rate", 50.0)),
                  fast_path=bool(opts.get("fast", True)), watchdog_s=float(opts.get("watchdog_ms", 0.05)),
                  own_bus=own, name=url.raw)
        drv.start()
        return drv

    # ---- transmit --------------------------------------------------------------------------

    def _next_tid(self, dtid: int) -> int:
        t = self._tid.get(dtid, 0)
        self._tid[dtid] = (t + 1) & 0x1F
        return t

    def _send(self, priority: int, dtid: int, frames: list[bytes]) -> None:
        can_id = message_can_id(priority, dtid, self.node_id)
        send = self.bus.send
        message = can.Message
        try:
            for data in frames:
                send(message(arbitration_id=can_id, is_extended_id=True, data=data, check=False))
        except (can.CanError, OSError) as exc:
            self._bus_failed(f"{type(exc).__name__}: {exc}")
            raise
        self.frames_sent += len(frames)
        if self.bus_error is not None:
            self._bus_back()

    def _bus_failed(self, why: str) -> None:
        if self.bus_error is None:
            self.bus_failures += 1
        self.bus_error = why

    def _bus_back(self) -> None:
        self.bus_error = None
        self.bus_recoveries += 1

    def prearm_reasons(self) -> list[str]:
        """The output module's readiness hook: the bus is down or bus-off."""
        if self.bus_error is None:
            return []
        return [f"CAN bus {self.name} not working ({self.bus_error})"]

    def _put_disarmed(self, timestamp_us: int) -> None:
        self._forced = True
        try:
            super()._put_disarmed(timestamp_us)
        finally:
            self._forced = False

    def configure(self, group, config) -> None:
        super().configure(group, config)
        self._n_ec = self.configs["UAVCAN_EC"].highest_enabled() + 1
        self._n_sv = self.configs["UAVCAN_SV"].highest_enabled() + 1

    def _due(self, now: int, stream: str) -> bool:
        """Rate cap on a fixed grid of the stream's period: due once ``now`` is within 1/8 period
        of the next grid point (scheduling jitter), so the average rate is exact."""
        period = self.esc_period_us if stream == "esc" else self.servo_period_us
        due = self._due_us[stream]
        if due is not None and now < due - (period >> 3):
            return False
        base = due if due is not None and now - due < period else now
        self._due_us[stream] = base + period
        return True

    def _write(self, values: dict[str, tuple[float, ...]], cmd: OutputCommand) -> None:
        now = cmd.timestamp_us
        forced = self._forced
        n = self._n_ec
        if n > 0 and (forced or self._due(now, "esc")):
            if cmd.stop_by_group.get("UAVCAN_EC", cmd.stop_motors):
                cmds = [0] * n
            else:
                cmds = [int(math.floor(v + 0.5)) for v in values["UAVCAN_EC"][:n]]
            self.send_raw_command(cmds)
        m = self._n_sv
        if m > 0 and (forced or self._due(now, "servo")):
            msg = _UAVCAN.equipment.actuator.ArrayCommand()
            for i, v in enumerate(values["UAVCAN_SV"][:m]):
                c = _UAVCAN.equipment.actuator.Command()
                c.actuator_id = i
                c.command_type = c.COMMAND_TYPE_UNITLESS
                c.command_value = v / 500.0 - 1.0
                msg.commands.append(c)
            _, frames = message_frames(msg, self._next_tid(ARRAY_COMMAND_DTID))
            self._send(PRIORITY_ARRAY_COMMAND, ARRAY_COMMAND_DTID, frames)
        if self._last_status_us is None or now - self._last_status_us >= 1_000_000:
            self._last_status_us = now
            self.send_node_status(now)

    def send_raw_command(self, cmds: list[int]) -> None:
        """Broadcast one RawCommand with these raw values (no limits applied here)."""
        tid = self._next_tid(RAW_COMMAND_DTID)
        if self.fast_path:
            frames = raw_command_frames(cmds, tid)
        else:
            msg = _UAVCAN.equipment.esc.RawCommand(cmd=cmds)
            _, frames = message_frames(msg, tid)
        self._send(PRIORITY_RAW_COMMAND, RAW_COMMAND_DTID, frames)
        self.raw_commands_sent += 1
        self.last_raw_command = tuple(cmds)

    def send_node_status(self, now_us: int) -> None:
        msg = _UAVCAN.protocol.NodeStatus(uptime_sec=max(0, now_us) // 1_000_000, health=0, mode=0,
                                          sub_mode=0, vendor_specific_status_code=0)
        _, frames = message_frames(msg, self._next_tid(NODE_STATUS_DTID))
        self._send(PRIORITY_NODE_STATUS, NODE_STATUS_DTID, frames)

    # ---- receive ---------------------------------------------------------------------------

    def poll(self, now_us: int, max_frames: int = 256) -> int:
        """Read pending frames (non-blocking); esc.Status updates are stamped ``now_us``.
        Returns the number of esc.Status messages decoded."""
        if self.closed:
            return 0
        got = 0
        recv = self.bus.recv
        feed = self._decoder.feed
        for _ in range(max_frames):
            try:
                m = recv(0.0)
            except (can.CanError, OSError) as exc:
                self._count_error(exc)
                self._bus_failed(f"{type(exc).__name__}: {exc}")
                break
            if m is None:
                break
            if m.is_error_frame:
                if m.arbitration_id & CAN_ERR_BUSOFF:
                    self._bus_failed("bus-off")
                elif m.arbitration_id & CAN_ERR_RESTARTED and self.bus_error is not None:
                    self._bus_back()
                continue
            if not m.is_extended_id or m.is_remote_frame:
                continue
            cid = m.arbitration_id
            if not cid & 0x80 and (cid & 0x7F) == self.node_id:
                continue  # our own frame echoed (udp_multicast)
            self.frames_received += 1
            r = feed(cid, bytes(m.data))
            if r is None:
                continue
            src, dtid, msg = r
            if dtid == ESC_STATUS_DTID:
                self._on_esc_status(now_us, src, msg)
                got += 1
            elif dtid == NODE_STATUS_DTID:
                self._node_health[src] = int(msg.health)
        return got

    def _on_esc_status(self, now_us: int, src: int, msg) -> None:
        idx = int(msg.esc_index)
        if idx >= CONNECTED_ESC_MAX:
            return
        old = self._reports[idx]
        health = self._node_health.get(src, 0)
        ec = self.configs["UAVCAN_EC"]
        self._reports[idx] = EscReport(
            timestamp_us=now_us, esc_errorcount=int(msg.error_count), esc_rpm=int(msg.rpm),
            esc_voltage=float(msg.voltage), esc_current=float(msg.current),
            esc_temperature=float(msg.temperature) + KELVIN_TO_CELSIUS,
            motor_temperature=old.motor_temperature,
            esc_address=src, esc_cmdcount=old.esc_cmdcount, esc_state=0,
            actuator_function=ec.functions[idx] if idx < ec.num_channels else 0,
            failures=(1 << FAILURE_GENERIC) if health >= 2 else 0, esc_power=int(msg.power_rating_pct))
        self._any_status = True

    def esc_status(self, now_us: int) -> EscStatus | None:
        """ESC feedback as PX4's esc_status (None until the first esc.Status arrived)."""
        if not self._any_status:
            return None
        online = 0
        if self.bus_error is None:
            for i, r in enumerate(self._reports):
                if r.timestamp_us > 0 and now_us - r.timestamp_us < ESC_ONLINE_TIMEOUT_US:
                    online |= 1 << i
        ec = self.configs["UAVCAN_EC"]
        count = sum(1 for f in ec.functions if FUNC_MOTOR1 <= f <= FUNC_MOTOR_MAX)
        self._status_counter += 1
        return EscStatus(timestamp_us=now_us, counter=self._status_counter, esc_count=count,
                         esc_connectiontype=ESC_CONNECTION_TYPE_CAN, esc_online_flags=online,
                         esc_armed_flags=(1 << count) - 1, esc=tuple(self._reports))

    def _close(self) -> None:
        if self.own_bus:
            self.bus.shutdown()
