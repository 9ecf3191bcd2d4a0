"""Issue 3 items 1 and 5 over real links, lockstep: every setpoint form flying the vehicle,
several links at once, a 57600-baud radio never overrun, and a fuzzed link."""

from __future__ import annotations

import math
import os
import random
import select
import socket

from pymavlink.dialects.v20 import common as mavlink2

from fcu.geo import MapProjection
from fcu.mavlink import open_link
from fcu.msg import NavState
from fcu.msg.topics import telemetry_status, vehicle_attitude, vehicle_local_position
from hil.clock import LockstepClock
from hil.runner import SimulatedVehicle
from tests.scenario.harness import Client

MAIN_OFFBOARD = 6
FRAME_GLOBAL_INT, FRAME_GLOBAL_RELATIVE_ALT_INT, FRAME_BODY_NED = 5, 6, 8
MASK_POS_YAW = 0b0000_1001_1111_1000  # position + yaw
MASK_VEL_YAW = 0b0000_1001_1100_0111  # velocity + yaw


def yaw_of(q) -> float:
    w, x, y, z = q
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def pos_yaw(s, x: float, y: float, z: float, yaw: float):
    return s.position_sp(x, y, z, yaw=yaw, mask=MASK_POS_YAW)


def offboard_hover(s, z: float = -3.0, yaw: float = 0.0, seconds: float = 10.0) -> None:
    s.stream(lambda: pos_yaw(s, 0, 0, z, yaw), 0.5)
    assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
    assert [a.result for a in s.arm()] == [0]
    s.stream(lambda: pos_yaw(s, 0, 0, z, yaw), seconds)
    assert s.status.nav_state == NavState.OFFBOARD and abs(s.pos.z - z) < 0.3


def test_body_ned_velocity_after_90_deg_yaw_moves_east(scenario):
    s = scenario
    offboard_hover(s, yaw=math.pi / 2, seconds=8.0)
    assert abs(yaw_of(s.vehicle.bus.latest(vehicle_attitude).q) - math.pi / 2) < 0.05
    x0, y0 = s.pos.x, s.pos.y
    mav = s.client.mav
    s.stream(lambda: mav.set_position_target_local_ned_encode(
        0, 1, 1, FRAME_BODY_NED, MASK_VEL_YAW | 1024, 0, 0, 0, 2.0, 0, 0, 0, 0, 0, 0, 0), 3.0)
    assert s.pos.y - y0 > 3.0, "forward in the body frame is east after a 90° yaw"
    assert abs(s.pos.x - x0) < 0.5


def test_global_int_setpoint_reaches_the_projected_point(scenario):
    s = scenario
    offboard_hover(s)
    lp = s.vehicle.bus.latest(vehicle_local_position)
    lat, lon = MapProjection(lp.ref_lat, lp.ref_lon).reproject(6.0, -4.0)
    sp = mavlink2.MAVLink_set_position_target_global_int_message(
        0, 1, 1, FRAME_GLOBAL_INT, MASK_POS_YAW, round(lat * 1e7), round(lon * 1e7), lp.ref_alt + 4.0,
        0, 0, 0, 0, 0, 0, 0.0, 0)
    s.stream(lambda: sp, 10.0)
    assert abs(s.pos.x - 6.0) < 0.3 and abs(s.pos.y + 4.0) < 0.3 and abs(s.pos.z + 4.0) < 0.3
    rel = mavlink2.MAVLink_set_position_target_global_int_message(
        0, 1, 1, FRAME_GLOBAL_RELATIVE_ALT_INT, MASK_POS_YAW, round(lat * 1e7), round(lon * 1e7), 2.0,
        0, 0, 0, 0, 0, 0, 0.0, 0)
    s.stream(lambda: rel, 6.0)
    assert abs(s.pos.z + 2.0) < 0.3, "relative altitude: 2 m above home"
    bad = mavlink2.MAVLink_set_position_target_global_int_message(
        0, 1, 1, 1, MASK_POS_YAW, 0, 0, 0.0, 0, 0, 0, 0, 0, 0, 0.0, 0)
    s.send(bad)
    s.run(0.1)
    assert (2, "SET_POSITION_TARGET_GLOBAL_INT invalid coordinate frame 1") in s.statustexts()


