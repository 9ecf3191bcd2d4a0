"""``mavlink_rx``: polls every link, parses, answers or publishes (PX4 ``mavlink_receiver.cpp``).

Topics published: ``vehicle_command`` (commands the commander answers, SET_MODE),
``manual_control_input`` / ``input_rc`` (MANUAL_CONTROL / RC_CHANNELS_OVERRIDE via
:mod:`fcu.rc.mavlink_input`, instance = the link's index),
``offboard_control_mode`` (every accepted setpoint, any mode), ``trajectory_setpoint`` /
``vehicle_attitude_setpoint`` / ``vehicle_rates_setpoint`` (only while nav_state is OFFBOARD),
``mavlink_log`` (PX4's CRITICAL texts for rejected setpoints).
Topics read: ``vehicle_status``, ``vehicle_attitude``, ``vehicle_local_position``,
``home_position`` (and everything the streams read, for REQUEST_MESSAGE).

Answered here (COMMAND_ACK on the receiving link): REQUEST_MESSAGE, SET/GET_MESSAGE_INTERVAL,
REQUEST_AUTOPILOT_CAPABILITIES, REQUEST_PROTOCOL_VERSION, GET_HOME_POSITION,
REQUEST_FLIGHT_INFORMATION, REQUEST_STORAGE_INFORMATION, INJECT_FAILURE (DENIED),
ACTUATOR_TEST and DO_MOTOR_TEST (decided by :mod:`fcu.commander.actuator_test` as PX4's
commander does, publishing ``actuator_test``; the commander has no output to publish it on); the parameter
protocol; TIMESYNC requests (tc1 = 0: answered with tc1 = our time in ns, ts1 echoed);
PING requests (target 0/0: echoed back to the sender). Malformed input is counted per link and
never raises.

Other modules (e.g. the mission protocol) plug in with :meth:`MavlinkReceiver.add_handler`:
the handler gets ``(link, msg, now_us)`` and answers on that link with ``link.send(msg)`` (a
pymavlink message packed with the link's codec, so sysid/compid/seq are ours) or
``link.send_payload(spec, payload)``; what it queues is written at the end of this update.
A module sending later (in its own update) may queue on a link the same way: the streamer's
flush at the end of the tick writes it.
"""

from __future__ import annotations

import logging
import math
import select
from collections.abc import Callable, Sequence

from pymavlink.dialects.v20 import common as mavlink2

from fcu.bus import Bus
from fcu.commander.actuator_test import CMD_ACTUATOR_TEST, CMD_DO_MOTOR_TEST
from fcu.commander.actuator_test import HANDLERS as ACTUATOR_TEST_HANDLERS
from fcu.mavlink import param_protocol as pp
from fcu.mavlink.link import MavlinkLink
from fcu.mavlink.setpoints import (
    GlobalReference,
    LocalSetpoint,
    Rejected,
    decode_attitude_target,
    decode_global_int,
    decode_local_ned,
)
from fcu.mavlink.streams import SPECS, STREAMS_BY_ID, StreamEncoder
from fcu.mavlink.wire import spec
from fcu.msg import topics
from fcu.msg.commands import MavlinkLog, Severity, VehicleCmdResult, VehicleCommand, VehicleCommandAck
from fcu.msg.offboard import (
    OffboardControlMode,
    TrajectorySetpoint,
    VehicleAttitudeSetpoint,
    VehicleRatesSetpoint,
)
from fcu.msg.status import VEHICLE_TYPE_FIXED_WING, NavState
from fcu.msg.telemetry import HEARTBEAT_TIMEOUT_US
from fcu.offboard.doc_strict import publish_fw_setpoint_kind, report_violation, setpoint_violations
from fcu.params import Parameters, ParamType, UnknownParameter
from fcu.rc.mavlink_input import MavlinkManualControl

log = logging.getLogger("fcu.mavlink")
M = mavlink2

CMD_REQUEST_MESSAGE = 512
CMD_SET_MESSAGE_INTERVAL = 511
CMD_GET_MESSAGE_INTERVAL = 510
CMD_REQUEST_AUTOPILOT_CAPABILITIES = 520
CMD_REQUEST_PROTOCOL_VERSION = 519
CMD_GET_HOME_POSITION = 410
CMD_REQUEST_FLIGHT_INFORMATION = 528
CMD_REQUEST_STORAGE_INFORMATION = 525
CMD_INJECT_FAILURE = 420
CMD_DO_SET_MODE = 176

