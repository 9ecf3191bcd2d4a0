"""Virtual twins: ``virtual+sbus://`` and ``virtual+crsf://`` generate real frames in memory.

A twin encodes its current channel values (µs, PX4 scaling inverted) into wire frames at its
frame period, on the poll clock (lockstep-exact), and feeds them through the same parser and
mapping as the serial driver. Tests steer it with :meth:`set_channels`, :meth:`set_flags`
(SBUS frame-lost / failsafe), :meth:`set_link` (CRSF RSSI/LQ), :meth:`stop`/:meth:`start`
(link loss) and :meth:`inject` (raw garbage bytes).

URL options: ``period_ms`` (frame period; SBUS 7, CRSF 4), ``channels`` (comma-separated µs).
"""

from __future__ import annotations

from drivers.rc import crsf, sbus
from drivers.rc.base import RcInput
from drivers.rc.protocols import CrsfProtocol, SbusProtocol
from drivers.url import BadDriverOption, DriverURL

DEFAULT_CHANNELS_US: tuple[int, ...] = (1500, 1500, 1000, 1500) + (1000,) * 12 + (1000, 1000)
"""Roll/pitch/yaw centred, throttle low, switches low (AETR order as PX4/QGC default calibration)."""

_MAX_FRAMES_PER_POLL = 4


def _channels_option(text: str) -> tuple[int, ...]:
    vals = tuple(int(v) for v in text.split(",") if v.strip())
    if not 1 <= len(vals) <= 18 or any(not 800 <= v <= 2200 for v in vals):
        raise ValueError("1..18 comma-separated values in 800..2200 µs")
    return vals


class _VirtualRc(RcInput):
    FRAME_PERIOD_US = 7_000

    def __init__(self, channels_us: tuple[int, ...] | list[int] | None = None,
                 period_us: int | None = None) -> None:
        super().__init__()
        self.period_us = int(period_us or self.FRAME_PERIOD_US)
        if self.period_us <= 0:
            raise BadDriverOption("period must be positive")
        self.channels_us = tuple(DEFAULT_CHANNELS_US)
        if channels_us is not None:
            self.set_channels(channels_us)
        self.running = True
        self._next_frame_us: int | None = None
        self._pending = bytearray()
        self.frames_sent = 0

    def set_channels(self, channels_us: tuple[int, ...] | list[int]) -> None:
        """Set channel values, µs; missing trailing channels keep their value."""
        vals = list(self.channels_us)
        for i, v in enumerate(list(channels_us)[:18]):
            vals[i] = int(v)
        self.channels_us = tuple(vals)

    def stop(self) -> None:
        """Stop sending frames (transmitter off / out of range)."""
        self.running = False

    def start(self) -> None:
        self.running = True

    def inject(self, data: bytes) -> None:
        """Queue raw bytes to be read before the next generated frame."""
        self._pending += data

    def _encode(self) -> bytes:
        raise NotImplementedError

    def _read(self, now_us: int) -> bytes:
        out = bytes(self._pending)
        self._pending.clear()
        if not self.running:
            self._next_frame_us = None
            return out
        if self._next_frame_us is None:
            self._next_frame_us = now_us
        n = 0
        while now_us >= self._next_frame_us and n < _MAX_FRAMES_PER_POLL:
            out += self._encode()
            self._next_frame_us += self.period_us
            self.frames_sent += 1
            n += 1
        if now_us >= self._next_frame_us:
            self._next_frame_us = now_us + self.period_us
        return out

    @classmethod
    def from_url(cls, url: DriverURL):
        opts = url.take({"period_ms": float, "channels": _channels_option})
        period_ms = opts.get("period_ms")
        if period_ms is not None and not 0.5 <= period_ms <= 1000.0:
            raise BadDriverOption(f"{url.raw}: period_ms must be in 0.5..1000")
        return cls(channels_us=opts.get("channels"),  # type: ignore[arg-type]
                   period_us=int(period_ms * 1000) if period_ms is not None else None)


class VirtualSbusInput(SbusProtocol, _VirtualRc):
    """SBUS twin (``virtual+sbus://``); default frame period 7 ms."""

    FRAME_PERIOD_US = 7_000

    def __init__(self, channels_us=None, period_us: int | None = None) -> None:
        _VirtualRc.__init__(self, channels_us, period_us)
        self.frame_lost = False
        self.failsafe = False
        self._cache_key: tuple | None = None
        self._cache = b""
        self._init_protocol()

    def set_flags(self, frame_lost: bool = False, failsafe: bool = False) -> None:
        self.frame_lost = frame_lost
        self.failsafe = failsafe

    def _encode(self) -> bytes:
        key = (self.channels_us, self.frame_lost, self.failsafe)
        if key != self._cache_key:
            self._cache_key = key
            self._cache = sbus.encode_frame_us(self.channels_us, frame_lost=self.frame_lost,
                                               failsafe=self.failsafe)
        return self._cache


class VirtualCrsfInput(CrsfProtocol, _VirtualRc):
    """CRSF twin (``virtual+crsf://``); default 4 ms (250 Hz); LINK_STATISTICS every 25th frame."""

    FRAME_PERIOD_US = 4_000
    LINK_EVERY = 25

    def __init__(self, channels_us=None, period_us: int | None = None) -> None:
        _VirtualRc.__init__(self, channels_us, period_us)
        self.rssi_dbm = -60
        self.link_quality = 100
        self._cache_key: tuple | None = None
        self._cache = b""
        self._init_protocol()

    def set_link(self, rssi_dbm: int = -60, link_quality: int = 100) -> None:
        self.rssi_dbm = int(rssi_dbm)
        self.link_quality = int(link_quality)

    def _encode(self) -> bytes:
        if self.channels_us != self._cache_key:
            self._cache_key = self.channels_us
            self._cache = crsf.encode_channels_us(self.channels_us[:16])
        out = self._cache
        if self.frames_sent % self.LINK_EVERY == 0:
            out += crsf.encode_link_statistics(uplink_rssi_1=max(0, min(255, -self.rssi_dbm)),
                                               uplink_link_quality=max(0, min(100, self.link_quality)))
        return out
