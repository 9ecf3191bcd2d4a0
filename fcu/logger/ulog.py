"""ULog message encoding (PX4 ``docs/en/dev_log/ulog_file_format.md``, ``src/modules/logger/messages.h``).

Every function returns the complete bytes of one message: the 3-byte header (``uint16
msg_size`` of the payload, ``uint8 msg_type``) and the payload, little-endian, packed. The file
starts with :func:`file_header` (magic ``ULog\\x01\\x12\\x35``, version 1 as PX4's
``Logger::write_header`` writes, start timestamp µs) followed at once by :func:`flag_bits`.
Key strings are ``"<type> <name>"`` (``"char[3] sys_name"``, ``"int32_t MAV_SYS_ID"``).
"""

from __future__ import annotations

import struct

MAGIC = b"ULog\x01\x12\x35"
FILE_VERSION = 1
SYNC_MAGIC = bytes((0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12))
COMPAT_DEFAULT_PARAMETERS = 0x01
"""``compat[0]`` bit 0: the log carries ``Q`` (default parameter) messages."""
LOG_LEVEL_INFO = 6

_HDR = struct.Struct("<HB")
_FILE_HDR = struct.Struct("<7sBQ")
_FLAGS = struct.Struct("<8s8s3Q")
_ADD = struct.Struct("<BH")
_DATA_ID = struct.Struct("<H")
_LOGGING = struct.Struct("<BQ")
_DROPOUT = struct.Struct("<H")

VALUE_TYPES: dict[str, str] = {
    "int8_t": "b", "uint8_t": "B", "int16_t": "h", "uint16_t": "H", "int32_t": "i", "uint32_t": "I",
    "int64_t": "q", "uint64_t": "Q", "float": "f", "double": "d", "bool": "?", "char": "c",
}
"""ULog field types → ``struct`` codes."""


def _msg(kind: bytes, payload: bytes) -> bytes:
    if len(payload) > 0xFFFF:
        raise ValueError(f"ULog message {kind!r} of {len(payload)} bytes is too long")
    return _HDR.pack(len(payload), kind[0]) + payload


def file_header(timestamp_us: int) -> bytes:
    """The 16-byte file header."""
    return _FILE_HDR.pack(MAGIC, FILE_VERSION, timestamp_us)


def flag_bits(compat: int = COMPAT_DEFAULT_PARAMETERS, incompat: int = 0) -> bytes:
    """``B``: compat/incompat flags (byte 0 only) and no appended offsets; must follow the header."""
    return _msg(b"B", _FLAGS.pack(bytes((compat,)) + bytes(7), bytes((incompat,)) + bytes(7), 0, 0, 0))


def format_message(name: str, fields: str) -> bytes:
    """``F``: ``name:type field;type field;...`` (``fields`` already ``;``-terminated)."""
    return _msg(b"F", f"{name}:{fields}".encode())


def _key_value(key: str, value: bytes) -> bytes:
    k = key.encode()
    return bytes((len(k),)) + k + value


def encode_value(type_name: str, value: object) -> tuple[str, bytes]:
    """(key type, raw bytes) of an info/parameter value: ``str`` → ``char[N]``, else ``type_name``."""
    if isinstance(value, str):
        raw = value.encode()
        return f"char[{len(raw)}]", raw
    return type_name, struct.pack("<" + VALUE_TYPES[type_name], value)


def info(name: str, value: str | int, type_name: str = "int32_t") -> bytes:
    """``I``: one information value (a string, or an integer of ``type_name``)."""
    t, raw = encode_value(type_name, value)
    return _msg(b"I", _key_value(f"{t} {name}", raw))


def info_multiple(name: str, value: str, is_continued: bool) -> bytes:
    """``M``: one piece of a multi-message info value."""
    t, raw = encode_value("char", value)
    return _msg(b"M", bytes((1 if is_continued else 0,)) + _key_value(f"{t} {name}", raw))


def _param_payload(name: str, is_int: bool, value: float | int) -> bytes:
    if is_int:
        return _key_value(f"int32_t {name}", struct.pack("<i", int(value)))
    return _key_value(f"float {name}", struct.pack("<f", float(value)))


def parameter(name: str, is_int: bool, value: float | int) -> bytes:
    """``P``: a parameter value (``int32_t`` or ``float``), initial or changed."""
    return _msg(b"P", _param_payload(name, is_int, value))


def parameter_default(name: str, is_int: bool, value: float | int, default_types: int = 1) -> bytes:
    """``Q``: a default value; ``default_types`` bit 0 system default, bit 1 airframe default."""
    return _msg(b"Q", bytes((default_types,)) + _param_payload(name, is_int, value))


def add_logged(msg_id: int, multi_id: int, name: str) -> bytes:
    """``A``: subscribe ``name`` instance ``multi_id`` as ``msg_id``."""
    return _msg(b"A", _ADD.pack(multi_id, msg_id) + name.encode())


def data_prefix(msg_id: int, payload_size: int) -> bytes:
    """The first 5 bytes of a ``D`` message of ``payload_size`` struct bytes (header + msg_id)."""
    return _HDR.pack(payload_size + 2, ord("D")) + _DATA_ID.pack(msg_id)


def logging(level: int, timestamp_us: int, text: str) -> bytes:
    """``L``: a logged string, ``level`` 0 (EMERG) .. 7 (DEBUG) written as ASCII ``'0'..'7'``."""
    return _msg(b"L", _LOGGING.pack(ord("0") + max(0, min(7, int(level))), timestamp_us) + text.encode())


def sync() -> bytes:
    """``S``: the synchronisation magic."""
    return _msg(b"S", SYNC_MAGIC)


def dropout(duration_ms: int) -> bytes:
    """``O``: data was lost for ``duration_ms`` (clamped to uint16)."""
    return _msg(b"O", _DROPOUT.pack(max(0, min(0xFFFF, int(duration_ms)))))
