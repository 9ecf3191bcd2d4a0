"""MAVLink 2 framing straight from field values, without pymavlink message objects.

A :class:`MessageSpec` holds one message's facts (id, CRC_EXTRA, the wire-order payload
``struct.Struct``), taken from pymavlink's dialect classes. :meth:`MessageSpec.pack` builds the
payload from field values **in wire order** (pymavlink's ``ordered_fieldnames``, arrays
expanded) and truncates trailing zero bytes as MAVLink 2 requires (at least one byte is kept).
:func:`frame` adds the header (seq, sysid, compid taken from, and seq advanced on, a pymavlink
``MAVLink`` codec, so both paths share one sequence) and the CRC-16/MCRF4XX with CRC_EXTRA.
The bytes are identical to pymavlink's ``msg.pack(mav)`` (unsigned MAVLink 2).
"""

from __future__ import annotations

import struct

from fastcrc.crc16 import mcrf4xx
from pymavlink.dialects.v20 import common as mavlink2

STX_V2 = 0xFD
HEADER_LEN = 10
CHECKSUM_LEN = 2
_HEADER = struct.Struct("<BBBBBBHB")
"""The header after the STX byte: len, incompat, compat, seq, sysid, compid, msgid (24 bit)."""
_STX = bytes((STX_V2,))
_CRC = struct.Struct("<H")


class MessageSpec:
    """Wire facts of one message: ``msg_id``, ``name``, ``crc_extra``, ``payload_struct``
    (wire order), ``max_len`` (untruncated payload bytes)."""

    __slots__ = ("msg_id", "name", "crc_extra", "payload_struct", "max_len", "_pack", "_extra",
                 "_id_lo", "_id_hi")

    def __init__(self, msg_id: int, name: str, crc_extra: int, fmt: str) -> None:
        self.msg_id = msg_id
        self.name = name
        self.crc_extra = crc_extra
        self.payload_struct = struct.Struct(fmt)
        self.max_len = self.payload_struct.size
        self._pack = self.payload_struct.pack
        self._extra = bytes((crc_extra,))
        self._id_lo = msg_id & 0xFFFF
        self._id_hi = msg_id >> 16

    @classmethod
    def of(cls, message_class: type[mavlink2.MAVLink_message]) -> MessageSpec:
        """From a pymavlink dialect class (e.g. ``mavlink2.MAVLink_attitude_message``)."""
        return cls(message_class.id, message_class.msgname, message_class.crc_extra,
                   message_class.unpacker.format)

    def pack(self, *wire_values: object) -> bytes:
        """The truncated payload of fields given in wire order (struct errors propagate)."""
        return self._pack(*wire_values).rstrip(b"\x00") or b"\x00"

    def frame(self, mav: mavlink2.MAVLink, payload: bytes) -> bytes:
        """A complete frame of an already packed payload; advances ``mav.seq``."""
        seq = mav.seq
        mav.seq = (seq + 1) & 0xFF
        body = _HEADER.pack(len(payload), 0, 0, seq, mav.srcSystem, mav.srcComponent,
                            self._id_lo, self._id_hi) + payload
        return _STX + body + _CRC.pack(mcrf4xx(self._extra, mcrf4xx(body, 0xFFFF)))

    def __repr__(self) -> str:
        return f"MessageSpec({self.name}, id={self.msg_id}, crc_extra={self.crc_extra})"


def frame(mav: mavlink2.MAVLink, spec: MessageSpec, payload: bytes) -> bytes:
    """``spec.frame(mav, payload)``."""
    return spec.frame(mav, payload)


def spec(name: str) -> MessageSpec:
    """The spec of a common-dialect message by MAVLink name (``"ATTITUDE"``): pymavlink's, or
    one of :data:`EXTRA_SPECS` that pymavlink lacks; KeyError if neither has it."""
    extra = EXTRA_SPECS.get(name)
    if extra is not None:
        return extra
    cls = getattr(mavlink2, f"MAVLink_{name.lower()}_message", None)
    if cls is None:
        raise KeyError(name)
    return MessageSpec.of(cls)


PROTOCOL_VERSION = MessageSpec(300, "PROTOCOL_VERSION", 217, "<HHH8s8s")
"""PROTOCOL_VERSION (id 300) is missing from pymavlink's common dialect."""

ESC_INFO = MessageSpec(290, "ESC_INFO", 251, "<Q4IH4H4hBBBB")
"""ESC_INFO (id 290; not in pymavlink 2.4.50). Wire order (mavgen: by type size, stable):
time_usec u64, error_count u32[4], counter u16, failure_flags u16[4], temperature i16[4] (cdegC,
INT16_MAX = unknown), index u8, count u8, connection_type u8, info u8 (online bitmask). 46 bytes.
Definition and CRC_EXTRA from MAVLink ``common.xml``; ``fcu/mavlink/esc_messages.xml`` holds the
same definition for mavgen (the tests recompute CRC_EXTRA from it)."""

ESC_STATUS = MessageSpec(291, "ESC_STATUS", 10, "<Q4i4f4fB")
"""ESC_STATUS (id 291; not in pymavlink 2.4.50). Wire order: time_usec u64, rpm i32[4],
voltage f32[4] (V), current f32[4] (A), index u8. 57 bytes."""

EXTRA_SPECS: dict[str, MessageSpec] = {s.name: s for s in (PROTOCOL_VERSION, ESC_INFO, ESC_STATUS)}
"""Messages PX4 sends that pymavlink's common dialect lacks, by name."""
