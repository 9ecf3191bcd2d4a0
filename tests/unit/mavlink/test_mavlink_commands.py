"""COMMAND_LONG / COMMAND_INT routing, the commands the endpoint answers, ACK relay, SET_MODE."""

from __future__ import annotations

import math

from mavlink_harness import Harness

from fcu.msg import topics
from fcu.msg.commands import VehicleCommandAck
from fcu.msg.status import HomePosition

ACCEPTED, DENIED, UNSUPPORTED, FAILED = 0, 2, 3, 4
EXTENDED_SYS_STATE = 245


def commands(h: Harness):
    sub = h.bus.subscribe(topics.vehicle_command)
    out = []
    while (c := sub.update()) is not None:
        out.append(c)
    return out


def ack_for(h: Harness, command: int, peer=None):
    acks = [a for a in h.acks(peer) if a.command == command]
    assert acks, f"no ACK for {command}"
    return acks[-1]


def test_request_message_accepted_and_denied(h):
    h.command_long(512, 148)
    assert ack_for(h, 512).result == ACCEPTED
    av = h.peer.of_type("AUTOPILOT_VERSION")[-1]
    assert av.capabilities & 16 and av.capabilities & 8192  # PARAM_ENCODE_BYTEWISE, MAVLINK2
    assert av.capabilities & (4 | 8 | 32 | 64 | 128 | 2048)
    assert av.flight_sw_version == 0x010F00FF
    h.peer.inbox.clear()
    h.command_long(512, 242)  # HOME_POSITION before home is set
    assert ack_for(h, 512).result == DENIED
    h.peer.inbox.clear()
    h.command_long(512, 9999)
    assert ack_for(h, 512).result == DENIED
    h.bus.publish(topics.home_position, HomePosition(h.now_us, lat=47.0, lon=8.0, alt=400.0, valid_hpos=True,
                                                     valid_alt=True))
    h.peer.inbox.clear()
    h.command_long(410)  # GET_HOME_POSITION
    assert ack_for(h, 410).result == ACCEPTED
    assert h.peer.of_type("HOME_POSITION")[-1].latitude == 470000000


def test_capabilities_and_protocol_version_accept_broadcast(h):
    h.command_long(520, 1, target=(0, 0))
    assert ack_for(h, 520).result == ACCEPTED
    assert h.peer.of_type("AUTOPILOT_VERSION")
    h.command_long(519, 1, target=(0, 0))
    assert ack_for(h, 519).result == ACCEPTED


def test_protocol_version_frame_is_valid():
    from mavlink_harness import make_params
    from pymavlink.dialects.v20 import common as mavlink2
    from pymavlink.generator.mavcrc import x25crc

    from fcu.bus import Bus
    from fcu.mavlink.streams import StreamEncoder
    from fcu.mavlink.wire import PROTOCOL_VERSION

    mav = mavlink2.MAVLink(None, 1, 1)
    frame = PROTOCOL_VERSION.frame(mav, StreamEncoder(Bus(), make_params()).protocol_version())
    assert frame[0] == 0xFD and frame[7:10] == bytes((44, 1, 0))  # id 300
    crc = x25crc(frame[1:-2])
    crc.accumulate(bytes((217,)))
    assert frame[-2:] == crc.crc.to_bytes(2, "little")
    assert int.from_bytes(frame[10:12], "little") == 200 and mav.seq == 1


def test_set_message_interval_rules(h):
    h.command_long(511, 0, 100000)
    assert ack_for(h, 511).result == FAILED  # HEARTBEAT
    h.peer.inbox.clear()
    h.command_long(511, 9999, 100000)
    assert ack_for(h, 511).result == FAILED
    h.peer.inbox.clear()
    h.command_long(511, EXTENDED_SYS_STATE, 100000, 1.0)
    assert ack_for(h, 511).result == FAILED  # param3 set
    h.peer.inbox.clear()
    h.command_long(511, EXTENDED_SYS_STATE, 50000)  # 20 Hz, unused params NaN
    assert ack_for(h, 511).result == ACCEPTED
    assert h.link.stream_rate_hz("EXTENDED_SYS_STATE") == 20.0
    h.peer.poll(0.05)
    h.peer.inbox.clear()
    h.tick(400)
    h.peer.poll(0.05)
    assert 19 <= len(h.peer.of_type("EXTENDED_SYS_STATE")) <= 21
    h.command_long(511, EXTENDED_SYS_STATE, -1)
    assert h.link.stream_rate_hz("EXTENDED_SYS_STATE") == 0.0
    h.command_long(511, EXTENDED_SYS_STATE, 0)
    assert h.link.stream_rate_hz("EXTENDED_SYS_STATE") == 5.0  # ONBOARD default
    h.peer.inbox.clear()
    h.command_long(510, EXTENDED_SYS_STATE)
    assert ack_for(h, 510).result == ACCEPTED
    assert h.peer.of_type("MESSAGE_INTERVAL")[-1].interval_us == 200000


def test_command_long_becomes_vehicle_command_with_nan(h):
    sub = h.bus.subscribe(topics.vehicle_command)
    h.command_long(400, 1.0)
    cmd = sub.update()
    assert cmd is not None and cmd.command == 400 and cmd.param1 == 1.0
    unused = (cmd.param2, cmd.param3, cmd.param4, cmd.param5, cmd.param6, cmd.param7)
    assert all(math.isnan(p) for p in unused)
    assert (cmd.source_system, cmd.source_component, cmd.from_external) == (255, 190, True)
    assert (cmd.target_system, cmd.target_component) == (1, 1)
    assert not h.acks()  # the commander answers


