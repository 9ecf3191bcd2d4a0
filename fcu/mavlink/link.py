"""One MAVLink link: a byte transport, a pymavlink codec, per-link stream rates and state.

Everything sent on a link is queued and written once per module update (:meth:`flush`), so a
tick's frames leave in one datagram / write (split at ``transport.max_write`` bytes, e.g. the
UDP MTU); MAVLink over UDP allows several frames per datagram and PX4 batches the same way.
Stream rates are scaled down to the link's data rate as PX4's ``update_rate_mult`` does, and a
serial link with a baud rate never gets more bytes than the wire carries (PX4 drops a message
when the UART's TX buffer lacks room; we drop it when the byte budget does).
"""

from __future__ import annotations

from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink2

from drivers.mavlink.base import Transport
from fcu.mavlink.streams import PROFILE_DATARATE_BPS, PROFILE_RATES_HZ, SPECS, STREAMS, UNLIMITED, StreamDef
from fcu.mavlink.wire import CHECKSUM_LEN, HEADER_LEN, MessageSpec

RATE_MULT_MIN = 0.05
"""PX4: the multiplier never drops below 5 % so that something is always sent."""
TX_BUFFER_BYTES = 1500
"""The emulated serial TX buffer: at most this many bytes may wait for the wire."""
HEARTBEAT_FRAME_BYTES = HEADER_LEN + CHECKSUM_LEN + 9

PROFILES = tuple(PROFILE_RATES_HZ)


@dataclass(slots=True)
class LinkStats:
    """Per-link counters: frames parsed, bad CRC / garbage / unknown id, handler errors,
    messages ignored (targeting, disabled), frames sent, encode errors."""

    rx_messages: int = 0
    rx_bad_crc: int = 0
    rx_garbage: int = 0
    rx_unknown: int = 0
    rx_parser_errors: int = 0
    rx_handler_errors: int = 0
    rx_ignored: int = 0
    tx_messages: int = 0
    tx_encode_errors: int = 0
    tx_overruns: int = 0
    """Frames dropped because the serial byte budget (TX buffer) was full."""
    rx_bad_signature: int = 0
    """Frames refused by message signing (unsigned where required, bad key, replayed, stale)."""


@dataclass(slots=True)
class StreamSlot:
    """A configured stream on one link: rate (Hz, UNLIMITED = on every update), next due time,
    last topic generation sent."""

    stream: StreamDef
    rate_hz: float
    interval_us: int = 0
    """Effective interval: the configured one divided by the link's rate multiplier."""
    base_interval_us: int = 0
    next_due_us: int = 0
    last_generation: int = -1
    size_avg: float = 0.0
    """Average frame size sent (bytes; starts at the largest, 0 while the data is missing)."""

    def set_rate(self, rate_hz: float, now_us: int, rate_mult: float = 1.0) -> None:
        self.rate_hz = rate_hz
        self.base_interval_us = round(1e6 / rate_hz) if rate_hz > 0 else 0
        self.interval_us = round(self.base_interval_us / rate_mult)
        self.next_due_us = now_us


@dataclass(slots=True)
class ParamTransfer:
    """State of a PARAM_REQUEST_LIST answer: next index (−1 = the hash comes first), None when
    idle; ``credit`` paces it (messages allowed now)."""

    index: int | None = None
    credit: float = 0.0
    last_us: int = 0


