"""PX4's parameter wire encoding: bytewise INT32, the ``_HASH_CHECK`` CRC, PARAM_VALUE frames.

PX4 copies an INT32 parameter's 4 bytes into PARAM_VALUE's float field (no numeric cast) and
reads PARAM_SET the same way. pymavlink keeps ``param_value`` as a Python float (a C double),
which sets the quiet bit of any int32 that looks like a signalling NaN, so everything here works
on the 4 raw bytes.
"""

from __future__ import annotations

import struct
import zlib

from pymavlink.dialects.v20 import common as mavlink2

from fcu.params import Parameters, ParamType

HASH_PARAM_ID = "_HASH_CHECK"
MAV_PARAM_TYPE_UINT32 = 5
MAV_PARAM_TYPE_INT32 = 6
MAV_PARAM_TYPE_REAL32 = 9

_I32 = struct.Struct("<i")
_F32 = struct.Struct("<f")
_U32 = struct.Struct("<I")
_PARAM_VALUE = struct.Struct("<4sHH16sB")
_PARAM_VALUE_CRC_EXTRA = mavlink2.MAVLink_param_value_message.crc_extra


def crc32part(data: bytes, crc: int = 0) -> int:
    """NuttX ``crc32part``: reflected polynomial 0xEDB88320, no pre- or post-inversion."""
    return ~zlib.crc32(data, ~crc & 0xFFFFFFFF) & 0xFFFFFFFF


def value_bytes(ptype: ParamType, value: float | int) -> bytes:
    """The 4 bytes PX4 stores for a value: int32 or float32, little-endian."""
    return _I32.pack(int(value)) if ptype is ParamType.INT32 else _F32.pack(float(value))


def value_from_bytes(ptype: ParamType, raw: bytes) -> float | int:
    """Inverse of :func:`value_bytes` (exact for every int32 bit pattern)."""
    return _I32.unpack(raw)[0] if ptype is ParamType.INT32 else _F32.unpack(raw)[0]


def param_hash(params: Parameters) -> int:
    """PX4 ``param_hash_check``: CRC over name bytes + 4 value bytes of every parameter, in
    index (name) order. All our parameters count as used and non-volatile."""
    crc = 0
    for name in params.names():
        crc = crc32part(name.encode("ascii"), crc)
        crc = crc32part(value_bytes(params.type_of(name), params[name]), crc)
    return crc


def hash_raw(params: Parameters) -> bytes:
    return _U32.pack(param_hash(params))


def pack_param_value(mav: mavlink2.MAVLink, param_id: str, raw_value: bytes, param_type: int,
                     param_count: int, param_index: int) -> bytes:
    """A complete PARAM_VALUE frame with ``raw_value`` copied into the value field untouched.

    Uses (and advances) ``mav``'s sequence number, system and component id.
    """
    msg = mavlink2.MAVLink_param_value_message(b"", 0.0, param_type, param_count, param_index & 0xFFFF)
    payload = _PARAM_VALUE.pack(raw_value, param_count, param_index & 0xFFFF,
                                param_id.encode("ascii")[:16], param_type)
    buf = msg._pack(mav, _PARAM_VALUE_CRC_EXTRA, payload)
    mav.seq = (mav.seq + 1) & 0xFF
    return buf


def raw_param_set_value(msg: mavlink2.MAVLink_message) -> bytes:
    """The 4 raw value bytes of a received PARAM_SET (payload bytes 0-3, zero-padded if the
    MAVLink 2 payload was truncated)."""
    buf = msg.get_msgbuf()
    start = 10 if buf and buf[0] == mavlink2.PROTOCOL_MARKER_V2 else 6
    raw = bytes(buf[start:start + 4])
    mlen = buf[1] if buf else 0
    if mlen < 4:
        raw = raw[:mlen] + bytes(4 - mlen)
    return raw