def test_attitude_target_body_rates_mode_turns(scenario):
    s = scenario
    offboard_hover(s)
    mav = s.client.mav
    yaw0 = yaw_of(s.vehicle.bus.latest(vehicle_attitude).q)
    hover = s.vehicle.model.hover_thrust  # the x500's (0.73), not its airframe's MPC_THR_HOVER 0.60
    s.stream(lambda: mav.set_attitude_target_encode(0, 1, 1, 128, (1, 0, 0, 0), 0.0, 0.0, 0.5, hover), 2.0)
    yaw1 = yaw_of(s.vehicle.bus.latest(vehicle_attitude).q)
    turned = math.remainder(yaw1 - yaw0, 2 * math.pi)
    assert 0.6 < turned < 1.2, f"0.5 rad/s for 2 s turned {turned:.2f} rad"
    assert s.status.nav_state == NavState.OFFBOARD and abs(s.pos.z + 3.0) < 1.0


def test_timesync_ping_and_long_statustext(scenario):
    s = scenario
    mav = s.client.mav
    s.send(mav.timesync_encode(0, 123456789))
    s.send(mav.ping_encode(42, 7, 0, 0))
    s.run(0.05)
    ts = [m for m in s.client.of_type("TIMESYNC") if m.ts1 == 123456789]
    assert ts and ts[0].tc1 > 0 and ts[0].tc1 % 1000 == 0
    pings = s.client.of_type("PING")
    assert [(p.time_usec, p.seq, p.target_system, p.target_component) for p in pings] == [(42, 7, 255, 190)]
    text = "A" * 50 + "B" * 30
    from fcu.msg.commands import MavlinkLog
    from fcu.msg.topics import mavlink_log
    s.vehicle.bus.publish(mavlink_log, MavlinkLog(s.vehicle.now_us, text, 4))
    s.run(0.05)
    chunks = [m for m in s.client.of_type("STATUSTEXT") if m.id != 0]
    assert [(m.chunk_seq, m.severity) for m in chunks] == [(0, 4), (1, 4)] and chunks[0].id == chunks[1].id
    assert (4, text) in s.statustexts()


def _drain_fd(fd: int) -> int:
    n = 0
    while select.select([fd], [], [], 0)[0]:
        try:
            data = os.read(fd, 65536)
        except BlockingIOError:
            break
        if not data:
            break
        n += len(data)
    return n


