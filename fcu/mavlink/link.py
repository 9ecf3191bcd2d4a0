"""One MAVLink link: a byte transport, a pymavlink codec, per-link stream rates and state."""

from __future__ import annotations

from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink2

from drivers.mavlink.base import Transport
from fcu.mavlink.streams import PROFILE_RATES_HZ, STREAMS, UNLIMITED, StreamDef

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


@dataclass(slots=True)
class StreamSlot:
    """A configured stream on one link: rate (Hz, UNLIMITED = on every update), next due time,
    last topic generation sent."""

    stream: StreamDef
    rate_hz: float
    interval_us: int = 0
    next_due_us: int = 0
    last_generation: int = -1

    def set_rate(self, rate_hz: float, now_us: int) -> None:
        self.rate_hz = rate_hz
        self.interval_us = round(1e6 / rate_hz) if rate_hz > 0 else 0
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
        profile: ``"normal"`` (GCS) or ``"onboard"`` (companion/API): PX4's default rates.
        rate_overrides_hz: stream name -> Hz replacing the profile's rate (0 = off).
        name: for logs; defaults to the transport's description.

    The codec's srcSystem/srcComponent are set from MAV_SYS_ID/MAV_COMP_ID by the modules.
    """

    def __init__(self, transport: Transport, profile: str = "normal",
                 rate_overrides_hz: dict[str, float] | None = None, name: str | None = None) -> None:
        if profile not in PROFILE_RATES_HZ:
            raise ValueError(f"unknown stream profile {profile!r}; known: {', '.join(PROFILES)}")
        self.transport = transport
        self.profile = profile
        self.name = name or transport.description
        self.mav = mavlink2.MAVLink(None, srcSystem=1, srcComponent=1)
        self.mav.robust_parsing = True
        self.stats = LinkStats()
        rates = dict(PROFILE_RATES_HZ[profile])
        for k, v in (rate_overrides_hz or {}).items():
            if k in STREAMS:
                rates[k] = v
        self.default_rates_hz = rates
        self.slots: dict[str, StreamSlot] = {}
        for name_, rate in rates.items():
            slot = StreamSlot(STREAMS[name_], rate)
            slot.set_rate(rate, 0)
            self.slots[name_] = slot
        self.heartbeat_next_us = 0
        self.version_sent = not transport.is_serial
        """PX4 sends AUTOPILOT_VERSION once at start on serial links."""
        self.next_due_us = 0
        self.params = ParamTransfer()
        self.param_echoed: set[str] = set()
        self.last_heartbeat_us: int | None = None
        self.gcs_heartbeat_us: int | None = None
        self.peer_system: int | None = None
        self.peer_component: int | None = None

    # --- sending -----------------------------------------------------------------------

    def send(self, msg: mavlink2.MAVLink_message) -> None:
        """Pack with this link's codec (sequence advances) and write."""
        mav = self.mav
        buf = msg.pack(mav)
        mav.seq = (mav.seq + 1) & 0xFF
        self.stats.tx_messages += 1
        self.transport.write(buf)

    def send_frame(self, frame: bytes) -> None:
        """Write an already packed frame (packed with ``self.mav``)."""
        self.stats.tx_messages += 1
        self.transport.write(frame)

    # --- stream configuration ------------------------------------------------------------

    def set_stream_rate(self, name: str, rate_hz: float, now_us: int) -> None:
        """Set a stream's rate on this link (Hz; 0 = off; UNLIMITED = every update)."""
        slot = self.slots.get(name)
        if slot is None:
            slot = self.slots[name] = StreamSlot(STREAMS[name], rate_hz)
        slot.set_rate(rate_hz, now_us)
        self.next_due_us = min(self.next_due_us, now_us)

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

    def close(self) -> None:
        self.transport.close()

    def __repr__(self) -> str:
        return f"MavlinkLink({self.name!r}, {self.profile})"

