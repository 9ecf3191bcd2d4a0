"""Futaba SBUS: frame parser and encoder (pure, no I/O).

Wire: 100000 baud, 8E2, inverted logic (the inversion is done by hardware, never here).
Frame: 25 bytes ``0x0F``, 22 bytes = 16 channels x 11 bits LSB-first, flags byte
(bit0 ch17, bit1 ch18, bit2 frame lost, bit3 failsafe), end byte (0x00 SBUS1; 0x04/0x14/0x24/0x34
SBUS2 telemetry slots).

Scaling is PX4's ``src/lib/rc/sbus.cpp``: nominally raw 200..1800 -> 1000..2000 µs, computed as
``us = int(raw * 0.625 + 0.5) + 874`` (the offset is truncated, so 200 -> 999, 1800 -> 1999;
172 -> 982, 992 -> 1494, 1811 -> 2006); ch17/ch18 are
998 (off) or 1998 (on). Failsafe sets both ``failsafe`` and ``frame_lost``; frame-lost alone is a
skipped frame, not a link loss.

Framing: PX4 relies on inter-frame gaps on a real UART; a byte stream (pty, buffered reads) has
none, so this parser finds a start byte, takes 25 bytes and accepts them only if the end byte is
a valid SBUS1/SBUS2 end marker; otherwise it drops one byte and searches again (counted in
``frame_drops``). SBUS has no checksum, so a garbage run that happens to look like a frame is
accepted, as on PX4.
"""

from __future__ import annotations

from dataclasses import dataclass

FRAME_LEN = 25
START_BYTE = 0x0F
END_BYTES = frozenset((0x00, 0x04, 0x14, 0x24, 0x34))
FLAG_CH17 = 0x01
FLAG_CH18 = 0x02
FLAG_FRAME_LOST = 0x04
FLAG_FAILSAFE = 0x08
CHANNELS = 16
RAW_MIN = 172
RAW_CENTER = 992
RAW_MAX = 1811
_SCALE = 0.625  # (2000 - 1000) / (1800 - 200)
_OFFSET = 874  # int(1000 - (0.625 * 200 + 0.5))
_MASK11 = 0x7FF


def raw_to_us(raw: int) -> int:
    """PX4's SBUS raw (0..2047) -> pulse width, µs."""
    return int(raw * _SCALE + 0.5) + _OFFSET


_US_TABLE = tuple(raw_to_us(r) for r in range(2048))
_RAW_OF_US: dict[int, int] = {}
for _r in range(2047, -1, -1):
    _RAW_OF_US[_US_TABLE[_r]] = _r


def us_to_raw(us: int) -> int:
    """Inverse of :func:`raw_to_us`: the smallest raw value PX4 decodes to ``us`` (nearest if
    none; clamped to 11 bits)."""
    raw = _RAW_OF_US.get(us)
    if raw is not None:
        return raw
    return max(0, min(_MASK11, round((us - _OFFSET) / _SCALE)))


@dataclass(frozen=True, slots=True)
class SbusFrame:
    """One decoded SBUS frame.

    channels_us: 18 values, µs (16 proportional + ch17/ch18 as 998/1998).
    raw: the 16 raw 11-bit values.
    frame_lost: receiver flags a lost frame (PX4 ``frame_drop``); failsafe: receiver in failsafe.
    end_byte: 0x00 for SBUS1, 0x04/0x14/0x24/0x34 for SBUS2.
    """

    channels_us: tuple[int, ...]
    raw: tuple[int, ...]
    frame_lost: bool
    failsafe: bool
    end_byte: int = 0x00


def decode_frame(frame: bytes) -> SbusFrame:
    """Decode exactly one 25-byte frame (start/end bytes already checked by the caller)."""
    v = int.from_bytes(frame[1:23], "little")
    raw = tuple((v >> (11 * i)) & _MASK11 for i in range(CHANNELS))
    flags = frame[23]
    table = _US_TABLE
    us = [table[r] for r in raw]
    us.append(1998 if flags & FLAG_CH17 else 998)
    us.append(1998 if flags & FLAG_CH18 else 998)
    failsafe = bool(flags & FLAG_FAILSAFE)
    lost = failsafe or bool(flags & FLAG_FRAME_LOST)
    return SbusFrame(tuple(us), raw, lost, failsafe, frame[24])


def encode_frame(raw: list[int] | tuple[int, ...], ch17: bool = False, ch18: bool = False,
                 frame_lost: bool = False, failsafe: bool = False, end_byte: int = 0x00) -> bytes:
    """Build a 25-byte SBUS frame from up to 16 raw 11-bit values (missing channels = 0)."""
    v = 0
    for i, r in enumerate(list(raw)[:CHANNELS]):
        v |= (int(r) & _MASK11) << (11 * i)
    flags = ((FLAG_CH17 if ch17 else 0) | (FLAG_CH18 if ch18 else 0)
             | (FLAG_FRAME_LOST if frame_lost else 0) | (FLAG_FAILSAFE if failsafe else 0))
    return bytes((START_BYTE,)) + v.to_bytes(22, "little") + bytes((flags, end_byte & 0xFF))


def encode_frame_us(channels_us: list[int] | tuple[int, ...], **flags: bool | int) -> bytes:
    """Like :func:`encode_frame` from µs values (PX4 scaling inverted); ch17/18 taken from
    ``channels_us[16:18]`` (> 1500 = on) unless given as keywords."""
    us = list(channels_us)
    raw = [us_to_raw(u) for u in us[:CHANNELS]]
    flags.setdefault("ch17", len(us) > 16 and us[16] > 1500)
    flags.setdefault("ch18", len(us) > 17 and us[17] > 1500)
    return encode_frame(raw, **flags)  # type: ignore[arg-type]


class SbusParser:
    """Byte-stream SBUS parser: ``feed(data) -> [SbusFrame, ...]``; never raises on bad input.

    Attributes:
        frame_drops: garbage runs and rejected candidate frames while resynchronising (PX4
            ``sbus_frame_drops``; diagnostic only).
        frames: frames decoded so far.
    """

    __slots__ = ("_buf", "frame_drops", "frames")

    def __init__(self) -> None:
        self._buf = bytearray()
        self.frame_drops = 0
        self.frames = 0

    def reset(self) -> None:
        self._buf.clear()

    def feed(self, data: bytes) -> list[SbusFrame]:
        buf = self._buf
        buf += data
        out: list[SbusFrame] = []
        i = 0
        n = len(buf)
        while True:
            j = buf.find(START_BYTE, i)
            if j < 0:
                if n > i:
                    self.frame_drops += 1
                i = n
                break
            if j > i:
                self.frame_drops += 1
            if n - j < FRAME_LEN:
                i = j
                break
            if buf[j + 24] in END_BYTES:
                out.append(decode_frame(bytes(buf[j:j + FRAME_LEN])))
                i = j + FRAME_LEN
            else:
                self.frame_drops += 1
                i = j + 1
        del buf[:i]
        self.frames += len(out)
        return out
