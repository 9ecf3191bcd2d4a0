"""XCDR1 (plain CDR, little endian) for flat px4_msgs types, as the uXRCE-DDS agent puts them
on the wire.

A serialized sample is the 4-byte encapsulation header ``00 01 00 00`` (CDR_LE, options 0)
followed by the body: each field in ``.msg`` order, aligned to its own size (8 for 64-bit
types: XCDR1 aligns 64-bit values to 8, XCDR2 to 4) counted from the start of the body, fixed
arrays as their elements back to back, ``bool`` one byte. The body is padded to a multiple of
4 by the DDS writer (:mod:`drivers.dds.cyclone`), not here: :meth:`Codec.encode` gives the
canonical bytes (``rosbags``' ``serialize_cdr``, and what PX4's zenoh module sends).
Structs are ``@final`` (no DHEADER). One precomputed :class:`struct.Struct` per type does the
whole sample, so encoding and decoding cost one ``pack``/``unpack_from``.

:func:`codec` returns the :class:`Codec` of a type of :data:`fcu.dds.px4_msgs.MSGS`.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from functools import cache

from fcu.dds.px4_msgs import MSGS, MsgDef

CDR_LE_HEADER = b"\x00\x01\x00\x00"
"""Encapsulation header of an XCDR1 little-endian sample (XCDR2 would be ``00 07 00 00``)."""

_FORMATS: dict[str, tuple[str, int]] = {
    "bool": ("?", 1), "byte": ("B", 1), "char": ("B", 1), "int8": ("b", 1), "uint8": ("B", 1),
    "int16": ("h", 2), "uint16": ("H", 2), "int32": ("i", 4), "uint32": ("I", 4),
    "int64": ("q", 8), "uint64": ("Q", 8), "float32": ("f", 4), "float64": ("d", 8),
}


class CdrError(ValueError):
    """A sample that is not a valid XCDR1 little-endian encoding of the type."""


@dataclass(frozen=True, slots=True)
class Codec:
    """Encoder/decoder of one type. ``names`` and ``lengths`` are the fields in order (length
    0 = scalar); values are dicts ``{field: value}`` with fixed arrays as tuples."""

    msg: MsgDef
    body: struct.Struct
    names: tuple[str, ...]
    lengths: tuple[int, ...]
    size: int
    """Bytes of a whole sample: header + body."""

    def encode(self, values: dict) -> bytes:
        """The serialized sample of ``values`` (every field must be present). Raises
        ``struct.error`` for a value that does not fit its type."""
        flat: list = []
        for name, n in zip(self.names, self.lengths, strict=True):
            v = values[name]
            if n:
                if len(v) != n:
                    raise struct.error(f"{self.msg.name}.{name}: {n} values expected, got {len(v)}")
                flat.extend(v)
            else:
                flat.append(v)
        return CDR_LE_HEADER + self.body.pack(*flat)

    def decode(self, data: bytes | bytearray | memoryview) -> dict:
        """The field values of a serialized sample. Raises :class:`CdrError` for a wrong header
        (not XCDR1 little endian) or a sample shorter than the type; trailing bytes (padding)
        are ignored as DDS readers do."""
        if len(data) < 4 or bytes(data[:4]) != CDR_LE_HEADER:
            raise CdrError(f"{self.msg.name}: not an XCDR1 little-endian sample "
                           f"(header {bytes(data[:4]).hex() or 'missing'})")
        if len(data) - 4 < self.body.size:
            raise CdrError(f"{self.msg.name}: {len(data)} bytes, {self.body.size + 4} expected")
        flat = self.body.unpack_from(data, 4)
        out: dict = {}
        i = 0
        for name, n in zip(self.names, self.lengths, strict=True):
            if n:
                out[name] = flat[i:i + n]
                i += n
            else:
                out[name] = flat[i]
                i += 1
        return out

    def defaults(self) -> dict:
        """Every field at zero / False (a value-initialised uORB struct)."""
        out: dict = {}
        for (name, base, n) in self.msg.fields:
            zero = False if base == "bool" else (0.0 if base.startswith("float") else 0)
            out[name] = (zero,) * n if n else zero
        return out


@cache
def codec(type_name: str) -> Codec:
    """The codec of px4_msgs type ``type_name`` (KeyError if it is not generated)."""
    msg = MSGS[type_name]
    fmt = ["<"]
    offset = 0
    for (_name, base, _n) in msg.fields:
        code, size = _FORMATS[base]
        pad = -offset % size
        if pad:
            fmt.append(f"{pad}x")
            offset += pad
        n = _n or 1
        fmt.append(f"{n}{code}" if n > 1 else code)
        offset += size * n
    body = struct.Struct("".join(fmt))
    size = 4 + body.size
    return Codec(msg, body, tuple(f[0] for f in msg.fields), tuple(f[2] for f in msg.fields), size)