def test_udp_tcp_and_pty_links_at_once():
    udp = open_link("udp://127.0.0.1:0", "onboard")
    tcp = open_link("tcp://127.0.0.1:0", "normal")
    pty = open_link("pty://", "normal")
    vehicle = SimulatedVehicle(LockstepClock(), links=[udp, tcp, pty])
    client = Client(udp.transport.local_address)
    sock = socket.create_connection(tcp.transport.local_address)
    sock.setblocking(False)
    fd = os.open(pty.transport.slave_path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
    try:
        gcs = mavlink2.MAVLink(None, 254, 190)
        gcs.robust_parsing = True
        client.send(client.mav.heartbeat_encode(18, 8, 0, 0, 0, 4))
        sock.sendall(gcs.heartbeat_encode(6, 8, 0, 0, 0, 4).pack(gcs))
        os.write(fd, gcs.heartbeat_encode(6, 8, 0, 0, 0, 4).pack(gcs))
        select.select([udp.transport], [], [], 1.0)
        tcp_msgs, pty_msgs = [], []
        for _ in range(30):
            vehicle.run_for(0.1)
            client.poll()
            try:
                tcp_msgs += gcs.parse_buffer(sock.recv(1 << 20)) or []
            except BlockingIOError:
                pass
            while select.select([fd], [], [], 0)[0]:
                pty_msgs += gcs.parse_buffer(os.read(fd, 65536)) or []
        for msgs in (client.inbox, tcp_msgs, pty_msgs):
            types = {m.get_type() for m in msgs}
            assert {"HEARTBEAT", "SYS_STATUS", "ATTITUDE"} <= types, types
            assert sum(m.get_type() == "HEARTBEAT" for m in msgs) >= 2
        assert any(m.get_type() == "AUTOPILOT_VERSION" for m in pty_msgs), "sent once on serial links"
        status = {}
        sub = vehicle.bus.subscribe(telemetry_status)
        client.send(client.mav.heartbeat_encode(18, 8, 0, 0, 0, 4))
        sock.sendall(gcs.heartbeat_encode(6, 8, 0, 0, 0, 4).pack(gcs))
        os.write(fd, gcs.heartbeat_encode(6, 8, 0, 0, 0, 4).pack(gcs))
        select.select([udp.transport], [], [], 1.0)
        vehicle.run_for(1.0)
        while (ts := sub.update()) is not None:
            status[ts.link_index] = ts
        assert not status[0].heartbeat_type_gcs and status[0].heartbeat_type_onboard_controller
        assert status[1].heartbeat_type_gcs and status[1].heartbeat_gcs_last_us >= 3_000_000
        assert status[1].remote_system_id == 254 and status[2].remote_type == 6
        assert status[2].type == 2 and status[0].mode == "onboard"
    finally:
        os.close(fd)
        sock.close()
        client.close()
        vehicle.close()


def test_57600_baud_link_is_never_overrun():
    """ONBOARD streams want ≈ 8 kB/s; on a 57600-baud line (5760 B/s, data rate baud/20 = 2880
    B/s) PX4's rate multiplier scales them down; a parameter list transfer is paced too."""
    radio = open_link("pty://?baud=57600", "onboard")
    vehicle = SimulatedVehicle(LockstepClock(), links=[radio])
    fd = os.open(radio.transport.slave_path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
    try:
        gcs = mavlink2.MAVLink(None, 255, 190)
        os.write(fd, gcs.heartbeat_encode(6, 8, 0, 0, 0, 4).pack(gcs))
        vehicle.run_for(2.0)
        _drain_fd(fd)
        os.write(fd, gcs.param_request_list_encode(1, 1).pack(gcs))
        total = 0
        for _ in range(100):
            vehicle.run_for(0.1)
            total += _drain_fd(fd)
        assert total / 10.0 < 5760, f"{total / 10.0:.0f} B/s on a 5760 B/s line"
        assert 0.05 <= radio.rate_mult < 0.5
        assert radio.params.index is None or radio.params.index > 10, "the param list still flows"
    finally:
        os.close(fd)
        vehicle.close()


def _fuzz_frames(rng: random.Random, n: int) -> list[bytes]:
    other = mavlink2.MAVLink(None, 42, 1)
    templates = [
        other.heartbeat_encode(6, 8, 0, 0, 0, 4).pack(other),
        other.set_position_target_local_ned_encode(0, 42, 1, 1, 3576, 9, 9, -9, *[0] * 8).pack(other),
        other.command_long_encode(42, 1, 400, 0, 0, 0, 0, 0, 0, 0, 0).pack(other),
        other.param_request_read_encode(42, 1, b"MPC_XY_P", -1).pack(other),
        other.attitude_encode(1, 0, 0, 0, 0, 0, 0).pack(other),
        other.command_long_encode(1, 1, 400, 0, 0, 0, 0, 0, 0, 0, 0).pack(other),  # disarm: corrupted only
    ]
    out = []
    for i in range(n):
        t = templates[rng.randrange(len(templates))]
        kind = i % 4
        if kind == 0:
            out.append(t[:rng.randrange(1, len(t))])  # truncated (CRC no longer matches)
        elif kind == 1:
            b = bytearray(t)
            b[rng.randrange(1, len(b))] ^= 1 << rng.randrange(8)
            out.append(bytes(b))  # corrupted
        elif kind == 2:
            out.append(bytes(rng.getrandbits(8) for _ in range(rng.randrange(1, 40))))
        else:
            out.append(t if t is not templates[-1] else t[:-1])
    return out


def test_fuzzed_link_keeps_heartbeat_and_state(scenario):
    s = scenario
    offboard_hover(s)
    frames = _fuzz_frames(random.Random(3), 100_000)
    hb0 = len(s.heartbeats())
    t0 = s.t
    for i in range(0, len(frames), 1000):
        s.send_bytes(b"".join(frames[i:i + 1000]))
        s.send(s.position_sp(0, 0, -3.0, yaw=0.0))
        s.run(0.05)
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 2.0)
    beats = len(s.heartbeats()) - hb0
    assert beats >= int(s.t - t0) - 1, f"{beats} heartbeats in {s.t - t0:.1f} s"
    assert s.status.nav_state == NavState.OFFBOARD and s.status.armed
    assert abs(s.pos.z + 3.0) < 0.3 and abs(s.pos.x) < 0.3 and abs(s.pos.y) < 0.3
    st = s.link.stats
    assert st.rx_bad_crc + st.rx_garbage + st.rx_parser_errors > 10_000


PX4_MODES = [(1, 0), (2, 0), (3, 0), (3, 1), (3, 2), (4, 1), (4, 2), (4, 3), (4, 4), (4, 5), (4, 6),
             (4, 8), (4, 9), (4, 10), (5, 0), (6, 0), (7, 0), (8, 0), (4, 99)]
"""Every PX4 main/sub mode (px4_custom_mode.h), one unknown main and one unknown sub mode."""


def test_set_mode_and_do_set_mode_convert_every_px4_mode_alike(scenario):
    """SET_MODE (custom_mode bits 16-23 main, 24-31 sub) reaches the commander as the same
    DO_SET_MODE(base, main, sub): same ACK, same nav_state, same HEARTBEAT custom_mode."""
    from fcu.mavlink.modes import custom_mode_of

    s = scenario
    mav = s.client.mav
    s.stream(lambda: pos_yaw(s, 0, 0, 0, 0.0), 0.5)

    def via_set_mode(main: int, sub: int) -> list[int]:
        before = len(s.client.of_type("COMMAND_ACK"))
        s.send(mav.set_mode_encode(1, 1, (main << 16) | (sub << 24)))
        s.run(0.05)
        return [a.result for a in s.client.of_type("COMMAND_ACK")[before:] if a.command == 176]

    def via_command(main: int, sub: int) -> list[int]:
        return [a.result for a in s.set_mode(main, sub)]

    table = {}
    for main, sub in PX4_MODES:
        results = []
        for path in (via_command, via_set_mode):
            assert [a.result for a in s.set_mode(4, 3)] == [0]  # from Hold each time
            s.run(0.1)
            acks = path(main, sub)
            s.stream(lambda: pos_yaw(s, 0, 0, 0, 0.0), 1.1)
            results.append((acks, s.status.nav_state, s.heartbeats()[-1].custom_mode))
        assert results[0] == results[1], (main, sub, results)
        acks, nav, custom = results[0]
        assert len(acks) == 1 and custom == custom_mode_of(nav), (main, sub, results[0])
        table[main, sub] = (acks[0], nav)
    assert table[6, 0] == (0, NavState.OFFBOARD)
    assert table[4, 5] == (0, NavState.AUTO_RTL) and table[4, 3] == (0, NavState.AUTO_LOITER)
    assert table[3, 0] == (0, NavState.POSCTL)


def test_seed_setpoint_combinations_fly(scenario):
    """Acceleration only, position + velocity feed-forward, position + velocity + acceleration:
    the type_masks of the seed (LOCAL_NED), each one moving the vehicle as asked."""
    s = scenario
    offboard_hover(s)
    mav = s.client.mav

    def local(mask: int, pos=(0.0, 0.0, 0.0), vel=(0.0, 0.0, 0.0), acc=(0.0, 0.0, 0.0)):
        return mav.set_position_target_local_ned_encode(0, 1, 1, 1, mask, *pos, *vel, *acc, 0.0, 0.0)

    s.stream(lambda: local(0b1100_0011_1111, acc=(1.0, 0.0, 0.0)), 2.0)  # acceleration only
    lp = s.vehicle.bus.latest(vehicle_local_position)
    assert lp.vx > 0.5 and lp.x > 0.5 and abs(lp.vy) < 0.3 and abs(lp.z + 3.0) < 0.5
    s.stream(lambda: local(0b1101_1100_0000, pos=(8.0, 2.0, -4.0), vel=(1.0, 0.0, 0.0)), 10.0)  # pos + vel ff
    assert abs(s.pos.y - 2.0) < 0.3 and abs(s.pos.z + 4.0) < 0.3 and s.pos.x > 7.0
    s.stream(lambda: local(0b1100_0000_0000, pos=(0.0, 0.0, -3.0)), 10.0)  # position + vel + acc (zero ff)
    assert abs(s.pos.x) < 0.3 and abs(s.pos.y) < 0.3 and abs(s.pos.z + 3.0) < 0.3


def test_onboard_link_streams_odometry_at_30_hz(scenario):
    s = scenario
    s.stream(lambda: s.position_sp(1.0, 0, -3.0, yaw=0.0), 0.5)
    s.set_mode(6)
    s.arm()
    s.stream(lambda: s.position_sp(1.0, 0, -3.0, yaw=0.0), 8.0)
    before = len(s.client.of_type("ODOMETRY"))
    s.stream(lambda: s.position_sp(1.0, 0, -3.0, yaw=0.0), 2.0)
    odo = s.client.of_type("ODOMETRY")[before:]
    assert 55 <= len(odo) <= 65
    o = odo[-1]
    assert (o.frame_id, o.child_frame_id, o.estimator_type) == (1, 1, 8)
    assert abs(o.x - s.pos.x) < 0.05 and abs(o.z - s.pos.z) < 0.05 and abs(o.x - 1.0) < 0.3
    assert abs(o.q[0]) > 0.99