def test_command_targeting_drops(h):
    sub = h.bus.subscribe(topics.vehicle_command)
    h.command_long(400, 1.0, target=(0, 0))  # broadcast
    h.command_long(400, 1.0, target=(2, 1))  # other system
    h.command_long(400, 1.0, target=(1, 42))  # other component
    h.command_long(512, 148, target=(0, 0))  # REQUEST_MESSAGE broadcast: ignored too
    assert sub.update() is None and not h.acks()
    h.command_long(400, 1.0, target=(1, 0))  # any component of ours
    assert sub.update() is not None
    # a sender with our own ids is ignored
    from mavlink_harness import Peer
    twin = Peer(h.link.transport.local_address, sysid=1, compid=1)
    try:
        h.command_long(400, 1.0, peer=twin)
        assert sub.update() is None
    finally:
        twin.close()


def test_int32_max_lat_lon_denied(h):
    sub = h.bus.subscribe(topics.vehicle_command)
    h.command_long(192, -1, 1, 0, float("nan"), 2147483647.0, 2147483647.0, 10.0)
    assert ack_for(h, 192).result == DENIED
    assert sub.update() is None


def test_command_int_lat_lon(h):
    sub = h.bus.subscribe(topics.vehicle_command)
    mav = h.peer.mav
    h.send(mav.command_int_encode(1, 1, 6, 192, 0, 0, -1, 1, 0, float("nan"), 473977419, 85455938, 500.0))
    cmd = sub.update()
    assert cmd.param5 == 47.3977419 and cmd.param6 == 8.5455938 and cmd.param7 == 500.0 and cmd.frame == 6
    h.send(mav.command_int_encode(1, 1, 6, 192, 0, 0, -1, 1, 0, 0, 2147483647, 2147483647, 500.0))
    cmd = sub.update()
    assert math.isnan(cmd.param5) and math.isnan(cmd.param6)
    h.send(mav.command_int_encode(1, 1, 6, 192, 0, 0, -1, 1, 0, 0, 0x7FF80000, 0x7FF80000, 500.0))
    assert sub.update() is None and ack_for(h, 192).result == DENIED


def test_ack_relay_to_every_link():
    h = Harness(("onboard", "normal"))
    try:
        h.bus.publish(topics.vehicle_command_ack, VehicleCommandAck(h.now_us, 400, 1, target_system=255,
                                                                    target_component=190))
        h.bus.publish(topics.vehicle_command_ack, VehicleCommandAck(h.now_us, 176, 0, target_system=245,
                                                                    target_component=5))
        h.tick(1)
        for p in h.peers:
            p.poll(0.05)
            acks = [(a.command, a.result, a.target_system, a.target_component) for a in h.acks(p)]
            assert acks == [(400, 1, 255, 190), (176, 0, 245, 5)]
    finally:
        h.close()


def test_set_mode_message_becomes_do_set_mode(h):
    sub = h.bus.subscribe(topics.vehicle_command)
    h.send(h.peer.mav.set_mode_encode(1, 1, 6 << 16))
    cmd = sub.update()
    assert (cmd.command, cmd.param1, cmd.param2, cmd.param3) == (176, 1.0, 6.0, 0.0)
    h.send(h.peer.mav.set_mode_encode(1, 129, (4 << 16) | (3 << 24)))
    cmd = sub.update()
    assert (cmd.param1, cmd.param2, cmd.param3) == (129.0, 4.0, 3.0)
    h.send(h.peer.mav.set_mode_encode(7, 1, 6 << 16))
    assert sub.update() is None


def test_gcs_presence_noted(h):
    assert h.link.gcs_heartbeat_us is not None and h.link.peer_system == 255
    h.send(h.peer.mav.heartbeat_encode(18, 8, 0, 0, 0, 3))  # an onboard computer, not a GCS
    assert h.link.last_heartbeat_us > h.link.gcs_heartbeat_us


def test_manual_control_and_rc_override_published(h):
    mc_sub = h.bus.subscribe(topics.manual_control_input)
    rc_sub = h.bus.subscribe(topics.input_rc)
    h.send(h.peer.mav.manual_control_encode(1, 500, -250, 1000, 0, 0))
    sp = mc_sub.update()
    assert (sp.pitch, sp.roll, sp.throttle, sp.data_source) == (0.5, -0.25, 1.0, 2)
    h.send(h.peer.mav.manual_control_encode(9, 500, -250, 1000, 0, 0))  # other system
    assert mc_sub.update() is None
    h.send(h.peer.mav.rc_channels_override_encode(1, 1, 1500, 1600, 1000, 1500, *([65535] * 4)))
    rc = rc_sub.update()
    assert rc.values[:4] == (1500, 1600, 1000, 1500) and rc.channel_count == 4


def test_acks_of_commands_answered_by_mavlink_go_out_on_every_link():
    from mavlink_harness import Harness

    h = Harness(("onboard", "normal"))
    try:
        gcs = h.peers[1]
        for p in h.peers:
            p.poll(0.05)
            p.inbox.clear()
        h.command_long(511, 0.0, 100000.0)  # SET_MESSAGE_INTERVAL HEARTBEAT from the first peer
        h.tick(2)
        gcs.poll(0.05)
        for peer in h.peers:
            acks = [a for a in peer.of_type("COMMAND_ACK") if a.command == 511]
            assert [(a.result, a.target_system, a.target_component) for a in acks] == [(4, 255, 190)]
    finally:
        h.close()
