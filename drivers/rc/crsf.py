"""Crossfire (CRSF) / ExpressLRS: frame parser and encoder (pure, no I/O).

Wire: 420000 baud 8N1, not inverted. Frame: ``sync len type payload crc`` with sync 0xC8 (PX4's
``crsf_rc`` accepts only the flight-controller address), ``len`` = type + payload + crc (2..62),
CRC-8/DVB-S2 (poly 0xD5, init 0) over type + payload.

Frames used (as PX4 ``src/drivers/rc/crsf_rc/CrsfParser.cpp``):
- 0x16 RC_CHANNELS_PACKED, 22-byte payload, 16 x 11 bits LSB-first; each raw value is clamped to
  172..1811 and mapped linearly onto 1000..2000 µs, then truncated to an integer
  (172 -> 1000, 992 -> 1500, 1811 -> 2000).
- 0x14 LINK_STATISTICS, 10 bytes: uplink RSSI ant1 (-dBm), ant2, uplink LQ %, SNR, antenna,
  RF mode, TX power, downlink RSSI, LQ, SNR. PX4 reports rssi_dbm = -ant1 and LQ = uplink LQ.

A known type with the wrong length, a length that does not fit 64 bytes, or a bad CRC makes the
parser drop the sync byte and search again; frames of other types with a good CRC are skipped.
"""

from __future__ import annotations

from dataclasses import dataclass

SYNC = 0xC8
TYPE_LINK_STATISTICS = 0x14
TYPE_RC_CHANNELS_PACKED = 0x16
MAX_FRAME_LEN = 64
RC_PAYLOAD_LEN = 22
LINK_STATS_PAYLOAD_LEN = 10
_KNOWN_LEN = {TYPE_RC_CHANNELS_PACKED: RC_PAYLOAD_LEN + 2, TYPE_LINK_STATISTICS: LINK_STATS_PAYLOAD_LEN + 2}
CHANNELS = 16
RAW_MIN = 172
RAW_CENTER = 992
RAW_MAX = 1811
_MASK11 = 0x7FF


def _make_crc_table() -> tuple[int, ...]:
    table = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = ((c << 1) ^ 0xD5) & 0xFF if c & 0x80 else (c << 1) & 0xFF
        table.append(c)
    return tuple(table)


_CRC_TABLE = _make_crc_table()


def crc8_dvb_s2(data: bytes | bytearray | memoryview) -> int:
    """CRC-8/DVB-S2 (poly 0xD5, init 0, no reflection); ``crc8_dvb_s2(b"123456789") == 0xBC``."""
    crc = 0
    t = _CRC_TABLE
    for b in data:
        crc = t[crc ^ b]
    return crc


def raw_to_us(raw: int) -> int:
    """PX4 crsf_rc: clamp to 172..1811, map onto 1000..2000 µs, truncate."""
    r = RAW_MIN if raw < RAW_MIN else RAW_MAX if raw > RAW_MAX else raw
    return int((r - RAW_MIN) * 1000.0 / (RAW_MAX - RAW_MIN) + 1000.0)


_US_TABLE = tuple(raw_to_us(r) for r in range(2048))
_RAW_OF_US: dict[int, int] = {}
for _r in range(RAW_MAX, RAW_MIN - 1, -1):
    _RAW_OF_US[_US_TABLE[_r]] = _r


def us_to_raw(us: int) -> int:
    """Smallest raw value that PX4 decodes to ``us`` (1000..2000; clamped outside)."""
    return _RAW_OF_US[max(1000, min(2000, int(us)))]


@dataclass(frozen=True, slots=True)
class CrsfChannels:
    """RC_CHANNELS_PACKED: ``channels_us`` (16 values, µs) and the ``raw`` 11-bit values."""

    channels_us: tuple[int, ...]
    raw: tuple[int, ...]


@dataclass(frozen=True, slots=True)
class CrsfLinkStatistics:
    """LINK_STATISTICS fields; RSSI values are positive numbers meaning -dBm."""

    uplink_rssi_1: int
    uplink_rssi_2: int
    uplink_link_quality: int
    uplink_snr: int
    active_antenna: int
    rf_mode: int
    uplink_tx_power: int
    downlink_rssi: int
    downlink_link_quality: int
    downlink_snr: int

    @property
    def rssi_dbm(self) -> float:
        """PX4: ``rssi_dbm = -uplink_rssi_1``."""
        return -float(self.uplink_rssi_1)


CrsfFrame = CrsfChannels | CrsfLinkStatistics


def _s8(b: int) -> int:
    return b - 256 if b > 127 else b