class MavlinkLink:
    """A transport plus a MAVLink 2 codec and this link's stream table.

    Args:
        transport: the byte pipe (``drivers.mavlink``).
        profile: ``"normal"`` (GCS), ``"onboard"`` (companion/API) or ``"radio"`` (normal on a
            telemetry radio): PX4's default rates.
        rate_overrides_hz: stream name -> Hz replacing the profile's rate (0 = off).
        name: for logs; defaults to the transport's description.
        datarate_bps: PX4's ``-r`` / MAV_x_RATE: bytes/s the streams may use; None = the
            profile's default (radio: 1200), else baud / 20 on a serial link with a baud rate,
            else unlimited. Streams are scaled down to fit (:meth:`update_rate_mult`).

    The codec's srcSystem/srcComponent are set from MAV_SYS_ID/MAV_COMP_ID by the modules.
    Sending: :meth:`send` (a pymavlink message), :meth:`send_payload` (a packed payload),
    :meth:`send_frame` (a complete frame packed with ``self.mav``); all are queued until
    :meth:`flush`, which the receiver and the streamer call at the end of their updates.
    """

    def __init__(self, transport: Transport, profile: str = "normal",
                 rate_overrides_hz: dict[str, float] | None = None, name: str | None = None,
                 datarate_bps: float | None = None) -> None:
        if profile not in PROFILE_RATES_HZ:
            raise ValueError(f"unknown stream profile {profile!r}; known: {', '.join(PROFILES)}")
        if datarate_bps is not None and datarate_bps <= 0:
            raise ValueError(f"data rate must be > 0 B/s, not {datarate_bps}")
        self.transport = transport
        self.profile = profile
        self.name = name or transport.description
        self.mav = mavlink2.MAVLink(None, srcSystem=1, srcComponent=1)
        self.mav.robust_parsing = True
        self.stats = LinkStats()
        baud = getattr(transport, "baud", None)
        if datarate_bps is None:
            datarate_bps = PROFILE_DATARATE_BPS.get(profile)
            if datarate_bps is None and baud:
                datarate_bps = baud / 20
        self.datarate_bps: float | None = datarate_bps
        self.line_rate_bps: float | None = baud / 10 if baud else None
        """What the wire carries (8N1: 10 bits per byte); None = not limited."""
        self.rate_mult = 1.0
        self._tx_credit = float(TX_BUFFER_BYTES)
        self._tx_credit_us = 0
        self.max_write: int | None = getattr(transport, "max_write", None)
        self._out: list[bytes] = []
        self.signer = None
        """A :class:`fcu.mavlink.signing.LinkSigner` while signing is on: every frame queued
        is signed (:meth:`send_frame`)."""
        rates = dict(PROFILE_RATES_HZ[profile])
        for k, v in (rate_overrides_hz or {}).items():
            if k in STREAMS:
                rates[k] = v
        self.default_rates_hz = rates
        self.slots: dict[str, StreamSlot] = {}
        self.timed_slots: list[StreamSlot] = []
        """Slots with a rate > 0, in configuration order (PX4 sends due streams in its list order)."""
        self.unlimited_slots: list[StreamSlot] = []
        self.active_slots: list[StreamSlot] = []
        for name_, rate in rates.items():
            self._new_slot(name_, rate, 0)
        self._sort_slots()
        self.heartbeat_next_us = 0
        self.version_sent = not transport.is_serial
        """PX4 sends AUTOPILOT_VERSION once at start on serial links."""
        self.next_due_us = 0
        self.params = ParamTransfer()
        self.param_echoed: set[str] = set()
        self.last_heartbeat_us: int | None = None
        self.gcs_heartbeat_us: int | None = None
        self.onboard_heartbeat_us: int | None = None
        self.peer_system: int | None = None
        self.peer_component: int | None = None
        self.peer_type: int | None = None
        self.telemetry_due = True
        """Publish telemetry_status at the next streamer update (a remote appeared)."""
        self.update_rate_mult()

    def _sort_slots(self) -> None:
        self.timed_slots = [s for s in self.slots.values() if s.rate_hz > 0]
        self.unlimited_slots = [s for s in self.slots.values() if s.rate_hz == UNLIMITED]
        self.active_slots = self.unlimited_slots + self.timed_slots

    def _new_slot(self, name: str, rate_hz: float, now_us: int) -> StreamSlot:
        size = float(SPECS[name].max_len + HEADER_LEN + CHECKSUM_LEN)
        slot = StreamSlot(STREAMS[name], rate_hz, size_avg=size)
        slot.set_rate(rate_hz, now_us, self.rate_mult)
        self.slots[name] = slot
        return slot

    # --- sending -----------------------------------------------------------------------

    def send(self, msg: mavlink2.MAVLink_message) -> None:
        """Pack with this link's codec (sequence advances) and queue."""
        mav = self.mav
        buf = msg.pack(mav)
        mav.seq = (mav.seq + 1) & 0xFF
        self.send_frame(buf)

    def send_payload(self, spec: MessageSpec, payload: bytes) -> int:
        """Frame a packed payload (:mod:`fcu.mavlink.wire`) with this link's codec and queue
        it; returns the frame's size (0 if dropped by the serial byte budget)."""
        return self.send_frame(spec.frame(self.mav, payload))

    def send_frame(self, frame: bytes) -> int:
        """Queue an already packed frame (packed with ``self.mav``); returns its size, or 0
        if the serial byte budget dropped it."""
        if self.signer is not None:
            frame = self.signer.sign(frame)
        n = len(frame)
        if self.line_rate_bps is not None:
            if n > self._tx_credit:
                self.stats.tx_overruns += 1
                return 0
            self._tx_credit -= n
        self._out.append(frame)
        self.stats.tx_messages += 1
        return n

    def tx_room(self, now_us: int) -> float:
        """Bytes that may be queued now (the serial budget refilled to ``now_us``; inf when
        the link is not rate limited). Call before sending at ``now_us``."""
        rate = self.line_rate_bps
        if rate is None:
            return float("inf")
        dt = now_us - self._tx_credit_us
        if dt > 0:
            self._tx_credit_us = now_us
            c = self._tx_credit + dt * rate * 1e-6
            self._tx_credit = c if c < TX_BUFFER_BYTES else float(TX_BUFFER_BYTES)
        return self._tx_credit

    def flush(self) -> None:
        """Write everything queued: one transport write, or as few as ``max_write`` allows
        (whole frames per write)."""
        out = self._out
        if not out:
            return
        limit = self.max_write
        write = self.transport.write
        if len(out) == 1:
            write(out[0])
        elif limit is None:
            write(b"".join(out))
        else:
            data = b"".join(out)
            if len(data) <= limit:
                write(data)
            else:
                chunk: list[bytes] = []
                size = 0
                for frame in out:
                    if size + len(frame) > limit and chunk:
                        write(b"".join(chunk))
                        chunk, size = [], 0
                    chunk.append(frame)
                    size += len(frame)
                write(b"".join(chunk))
        out.clear()

    # --- stream configuration ------------------------------------------------------------

    def set_stream_rate(self, name: str, rate_hz: float, now_us: int) -> None:
        """Set a stream's rate on this link (Hz; 0 = off; UNLIMITED = every update)."""
        slot = self.slots.get(name)
        if slot is None:
            slot = self._new_slot(name, rate_hz, now_us)
        slot.set_rate(rate_hz, now_us, self.rate_mult)
        self.next_due_us = min(self.next_due_us, now_us)
        self._sort_slots()
        self.update_rate_mult()

    def reset_stream_rate(self, name: str, now_us: int) -> None:
        """Back to the profile's default (off if the profile does not have it)."""
        self.set_stream_rate(name, self.default_rates_hz.get(name, 0.0), now_us)

    def stream_rate_hz(self, name: str) -> float:
        slot = self.slots.get(name)
        return 0.0 if slot is None else slot.rate_hz

    def stream_interval_us(self, name: str) -> int:
        """MESSAGE_INTERVAL semantics: µs, −1 = off, 0 = every update (unlimited)."""
        rate = self.stream_rate_hz(name)
        if rate == UNLIMITED:
            return 0
        return -1 if rate <= 0 else round(1e6 / rate)

    def update_rate_mult(self) -> float:
        """PX4 ``update_rate_mult``: (data rate − constant-rate streams) / Σ size_avg × rate,
        at most 1, at least 0.05; applied to every stream's interval. HEARTBEAT is the
        constant-rate stream; unlimited-rate streams do not count."""
        mult = 1.0
        if self.datarate_bps is not None:
            rate = 0.0
            for slot in self.slots.values():
                if slot.rate_hz > 0:
                    rate += slot.size_avg * slot.rate_hz
            if rate > 0:
                mult = (self.datarate_bps - HEARTBEAT_FRAME_BYTES) / rate
            mult = RATE_MULT_MIN if mult < RATE_MULT_MIN else 1.0 if mult > 1.0 else mult
        if mult != self.rate_mult:
            self.rate_mult = mult
            for slot in self.slots.values():
                slot.interval_us = round(slot.base_interval_us / mult)
        return mult

    def close(self) -> None:
        self.flush()
        self.transport.close()

    def __repr__(self) -> str:
        return f"MavlinkLink({self.name!r}, {self.profile})"
