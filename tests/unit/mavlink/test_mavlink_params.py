"""Parameter protocol: read/list/set, bytewise INT32 on raw bytes, _HASH_CHECK CRC, pacing."""

from __future__ import annotations

import struct

import pytest
from mavlink_harness import Harness, int_of, raw_value
from pymavlink.dialects.v20 import common as mavlink2

from fcu.mavlink import param_protocol as pp

SNAN_BITS = 2139095041  # 0x7F800001: a signalling NaN if read as a float


def crc32_bitwise(data: bytes, crc: int = 0) -> int:
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = (crc >> 1) ^ (0xEDB88320 if crc & 1 else 0)
    return crc


def reference_hash(params) -> int:
    crc = 0
    for name in params.names():
        fmt = "<i" if params.type_of(name).name == "INT32" else "<f"
        crc = crc32_bitwise(name.encode() + struct.pack(fmt, params[name]), crc)
    return crc


def param_values(h: Harness) -> list:
    h.peer.poll(0.05)
    return h.peer.of_type("PARAM_VALUE")


def param_set_frame(mav: mavlink2.MAVLink, name: str, raw: bytes, ptype: int, target=(1, 1)) -> bytes:
    """A PARAM_SET with exact value bytes (pymavlink would quieten a signalling NaN)."""
    msg = mavlink2.MAVLink_param_set_message(target[0], target[1], name.encode(), 0.0, ptype)
    payload = struct.pack("<4sBB16sB", raw, target[0], target[1], name.encode(), ptype)
    buf = msg._pack(mav, mavlink2.MAVLink_param_set_message.crc_extra, payload)
    mav.seq = (mav.seq + 1) & 0xFF
    return buf


def set_raw(h: Harness, name: str, raw: bytes, ptype: int) -> list:
    h.peer.send_bytes(param_set_frame(h.peer.mav, name, raw, ptype))
    h.pump()
    h.peer.poll(0.05)
    return [m for m in h.peer.of_type("PARAM_VALUE") if m.param_id == name]


def test_crc32part_matches_bitwise():
    for data, init in ((b"", 0), (b"MAV_SYS_ID\x01\x00\x00\x00", 0), (bytes(range(256)), 0x12345678)):
        assert pp.crc32part(data, init) == crc32_bitwise(data, init)


def test_request_read_by_name_and_index(h):
    h.send(h.peer.mav.param_request_read_encode(1, 1, b"MIS_TAKEOFF_ALT", -1))
    pv = param_values(h)[-1]
    assert (pv.param_id, pv.param_type, pv.param_value) == ("MIS_TAKEOFF_ALT", 9, 2.5)
    assert pv.param_index == h.params.index_of("MIS_TAKEOFF_ALT") and pv.param_count == len(h.params)
    idx = h.params.index_of("SYS_AUTOSTART")
    h.send(h.peer.mav.param_request_read_encode(1, 1, b"", idx))
    pv = param_values(h)[-1]
    assert (pv.param_id, pv.param_type, int_of(pv)) == ("SYS_AUTOSTART", 6, 4001)
    h.peer.inbox.clear()
    h.send(h.peer.mav.param_request_read_encode(1, 1, b"NO_SUCH_PARAM", -1))
    h.send(h.peer.mav.param_request_read_encode(1, 1, b"", 9999))
    h.send(h.peer.mav.param_request_read_encode(1, 9, b"MIS_TAKEOFF_ALT", -1))  # not our component
    assert not param_values(h)


def test_request_list_hash_first_then_all_paced(h):
    h.send(h.peer.mav.param_request_list_encode(1, 1))
    per_tick = []
    for _ in range(10):
        h.peer.poll(0.02)
        before = len(h.peer.of_type("PARAM_VALUE"))
        h.tick(1)
        h.peer.poll(0.02)
        per_tick.append(len(h.peer.of_type("PARAM_VALUE")) - before)
    values = h.peer.of_type("PARAM_VALUE")
    assert max(per_tick) <= 5  # 20 per 10 ms at 2.5 ms ticks
    first = values[0]
    assert (first.param_id, first.param_index, first.param_type) == ("_HASH_CHECK", 65535, 5)
    assert struct.unpack("<I", raw_value(first))[0] == reference_hash(h.params)
    assert [v.param_id for v in values[1:]] == h.params.names()
    assert [v.param_index for v in values[1:]] == list(range(len(h.params)))


def test_hash_disabled_and_hash_check_stops_transfer(h):
    h.params.set("MAV_HASH_CHK_EN", 0)
    h.tick(1)
    h.peer.poll(0.02)
    h.peer.inbox.clear()
    h.send(h.peer.mav.param_request_list_encode(1, 1))
    h.tick(1)
    values = param_values(h)
    assert values[0].param_id == h.params.names()[0]
    h.send(h.peer.mav.param_set_encode(1, 1, b"_HASH_CHECK", 0.0, 5))
    assert h.link.params.index is not None  # ignored while the hash check is disabled
    h.params.set("MAV_HASH_CHK_EN", 1)
    h.link.params.index = 3  # a transfer under way
    h.send(h.peer.mav.param_set_encode(1, 1, b"_HASH_CHECK", 0.0, 5))
    assert h.link.params.index is None  # a cache hit stops the transfer


def test_param_set_float_echo_and_rejections(h):
    echo = set_raw(h, "COM_OF_LOSS_T", struct.pack("<f", 2.5), 9)
    assert echo and echo[-1].param_value == 2.5 and h.params["COM_OF_LOSS_T"] == 2.5
    h.peer.inbox.clear()
    assert not set_raw(h, "COM_OF_LOSS_T", struct.pack("<i", 3), 6)  # wrong type: no reply
    assert not set_raw(h, "NOT_A_PARAM", struct.pack("<f", 1.0), 9)  # unknown: no reply
    assert h.params["COM_OF_LOSS_T"] == 2.5
    echo = set_raw(h, "COM_OF_LOSS_T", struct.pack("<f", 99.0), 9)  # above max 60: unchanged, echoed
    assert echo[-1].param_value == 2.5 and h.params["COM_OF_LOSS_T"] == 2.5
    h.tick(2)
    assert len([m for m in param_values(h) if m.param_id == "COM_OF_LOSS_T"]) == 1


@pytest.mark.parametrize("value", [4002, -1, 2147483647, 16777217, SNAN_BITS, -8388607])
def test_param_set_int32_exact_bytes(h, value):
    raw = struct.pack("<i", value)
    echo = set_raw(h, "TEST_RAW_I32", raw, 6)
    assert h.params["TEST_RAW_I32"] == value
    assert raw_value(echo[-1]) == raw and echo[-1].param_type == 6
    h.peer.inbox.clear()
    h.send(h.peer.mav.param_request_read_encode(1, 1, b"TEST_RAW_I32", -1))
    assert raw_value(param_values(h)[-1]) == raw


def test_internal_change_broadcast_on_every_link():
    h = Harness(("onboard", "normal"))
    try:
        h.params.set("MIS_TAKEOFF_ALT", 5.0)
        h.tick(1)
        for p in h.peers:
            p.poll(0.05)
            assert [m.param_value for m in p.of_type("PARAM_VALUE")] == [5.0]
    finally:
        h.close()
