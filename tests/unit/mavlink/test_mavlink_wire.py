"""The fast encoder (fcu.mavlink.wire + StreamEncoder payloads) is byte-identical to pymavlink."""

from __future__ import annotations

import math

import pytest
from mavlink_harness import make_params, publish_everything
from pymavlink.dialects.v20 import common as mavlink2

from fcu.bus import Bus
from fcu.mavlink.streams import SPECS, STREAMS, StreamEncoder
from fcu.mavlink.wire import EXTRA_SPECS, spec
from fcu.msg import ActuatorMotors, topics

NAN = float("nan")


def _codec(seq: int = 17) -> mavlink2.MAVLink:
    mav = mavlink2.MAVLink(None, srcSystem=1, srcComponent=1)
    mav.seq = seq
    return mav


def _repack(frame: bytes, seq: int) -> bytes:
    """Parse ``frame`` with pymavlink and pack the decoded message again with pymavlink."""
    msg = _codec().parse_char(frame)
    assert msg is not None and msg.get_type() != "BAD_DATA", msg
    return msg.pack(_codec(seq))


def test_same_fields_same_bytes_as_pymavlink():
    mav_a, mav_b = _codec(5), _codec(5)
    cases = [
        (mav_a.heartbeat_encode(2, 12, 209, (6 << 16), 4, 3),
         spec("HEARTBEAT").pack(6 << 16, 2, 12, 209, 4, 3)),
        (mav_a.attitude_encode(1234, 0.1, -0.2, 3.0, 0.0, 0.0, 0.0),
         spec("ATTITUDE").pack(1234, 0.1, -0.2, 3.0, 0.0, 0.0, 0.0)),
        (mav_a.attitude_target_encode(9, 0, (1.0, 0.0, 0.0, 0.0), 0.1, 0.2, 0.3, 0.5),
         spec("ATTITUDE_TARGET").pack(9, 1.0, 0.0, 0.0, 0.0, 0.1, 0.2, 0.3, 0.5, 0)),
        (mav_a.position_target_local_ned_encode(7, 1, 3576, 1, 2, -3, NAN, NAN, NAN, 0, 0, 0, 1.5, 0),
         spec("POSITION_TARGET_LOCAL_NED").pack(7, 1, 2, -3, NAN, NAN, NAN, 0, 0, 0, 1.5, 0, 3576, 1)),
        (mav_a.extended_sys_state_encode(0, 0), spec("EXTENDED_SYS_STATE").pack(0, 0)),  # all zero: 1 byte
        (mav_a.statustext_encode(2, b"x" * 50, 7, 1), spec("STATUSTEXT").pack(2, b"x" * 50, 7, 1)),
        (mav_a.command_ack_encode(400, 1, 0, 0, 255, 190), spec("COMMAND_ACK").pack(400, 1, 0, 0, 255, 190)),
        (mav_a.timesync_encode(123, 456), spec("TIMESYNC").pack(123, 456)),
    ]
    for msg, payload in cases:
        theirs = msg.pack(mav_a)
        mav_a.seq = (mav_a.seq + 1) & 0xFF
        ours = spec(msg.get_type()).frame(mav_b, payload)
        assert ours == theirs, msg.get_type()
    assert mav_a.seq == mav_b.seq


@pytest.fixture
def encoder() -> StreamEncoder:
    bus = Bus()
    publish_everything(bus, 3_000_000)
    return StreamEncoder(bus, make_params())


_DECODABLE = [n for n in STREAMS if n not in EXTRA_SPECS and n != "GPS2_RAW"]
"""GPS2_RAW never has a payload here (one GPS receiver; see test_mavlink_link_features)."""


@pytest.mark.parametrize("name", sorted({*_DECODABLE, "HEARTBEAT", "AUTOPILOT_VERSION", "FLIGHT_INFORMATION",
                                         "STORAGE_INFORMATION"}))
def test_every_stream_frame_repacks_identically(encoder, name):
    if name == "AUTOPILOT_VERSION":
        payload = encoder.autopilot_version(1)
    elif name == "FLIGHT_INFORMATION":
        payload = encoder.flight_information(3_000_000)
    elif name == "STORAGE_INFORMATION":
        payload = encoder.storage_information(3_000_000)
    else:
        payload = encoder.encode(name, 3_000_000)
    assert payload is not None, name
    frame = SPECS[name].frame(_codec(17), payload)
    assert len(frame) == 12 + len(payload) and (len(payload) == 1 or payload[-1] != 0)
    assert frame == _repack(frame, 17), name


def test_decoded_values(encoder):
    msg = _codec().parse_char(SPECS["GLOBAL_POSITION_INT"].frame(_codec(), encoder.global_position_int(0)))
    assert msg.lat == 473977000 and msg.relative_alt == 3250 and msg.hdg == round(math.degrees(1.2) * 100)
    msg = _codec().parse_char(SPECS["POSITION_TARGET_LOCAL_NED"].frame(
        _codec(), encoder.position_target_local_ned(0)))
    assert msg.type_mask == 2 | 8 | 448 | 1024 | 2048 and msg.coordinate_frame == 1 and msg.z == -5.0
    msg = _codec().parse_char(SPECS["RC_CHANNELS"].frame(_codec(), encoder.rc_channels(0)))
    assert msg.chancount == 8 and msg.chan8_raw == 1500 and msg.chan9_raw == 65535 and msg.rssi == 80
    msg = _codec().parse_char(SPECS["HEARTBEAT"].frame(_codec(), encoder.heartbeat(0)))
    assert msg.custom_mode == 6 << 16 and msg.base_mode & 128 and msg.autopilot == 12


def test_servo_output_raw_from_motors_without_an_output_driver():
    """PX4 SITL pwm_out_sim mapping: NaN / negative -> 900, [0, 1] -> 1000..2000 µs rounded,
    above 1 (and +inf) -> 2000; unused outputs 0; frames like pymavlink's."""
    bus = Bus()
    nan, inf = float("nan"), float("inf")
    control = (nan, -0.1, 0.0, 0.25, 0.9996, 1.0, 7.0, inf, -inf, 0.5)
    bus.publish(topics.actuator_motors, ActuatorMotors(7_000, control=control))
    payload = StreamEncoder(bus, make_params()).servo_output_raw(0)
    msg = _codec().parse_char(SPECS["SERVO_OUTPUT_RAW"].frame(_codec(), payload))
    servos = [getattr(msg, f"servo{i}_raw") for i in range(1, 17)]
    assert servos == [900, 900, 1000, 1250, 2000, 2000, 2000, 2000, 900, 1500] + [0] * 6
    assert msg.time_usec == 7_000 and msg.port == 0