MSG_ID_HEARTBEAT = 0
MSG_ID_AUTOPILOT_VERSION = 148
MSG_ID_PROTOCOL_VERSION = 300
MSG_ID_FLIGHT_INFORMATION = 264
MSG_ID_STORAGE_INFORMATION = 261

LEGACY_REQUESTS: dict[int, int] = {
    CMD_REQUEST_AUTOPILOT_CAPABILITIES: MSG_ID_AUTOPILOT_VERSION,
    CMD_REQUEST_PROTOCOL_VERSION: MSG_ID_PROTOCOL_VERSION,
    CMD_GET_HOME_POSITION: M.MAVLINK_MSG_ID_HOME_POSITION,
    CMD_REQUEST_FLIGHT_INFORMATION: MSG_ID_FLIGHT_INFORMATION,
    CMD_REQUEST_STORAGE_INFORMATION: MSG_ID_STORAGE_INFORMATION,
}
"""Commands that predate REQUEST_MESSAGE -> the message they request."""

_INT32_MAX = 2**31 - 1
_INT_NAN = 0x7FF80000
_IDENTITY = (1.0, 0.0, 0.0, 0.0)

Handler = Callable[[MavlinkLink, mavlink2.MAVLink_message, int], None]

_TIMESYNC = spec("TIMESYNC")
_PING = spec("PING")
_MESSAGE_INTERVAL = spec("MESSAGE_INTERVAL")
MAV_TYPE_ONBOARD_CONTROLLER = 18


def _nan0(x: float) -> float:
    return 0.0 if x != x else x