def decode_rc_payload(payload: bytes) -> CrsfChannels:
    v = int.from_bytes(payload[:RC_PAYLOAD_LEN], "little")
    raw = tuple((v >> (11 * i)) & _MASK11 for i in range(CHANNELS))
    table = _US_TABLE
    return CrsfChannels(tuple(table[r] for r in raw), raw)


def decode_link_payload(p: bytes) -> CrsfLinkStatistics:
    return CrsfLinkStatistics(p[0], p[1], p[2], _s8(p[3]), p[4], p[5], p[6], p[7], p[8], _s8(p[9]))


def encode_frame(frame_type: int, payload: bytes, sync: int = SYNC) -> bytes:
    """A complete frame: sync, len, type, payload, CRC8."""
    body = bytes((frame_type & 0xFF,)) + bytes(payload)
    return bytes((sync, len(body) + 1)) + body + bytes((crc8_dvb_s2(body),))


def encode_channels(raw: list[int] | tuple[int, ...]) -> bytes:
    """RC_CHANNELS_PACKED frame from up to 16 raw 11-bit values (missing channels = RAW_CENTER)."""
    vals = list(raw)[:CHANNELS] + [RAW_CENTER] * (CHANNELS - min(len(raw), CHANNELS))
    v = 0
    for i, r in enumerate(vals):
        v |= (int(r) & _MASK11) << (11 * i)
    return encode_frame(TYPE_RC_CHANNELS_PACKED, v.to_bytes(RC_PAYLOAD_LEN, "little"))


def encode_channels_us(channels_us: list[int] | tuple[int, ...]) -> bytes:
    """RC_CHANNELS_PACKED frame from µs values (PX4 crsf_rc scaling inverted)."""
    return encode_channels([us_to_raw(u) for u in list(channels_us)[:CHANNELS]])


def encode_link_statistics(uplink_rssi_1: int = 60, uplink_rssi_2: int = 62, uplink_link_quality: int = 100,
                           uplink_snr: int = 10, active_antenna: int = 0, rf_mode: int = 4,
                           uplink_tx_power: int = 2, downlink_rssi: int = 55, downlink_link_quality: int = 99,
                           downlink_snr: int = 8) -> bytes:
    """LINK_STATISTICS frame (RSSIs as positive -dBm numbers, SNRs signed)."""
    p = bytes(x & 0xFF for x in (uplink_rssi_1, uplink_rssi_2, uplink_link_quality, uplink_snr,
                                 active_antenna, rf_mode, uplink_tx_power, downlink_rssi,
                                 downlink_link_quality, downlink_snr))
    return encode_frame(TYPE_LINK_STATISTICS, p)


class CrsfParser:
    """Byte-stream CRSF parser: ``feed(data) -> [CrsfChannels | CrsfLinkStatistics, ...]``.

    Never raises on bad input. Counters mirror PX4's parser statistics: ``disposed_bytes``,
    ``crc_errors``, ``bad_lengths``, ``unknown_frames`` (valid CRC, type not used), ``frames``.
    """

    __slots__ = ("_buf", "disposed_bytes", "crc_errors", "bad_lengths", "unknown_frames", "frames")

    def __init__(self) -> None:
        self._buf = bytearray()
        self.disposed_bytes = 0
        self.crc_errors = 0
        self.bad_lengths = 0
        self.unknown_frames = 0
        self.frames = 0

    def reset(self) -> None:
        self._buf.clear()

    @property
    def frame_drops(self) -> int:
        """Frames rejected (CRC or length)."""
        return self.crc_errors + self.bad_lengths

    def feed(self, data: bytes) -> list[CrsfFrame]:
        buf = self._buf
        buf += data
        out: list[CrsfFrame] = []
        i = 0
        n = len(buf)
        while True:
            j = buf.find(SYNC, i)
            if j < 0:
                self.disposed_bytes += n - i
                i = n
                break
            self.disposed_bytes += j - i
            i = j
            if n - j < 3:
                break
            length = buf[j + 1]
            ftype = buf[j + 2]
            known = _KNOWN_LEN.get(ftype)
            if (known is not None and length != known) or length < 2 or length + 2 > MAX_FRAME_LEN:
                self.bad_lengths += 1
                i = j + 1
                continue
            end = j + 2 + length
            if end > n:
                break
            body = buf[j + 2:end - 1]
            if crc8_dvb_s2(body) != buf[end - 1]:
                self.crc_errors += 1
                i = j + 1
                continue
            payload = bytes(body[1:])
            if ftype == TYPE_RC_CHANNELS_PACKED:
                out.append(decode_rc_payload(payload))
            elif ftype == TYPE_LINK_STATISTICS:
                out.append(decode_link_payload(payload))
            else:
                self.unknown_frames += 1
            i = end
        del buf[:i]
        self.frames += len(out)
        return out
