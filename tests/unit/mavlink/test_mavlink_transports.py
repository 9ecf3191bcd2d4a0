"""Byte transports chosen by URL: UDP (SITL style, udpin, udpout), TCP server, serial on a pty."""

from __future__ import annotations

import os
import select
import socket

import pytest
from mavlink_harness import make_params
from pymavlink.dialects.v20 import common as mavlink2

from drivers.mavlink import TRANSPORTS, open_transport
from drivers.mavlink.pty import PtyTransport
from drivers.mavlink.serial_port import SerialTransport
from drivers.mavlink.udp import UdpTransport
from drivers.url import BadDriverOption, UnknownScheme
from fcu.bus import Bus
from fcu.mavlink import MavlinkEndpoint, open_link
from fcu.mavlink.endpoint import EndpointConfig


def wait(fd_owner, timeout: float = 0.5) -> None:
    select.select([fd_owner], [], [], timeout)


def udp_peer() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    s.settimeout(0.5)
    return s


def test_registry_errors():
    with pytest.raises(UnknownScheme):
        open_transport("carrier-pigeon://coop")
    with pytest.raises(BadDriverOption):
        open_transport("udp://127.0.0.1:0?colour=red")
    with pytest.raises(BadDriverOption):
        open_transport("udp://127.0.0.1:notaport")
    with pytest.raises(ValueError):
        open_link("udp://127.0.0.1:0", "chatty")
    assert set(TRANSPORTS) >= {"udp", "udpin", "udpout", "tcp", "tcpin", "serial", "pty"}


def test_udp_sitl_link_sends_to_default_then_follows_sender():
    default = udp_peer()
    other = udp_peer()
    t = open_transport(f"udp://127.0.0.1:0?remote=127.0.0.1:{default.getsockname()[1]}")
    try:
        assert isinstance(t, UdpTransport)
        t.write(b"hello")
        assert default.recvfrom(100)[0] == b"hello"
        other.sendto(b"ping", t.local_address)
        wait(t)
        assert t.read() == b"ping"
        t.write(b"pong")
        assert other.recvfrom(100) == (b"pong", t.local_address)  # answered from the socket it reads
        assert t.peer == f"127.0.0.1:{other.getsockname()[1]}"
    finally:
        t.close()
        default.close()
        other.close()


def test_udpin_drops_until_someone_talks_and_udpout_sends():
    t = open_transport("udpin://127.0.0.1:0")
    peer = udp_peer()
    try:
        t.write(b"lost")
        assert t.stats.tx_dropped == 4 and t.peer is None
        peer.sendto(b"hi", t.local_address)
        wait(t)
        assert t.read() == b"hi"
        t.write(b"back")
        assert peer.recvfrom(100)[0] == b"back"
        out = open_transport(f"udpout://127.0.0.1:{peer.getsockname()[1]}")
        out.write(b"x")
        data, addr = peer.recvfrom(100)
        peer.sendto(b"y", addr)
        wait(out)
        assert data == b"x" and out.read() == b"y"
        out.close()
    finally:
        t.close()
        peer.close()


def test_tcp_server_one_client():
    t = open_transport("tcp://127.0.0.1:0")
    try:
        t.write(b"nobody")
        assert t.stats.tx_dropped == 6
        c = socket.create_connection(t.local_address, timeout=0.5)
        wait(t)
        t.read()
        c.sendall(b"abc")
        wait(t)
        assert t.read() == b"abc"
        t.write(b"def")
        assert c.recv(10) == b"def"
        c.close()
        for _ in range(5):
            wait(t, 0.1)
            t.read()
        assert t.peer is None
    finally:
        t.close()


def test_serial_missing_device_never_raises():
    t = open_transport("serial:///dev/does-not-exist-fcu?baud=57600")
    assert isinstance(t, SerialTransport) and not t.is_open and t.stats.errors == 1
    assert t.read() == b""
    t.write(b"abc")
    assert t.stats.tx_dropped == 3
    t.close()
    with pytest.raises(BadDriverOption):
        open_transport("serial:///dev/ttyS0?baud=fast")


def test_serial_on_pty_heartbeat_both_ways():
    master = PtyTransport()
    link = open_link(f"serial://{master.slave_path}?baud=921600", "onboard")
    bus = Bus()
    ep = MavlinkEndpoint(bus, make_params(), [link])
    gcs = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
    try:
        assert link.transport.is_serial
        ep.streamer.update(0)
        wait(master)
        got = gcs.parse_buffer(master.read()) or []
        hb = [m for m in got if m.get_type() == "HEARTBEAT"]
        assert hb and hb[0].autopilot == 12 and hb[0].get_srcSystem() == 1
        assert [m.get_type() for m in got][0] == "AUTOPILOT_VERSION"  # once at start on serial
        master.write(gcs.heartbeat_encode(6, 8, 0, 0, 0, 3).pack(gcs))
        wait(link.transport)
        ep.receiver.update(2500)
        assert link.last_heartbeat_us == 2500 and link.peer_system == 255
    finally:
        ep.close()
        master.close()


def test_serial_port_vanishing_is_survived():
    master = PtyTransport()
    t = SerialTransport(master.slave_path, 115200)
    assert t.is_open
    t._port.close()  # the device goes away under us
    assert t.read() == b"" and t.stats.errors >= 1
    t.write(b"x")
    assert not t.is_open
    t._next_open_s = 0.0  # let the periodic reopen happen now
    t.read()
    assert t.is_open and t.stats.reopens == 2
    t.close()
    master.close()


def test_sitl_layout_config():
    cfg = EndpointConfig.sitl()
    gcs, api = cfg.links
    assert gcs.url == "udp://0.0.0.0:18570?remote=127.0.0.1:14550" and gcs.profile == "normal"
    assert gcs.rate_overrides_hz["ATTITUDE"] == 50.0 and gcs.rate_overrides_hz["SERVO_OUTPUT_RAW"] == 50.0
    assert api.url == "udp://0.0.0.0:14580?remote=127.0.0.1:14540" and api.profile == "onboard"


def test_pty_transport_url():
    t = open_transport("pty://")
    try:
        assert os.path.exists(t.peer)
    finally:
        t.close()