class MavlinkReceiver:
    """Module ``mavlink_rx`` (400 Hz).

    Args:
        bus: the topic bus.
        params: the store (MAV_SYS_ID, MAV_COMP_ID, MAV_TYPE, MAV_FWDEXTSP, MAV_HASH_CHK_EN; the
            parameter protocol serves every parameter in it).
        links: the links to poll (shared with the streamer).
    """

    name = "mavlink_rx"
    rate_hz = 400.0

    def __init__(self, bus: Bus, params: Parameters, links: Sequence[MavlinkLink]) -> None:
        self.bus = bus
        self.params = params
        self.links = list(links)
        self.encoder = StreamEncoder(bus, params)
        self._param_gen = -1
        self.sysid = 1
        self.compid = 1
        self.mav_type = 2
        self.doc_strict = False
        self.forward_setpoints = True
        self.hash_check = True
        self._projection: tuple[float, float, object] | None = None
        self.signing = None
        """:class:`fcu.mavlink.signing.MavlinkSigning` when the endpoint signs (set by it)."""
        self._handlers: dict[str, Handler] = {
            "HEARTBEAT": self._on_heartbeat,
            "COMMAND_LONG": self._on_command_long,
            "COMMAND_INT": self._on_command_int,
            "SET_MODE": self._on_set_mode,
            "SET_POSITION_TARGET_LOCAL_NED": self._on_set_position_target_local_ned,
            "SET_POSITION_TARGET_GLOBAL_INT": self._on_set_position_target_global_int,
            "SET_ATTITUDE_TARGET": self._on_set_attitude_target,
            "PARAM_REQUEST_LIST": self._on_param_request_list,
            "PARAM_REQUEST_READ": self._on_param_request_read,
            "PARAM_SET": self._on_param_set,
            "TIMESYNC": self._on_timesync,
            "PING": self._on_ping,
            "MANUAL_CONTROL": self._on_manual_control,
            "RC_CHANNELS_OVERRIDE": self._on_rc_channels_override,
        }
        self._manual = [MavlinkManualControl(self.sysid, i) for i in range(len(self.links))]
        self._local_commands: dict[int, Callable[[MavlinkLink, VehicleCommand, int], int | None]] = {
            CMD_REQUEST_MESSAGE: self._cmd_request_message,
            CMD_SET_MESSAGE_INTERVAL: self._cmd_set_message_interval,
            CMD_GET_MESSAGE_INTERVAL: self._cmd_get_message_interval,
            CMD_INJECT_FAILURE: self._cmd_inject_failure,
            CMD_ACTUATOR_TEST: self._cmd_actuator_test,
            CMD_DO_MOTOR_TEST: self._cmd_actuator_test,
        }
        for command in LEGACY_REQUESTS:
            self._local_commands[command] = self._cmd_legacy_request
        self._poll_fds = [getattr(link.transport, "poll_fds", None) for link in self.links]
        self._fds: list[tuple[int, ...]] = [f() if f is not None else () for f in self._poll_fds]
        self._dynamic = [i for i, link in enumerate(self.links) if self._poll_fds[i] is not None
                         and not getattr(link.transport, "static_fds", False)]
        """Links whose descriptors may change (TCP clients, serial reopen): re-read each update."""
        self._fd_link: dict[int, int] = {}
        self._always: list[int] = []
        self._poller = select.poll()
        self._rebuild_poller()
        self._refresh_params()

    def add_handler(self, msg_type: str, handler: Handler) -> None:
        """Route another message type (e.g. ``"MANUAL_CONTROL"``) to ``handler(link, msg, now_us)``."""
        self._handlers[msg_type] = handler

    # --- loop ------------------------------------------------------------------------------

    def _refresh_params(self) -> None:
        p = self.params
        if p.generation == self._param_gen:
            return
        self._param_gen = p.generation
        self.sysid = int(p["MAV_SYS_ID"])
        self.compid = int(p["MAV_COMP_ID"])
        self.mav_type = int(p["MAV_TYPE"])
        self.forward_setpoints = bool(p["MAV_FWDEXTSP"])
        self.doc_strict = bool(p["EMU_DOC_STRICT"]) if "EMU_DOC_STRICT" in p else False
        self.hash_check = bool(p["MAV_HASH_CHK_EN"]) if "MAV_HASH_CHK_EN" in p else True
        for link in self.links:
            link.mav.srcSystem = self.sysid
            link.mav.srcComponent = self.compid
        for conv in self._manual:
            conv.system_id = self.sysid
        if self.signing is not None:
            self.signing.refresh()

    def update(self, now_us: int) -> None:
        """Read every link that has input (one ``poll`` over all descriptors; transports
        without descriptors are read every time), handle it, write the answers."""
        if self.params.generation != self._param_gen:
            self._refresh_params()
        if self._dynamic:
            fds = self._fds
            changed = False
            for i in self._dynamic:
                cur = self._poll_fds[i]()
                if cur != fds[i]:
                    fds[i] = cur
                    changed = True
            if changed:
                self._rebuild_poller()
        for i in self._always:
            self._read(self.links[i], now_us)
        if self._fd_link:
            ready = self._poller.poll(0)
            if ready:
                fd_link = self._fd_link
                done = -1
                for fd, _ in ready:
                    i = fd_link.get(fd, -1)
                    if i >= 0 and i != done:
                        done = i
                        self._read(self.links[i], now_us)

    def _read(self, link: MavlinkLink, now_us: int) -> None:
        data = link.transport.read()
        if data:
            link.tx_room(now_us)
            self.feed(link, data, now_us)
            link.flush()

    def _rebuild_poller(self) -> None:
        poller = select.poll()
        self._fd_link = {}
        self._always = []
        for i, cur in enumerate(self._fds):
            if not cur:
                self._always.append(i)
            for fd in cur:
                if fd >= 0:
                    poller.register(fd, select.POLLIN)
                    self._fd_link[fd] = i
        self._poller = poller

    def feed(self, link: MavlinkLink, data: bytes, now_us: int) -> None:
        """Parse ``data`` as received on ``link`` and handle every complete message."""
        mav = link.mav
        stats = link.stats
        chunk: bytes = data
        budget = len(data) + len(mav.buf) + 16
        while budget > 0:
            budget -= 1
            before = len(mav.buf) - mav.buf_index
            try:
                msg = mav.parse_char(chunk)
            except Exception:  # pymavlink raises on some garbage (struct/unicode errors)
                stats.rx_parser_errors += 1
                chunk = b""
                if len(mav.buf) - mav.buf_index >= before:
                    self._reset_parser(mav)
                continue
            chunk = b""
            if msg is None:
                break
            self._dispatch(link, msg, now_us)

    @staticmethod
    def _reset_parser(mav: mavlink2.MAVLink) -> None:
        mav.buf = bytearray()
        mav.buf_index = 0
        mav.expected_length = M.HEADER_LEN_V1 + 2

    def _dispatch(self, link: MavlinkLink, msg: mavlink2.MAVLink_message, now_us: int) -> None:
        stats = link.stats
        mtype = msg.get_type()
        if mtype == "BAD_DATA":
            reason = getattr(msg, "reason", "")
            if "CRC" in reason:
                stats.rx_bad_crc += 1
            elif reason == "Invalid signature":
                stats.rx_bad_signature += 1
            elif "unknown" in reason.lower():
                stats.rx_unknown += 1
            else:
                stats.rx_garbage += 1
            return
        handler = self._handlers.get(mtype)
        if handler is None:
            if mtype.startswith("UNKNOWN_"):
                stats.rx_unknown += 1
            else:
                stats.rx_messages += 1
                stats.rx_ignored += 1
            return
        stats.rx_messages += 1
        try:
            handler(link, msg, now_us)
        except Exception:
            stats.rx_handler_errors += 1
            log.exception("%s: error handling %s", link.name, mtype)

    # --- helpers ---------------------------------------------------------------------------

    def _ack(self, command: int, result: int, target_system: int, target_component: int,
             now_us: int) -> None:
        """Answer a command handled here; like every ACK it goes out on every link (PX4 sends
        COMMAND_ACK on all links, addressed to the sender) via ``vehicle_command_ack``."""
        self.bus.publish(topics.vehicle_command_ack, VehicleCommandAck(
            now_us, command & 0xFFFF, int(result) & 0xFF, target_system=target_system & 0xFF,
            target_component=target_component & 0xFF))

    def _text(self, now_us: int, text: str, severity: int = Severity.CRITICAL) -> None:
        self.bus.publish(topics.mavlink_log, MavlinkLog(now_us, text, severity))

    def _in_offboard(self) -> bool:
        st = self.bus.latest(topics.vehicle_status)
        return st is not None and st.nav_state == NavState.OFFBOARD

    def _setpoint_targets_us(self, msg: mavlink2.MAVLink_message) -> bool:
        return (self.forward_setpoints and msg.target_system in (0, self.sysid)
                and msg.target_component in (0, self.compid))

    def _check_documented(self, name: str, frame: int, type_mask: int, now_us: int) -> None:
        """EMU_DOC_STRICT: report frames and type_masks the Offboard documentation does not list
        (the firmware still handles the message as it always does); on a fixed wing, publish the
        documented setpoint type of the message for fw_pos_control to execute."""
        st = self.bus.latest(topics.vehicle_status)
        fixed_wing = st is not None and st.vehicle_type == VEHICLE_TYPE_FIXED_WING
        for rule in setpoint_violations(name, frame, type_mask, fixed_wing):
            report_violation(self.bus, now_us, rule, f"{name} frame {frame} type_mask {type_mask}")
        if fixed_wing and name != "SET_ATTITUDE_TARGET":
            publish_fw_setpoint_kind(self.bus, now_us, name, type_mask)

    # --- messages --------------------------------------------------------------------------

    def _on_heartbeat(self, link: MavlinkLink, msg: mavlink2.MAVLink_message, now_us: int) -> None:
        if msg.get_srcSystem() == self.sysid and msg.get_srcComponent() == self.compid:
            return
        if link.last_heartbeat_us is None or now_us - link.last_heartbeat_us >= HEARTBEAT_TIMEOUT_US:
            link.telemetry_due = True
        link.last_heartbeat_us = now_us
        link.peer_system = msg.get_srcSystem()
        link.peer_component = msg.get_srcComponent()
        link.peer_type = msg.type
        if msg.type == M.MAV_TYPE_GCS:
            if link.gcs_heartbeat_us is None or now_us - link.gcs_heartbeat_us >= HEARTBEAT_TIMEOUT_US:
                link.telemetry_due = True
            link.gcs_heartbeat_us = now_us
        elif msg.type == MAV_TYPE_ONBOARD_CONTROLLER:
            link.onboard_heartbeat_us = now_us

    def _on_timesync(self, link: MavlinkLink, msg: mavlink2.MAVLink_message, now_us: int) -> None:
        """A request (tc1 = 0) gets tc1 = our time (ns), ts1 echoed; a reply is not used."""
        if msg.tc1 == 0:
            link.send_payload(_TIMESYNC, _TIMESYNC.pack(now_us * 1000, msg.ts1))

    def _on_ping(self, link: MavlinkLink, msg: mavlink2.MAVLink_message, now_us: int) -> None:
        """A PING request (target 0/0) is answered with the same time_usec and seq, addressed
        to its sender; a PING addressed to us is a reply to a request we never send."""
        if msg.target_system == 0 and msg.target_component == 0:
            link.send_payload(_PING, _PING.pack(msg.time_usec, msg.seq, msg.get_srcSystem(),
                                                msg.get_srcComponent()))

    def _command_accepted_target(self, command: int, ts: int, tc: int) -> bool:
        if command in (CMD_REQUEST_AUTOPILOT_CAPABILITIES, CMD_REQUEST_PROTOCOL_VERSION):
            return ts in (0, self.sysid)
        return ts == self.sysid and tc in (0, self.compid)

    def _on_command_long(self, link: MavlinkLink, msg: mavlink2.MAVLink_message, now_us: int) -> None:
        src_s, src_c = msg.get_srcSystem(), msg.get_srcComponent()
        if not self._command_accepted_target(msg.command, msg.target_system, msg.target_component) or (
                src_s == self.sysid and src_c == self.compid):
            link.stats.rx_ignored += 1
            return
        if abs(msg.param5 - _INT32_MAX) < 256.0 and abs(msg.param6 - _INT32_MAX) < 256.0:
            self._ack(msg.command, VehicleCmdResult.DENIED, src_s, src_c, now_us)
            return
        cmd = VehicleCommand(now_us, msg.command, msg.param1, msg.param2, msg.param3, msg.param4,
                             msg.param5, msg.param6, msg.param7, msg.target_system, msg.target_component,
                             src_s, src_c, msg.confirmation, True, 0)
        self._command(link, cmd, now_us)

    def _on_command_int(self, link: MavlinkLink, msg: mavlink2.MAVLink_message, now_us: int) -> None:
        src_s, src_c = msg.get_srcSystem(), msg.get_srcComponent()
        if not self._command_accepted_target(msg.command, msg.target_system, msg.target_component) or (
                src_s == self.sysid and src_c == self.compid):
            link.stats.rx_ignored += 1
            return
        x, y = msg.x, msg.y
        if x == _INT_NAN and y == _INT_NAN:
            self._ack(msg.command, VehicleCmdResult.DENIED, src_s, src_c, now_us)
            return
        if x == _INT32_MAX and y == _INT32_MAX:
            lat = lon = math.nan
        else:
            lat, lon = x / 1e7, y / 1e7
        cmd = VehicleCommand(now_us, msg.command, msg.param1, msg.param2, msg.param3, msg.param4,
                             lat, lon, msg.z, msg.target_system, msg.target_component, src_s, src_c,
                             0, True, msg.frame)
        self._command(link, cmd, now_us)

    def _command(self, link: MavlinkLink, cmd: VehicleCommand, now_us: int) -> None:
        local = self._local_commands.get(cmd.command)
        if local is None:
            self.bus.publish(topics.vehicle_command, cmd)
            return
        result = local(link, cmd, now_us)
        if result is not None:
            self._ack(cmd.command, result, cmd.source_system, cmd.source_component, now_us)

    def _on_set_mode(self, link: MavlinkLink, msg: mavlink2.MAVLink_message, now_us: int) -> None:
        if msg.target_system != self.sysid:
            link.stats.rx_ignored += 1
            return
        cm = msg.custom_mode
        self.bus.publish(topics.vehicle_command, VehicleCommand(
            now_us, CMD_DO_SET_MODE, float(msg.base_mode), float((cm >> 16) & 0xFF), float((cm >> 24) & 0xFF),
            target_system=self.sysid, target_component=self.compid, source_system=msg.get_srcSystem(),
            source_component=msg.get_srcComponent(), from_external=True))

    def _on_manual_control(self, link: MavlinkLink, msg: mavlink2.MAVLink_message, now_us: int) -> None:
        conv = self._manual[self.links.index(link)]
        aux = tuple(getattr(msg, f"aux{i}", 0) for i in range(1, 7))
        sp = conv.manual_control(now_us, msg.x, msg.y, msg.z, msg.r, msg.buttons, msg.target,
                                 getattr(msg, "enabled_extensions", 0), aux)
        if sp is not None:
            self.bus.publish(topics.manual_control_input, sp)

    def _on_rc_channels_override(self, link: MavlinkLink, msg: mavlink2.MAVLink_message,
                                 now_us: int) -> None:
        conv = self._manual[self.links.index(link)]
        chans = tuple(getattr(msg, f"chan{i}_raw", 0xFFFF) for i in range(1, 19))
        rc = conv.rc_channels_override(now_us, msg.target_system, chans)
        if rc is not None:
            self.bus.publish(topics.input_rc, rc)

    # --- commands answered here -----------------------------------------------------------

    def _request(self, link: MavlinkLink, msg_id: int, now_us: int) -> int:
        """Send message ``msg_id`` once on ``link``: ACCEPTED if sent, DENIED otherwise."""
        enc = self.encoder
        if msg_id == MSG_ID_PROTOCOL_VERSION:
            name, payload = "PROTOCOL_VERSION", enc.protocol_version()
        elif msg_id == MSG_ID_AUTOPILOT_VERSION:
            name, payload = "AUTOPILOT_VERSION", enc.autopilot_version(self.sysid)
        elif msg_id == MSG_ID_FLIGHT_INFORMATION:
            name, payload = "FLIGHT_INFORMATION", enc.flight_information(now_us)
        elif msg_id == MSG_ID_STORAGE_INFORMATION:
            name, payload = "STORAGE_INFORMATION", enc.storage_information(now_us)
        elif msg_id == MSG_ID_HEARTBEAT:
            name, payload = "HEARTBEAT", enc.heartbeat(now_us)
        else:
            stream = STREAMS_BY_ID.get(msg_id)
            if stream is None:
                return VehicleCmdResult.DENIED
            name, payload = stream.name, enc.encode(stream.name, now_us)
        if payload is None:
            return VehicleCmdResult.DENIED
        link.send_payload(SPECS[name], payload)
        return VehicleCmdResult.ACCEPTED

    def _cmd_legacy_request(self, link: MavlinkLink, cmd: VehicleCommand, now_us: int) -> int:
        return self._request(link, LEGACY_REQUESTS[cmd.command], now_us)

    def _cmd_request_message(self, link: MavlinkLink, cmd: VehicleCommand, now_us: int) -> int:
        if not math.isfinite(cmd.param1) or not 0 <= cmd.param1 < 2**24:
            return VehicleCmdResult.DENIED
        return self._request(link, int(round(cmd.param1)), now_us)

    def _cmd_set_message_interval(self, link: MavlinkLink, cmd: VehicleCommand, now_us: int) -> int:
        if not math.isfinite(cmd.param1):
            return VehicleCmdResult.FAILED
        msg_id = int(round(cmd.param1))
        stream = STREAMS_BY_ID.get(msg_id)
        if stream is None or msg_id == MSG_ID_HEARTBEAT:
            return VehicleCmdResult.FAILED
        if _nan0(cmd.param3) != 0.0 or _nan0(cmd.param4) != 0.0 or _nan0(cmd.param7) != 0.0:
            return VehicleCmdResult.FAILED
        interval = _nan0(cmd.param2)
        if interval > 0:
            link.set_stream_rate(stream.name, 1e6 / interval, now_us)
        elif interval == 0:
            link.reset_stream_rate(stream.name, now_us)
        else:
            link.set_stream_rate(stream.name, 0.0, now_us)
        return VehicleCmdResult.ACCEPTED

    def _cmd_get_message_interval(self, link: MavlinkLink, cmd: VehicleCommand, now_us: int) -> int:
        msg_id = int(round(cmd.param1)) if math.isfinite(cmd.param1) and 0 <= cmd.param1 < 2**24 else -1
        if msg_id == MSG_ID_HEARTBEAT:
            interval = 1_000_000
        else:
            stream = STREAMS_BY_ID.get(msg_id)
            interval = link.stream_interval_us(stream.name) if stream is not None else 0
        link.send_payload(_MESSAGE_INTERVAL, _MESSAGE_INTERVAL.pack(interval, max(msg_id, 0) & 0xFFFF))
        return VehicleCmdResult.ACCEPTED

    def _cmd_inject_failure(self, link: MavlinkLink, cmd: VehicleCommand, now_us: int) -> int | None:
        if "SYS_FAILURE_EN" in self.params and self.params["SYS_FAILURE_EN"]:
            self.bus.publish(topics.vehicle_command, cmd)
            return None
        return VehicleCmdResult.DENIED

    def _cmd_actuator_test(self, link: MavlinkLink, cmd: VehicleCommand, now_us: int) -> int:
        st = self.bus.latest(topics.vehicle_status)
        armed = st is not None and st.armed
        enabled = int(self.params["COM_MOT_TEST_EN"]) if "COM_MOT_TEST_EN" in self.params else 1
        result, msg = ACTUATOR_TEST_HANDLERS[cmd.command](cmd, now_us, armed, enabled)
        if msg is not None:
            self.bus.publish(topics.actuator_test, msg)
        return result

    # --- setpoints ------------------------------------------------------------------------

    def _attitude_q(self) -> tuple[float, float, float, float]:
        att = self.bus.latest(topics.vehicle_attitude)
        return att.q if att is not None else _IDENTITY

    def _publish_local(self, sp: LocalSetpoint, now_us: int) -> None:
        pos, vel, acc = sp.flags
        self.bus.publish(topics.offboard_control_mode,
                         OffboardControlMode(now_us, position=pos, velocity=vel, acceleration=acc))
        if self._in_offboard():
            self.bus.publish(topics.trajectory_setpoint, TrajectorySetpoint(
                now_us, sp.position_ned, sp.velocity_ned, sp.acceleration_ned, yaw=sp.yaw,
                yawspeed=sp.yawspeed))

    def _on_set_position_target_local_ned(self, link: MavlinkLink, msg: mavlink2.MAVLink_message,
                                          now_us: int) -> None:
        if not self._setpoint_targets_us(msg):
            link.stats.rx_ignored += 1
            return
        if self.doc_strict:
            self._check_documented("SET_POSITION_TARGET_LOCAL_NED", msg.coordinate_frame, msg.type_mask,
                                   now_us)
        sp = decode_local_ned(msg.coordinate_frame, msg.type_mask, (msg.x, msg.y, msg.z),
                              (msg.vx, msg.vy, msg.vz), (msg.afx, msg.afy, msg.afz), msg.yaw, msg.yaw_rate,
                              self._attitude_q())
        if isinstance(sp, Rejected):
            self._text(now_us, sp.text)
            return
        self._publish_local(sp, now_us)

    def _global_reference(self) -> GlobalReference:
        lp = self.bus.latest(topics.vehicle_local_position)
        if lp is None or not (lp.xy_global and lp.z_global):
            return GlobalReference(None, 0.0)
        proj = self._projection
        if proj is None or proj[0] != lp.ref_lat or proj[1] != lp.ref_lon:
            from fcu.geo import MapProjection  # written by the geo helper
            proj = self._projection = (lp.ref_lat, lp.ref_lon, MapProjection(lp.ref_lat, lp.ref_lon))
        home = self.bus.latest(topics.home_position)
        home_alt = home.alt if home is not None and home.valid_alt else None
        terrain = lp.ref_alt - (lp.z + lp.dist_bottom) if lp.dist_bottom_valid else None
        return GlobalReference(proj[2], lp.ref_alt, home_alt, terrain)

    def _on_set_position_target_global_int(self, link: MavlinkLink, msg: mavlink2.MAVLink_message,
                                           now_us: int) -> None:
        if not self._setpoint_targets_us(msg):
            link.stats.rx_ignored += 1
            return
        if self.doc_strict:
            self._check_documented("SET_POSITION_TARGET_GLOBAL_INT", msg.coordinate_frame, msg.type_mask,
                                   now_us)
        sp = decode_global_int(msg.coordinate_frame, msg.type_mask, msg.lat_int, msg.lon_int, msg.alt,
                               (msg.vx, msg.vy, msg.vz), (msg.afx, msg.afy, msg.afz), msg.yaw, msg.yaw_rate,
                               self._global_reference())
        if sp is None:
            return
        if isinstance(sp, Rejected):
            self._text(now_us, sp.text)
            return
        self._publish_local(sp, now_us)

    def _on_set_attitude_target(self, link: MavlinkLink, msg: mavlink2.MAVLink_message, now_us: int) -> None:
        if not self._setpoint_targets_us(msg):
            link.stats.rx_ignored += 1
            return
        if self.doc_strict:
            self._check_documented("SET_ATTITUDE_TARGET", 0, msg.type_mask, now_us)
        tb = tuple(getattr(msg, "thrust_body", (0.0, 0.0, 0.0)))
        st = self.bus.latest(topics.vehicle_status)
        at = decode_attitude_target(msg.type_mask, tuple(msg.q), (msg.body_roll_rate, msg.body_pitch_rate,
                                    msg.body_yaw_rate), msg.thrust, tb, self.mav_type,
                                    st.vehicle_type if st is not None else 1)
        if at is None:
            return
        self.bus.publish(topics.offboard_control_mode,
                         OffboardControlMode(now_us, attitude=at.use_attitude, body_rate=at.use_rates))
        if not self._in_offboard():
            return
        if at.use_attitude:
            self.bus.publish(topics.vehicle_attitude_setpoint, VehicleAttitudeSetpoint(
                now_us, at.q_d, at.thrust_body, at.yaw_sp_move_rate))
        elif at.use_rates:  # attitude wins when both are given (PX4's receiver)
            r = at.rates_frd
            self.bus.publish(topics.vehicle_rates_setpoint,
                             VehicleRatesSetpoint(now_us, r[0], r[1], r[2], at.thrust_body))

    # --- parameters -----------------------------------------------------------------------

    def _param_targets_us(self, msg: mavlink2.MAVLink_message) -> bool:
        return msg.target_system == self.sysid and msg.target_component in (0, self.compid)

    def _on_param_request_list(self, link: MavlinkLink, msg: mavlink2.MAVLink_message, now_us: int) -> None:
        if not self._param_targets_us(msg):
            return
        t = link.params
        if t.index is None:
            t.index = -1 if self.hash_check else 0
            t.credit = 0.0
            t.last_us = now_us
        else:
            t.index = 0

    def _on_param_request_read(self, link: MavlinkLink, msg: mavlink2.MAVLink_message, now_us: int) -> None:
        if not self._param_targets_us(msg):
            return
        if msg.param_index >= 0:
            try:
                name = self.params.name_at(msg.param_index)
            except IndexError:
                return
        else:
            name = _param_name(msg.param_id)
            if name == pp.HASH_PARAM_ID:
                link.send_frame(pp.pack_param_value(link.mav, pp.HASH_PARAM_ID, pp.hash_raw(self.params),
                                                    pp.MAV_PARAM_TYPE_UINT32, len(self.params), -1))
                return
            if name not in self.params:
                return
        send_param(link, self.params, name)

    def _on_param_set(self, link: MavlinkLink, msg: mavlink2.MAVLink_message, now_us: int) -> None:
        if not self._param_targets_us(msg):
            return
        name = _param_name(msg.param_id)
        if name == pp.HASH_PARAM_ID:
            if self.hash_check:
                link.params.index = None
            return
        params = self.params
        if name not in params:
            log.info("PARAM_SET: unknown param %s", name)
            return
        ptype = params.type_of(name)
        wanted = pp.MAV_PARAM_TYPE_INT32 if ptype is ParamType.INT32 else pp.MAV_PARAM_TYPE_REAL32
        if msg.param_type != wanted:
            log.info("PARAM_SET %s: type %d, expected %d", name, msg.param_type, wanted)
            return
        value = pp.value_from_bytes(ptype, pp.raw_param_set_value(msg))
        gen = params.generation
        try:
            params.set(name, value)
        except (ValueError, UnknownParameter) as exc:
            log.info("PARAM_SET %s rejected: %s", name, exc)
        if params.generation != gen:
            link.param_echoed.add(name)
        send_param(link, params, name)


def _param_name(raw: str | bytes) -> str:
    if isinstance(raw, bytes):
        raw = raw.decode("ascii", "replace")
    return raw.split("\x00", 1)[0]


def send_param(link: MavlinkLink, params: Parameters, name: str) -> None:
    """Send one PARAM_VALUE (bytewise encoding, PX4 index and count) on ``link``."""
    ptype = params.type_of(name)
    link.send_frame(pp.pack_param_value(
        link.mav, name, pp.value_bytes(ptype, params[name]),
        pp.MAV_PARAM_TYPE_INT32 if ptype is ParamType.INT32 else pp.MAV_PARAM_TYPE_REAL32,
        len(params), params.index_of(name)))
