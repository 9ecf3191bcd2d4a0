"""Garbage in: random and corrupted bytes never raise, are counted, and the parser resyncs."""

from __future__ import annotations

import random

from mavlink_harness import make_params
from pymavlink.dialects.v20 import common as mavlink2

from fcu.bus import Bus
from fcu.mavlink import MavlinkEndpoint, MavlinkLink
from fcu.msg import topics


class NullTransport:
    description = "null"
    is_serial = False
    peer = None

    def __init__(self) -> None:
        from drivers.mavlink.base import TransportStats
        self.stats = TransportStats()
        self.sent: list[bytes] = []

    def read(self) -> bytes:
        return b""

    def write(self, data: bytes) -> None:
        self.sent.append(data)

    def close(self) -> None:
        pass

    def fileno(self) -> int:
        return -1


def make():
    bus = Bus()
    link = MavlinkLink(NullTransport(), "onboard")
    ep = MavlinkEndpoint(bus, make_params(), [link])
    peer = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
    return bus, link, ep, peer


def frame(peer: mavlink2.MAVLink, msg) -> bytes:
    buf = msg.pack(peer)
    peer.seq = (peer.seq + 1) & 0xFF
    return buf


def test_random_and_corrupted_bytes_never_raise():
    rng = random.Random(1234)
    bus, link, ep, peer = make()
    rx = ep.receiver
    good = [frame(peer, peer.heartbeat_encode(6, 8, 0, 0, 0, 3)),
            frame(peer, peer.set_position_target_local_ned_encode(0, 1, 1, 1, 3576, 1, 2, -3,
                                                                   0, 0, 0, 0, 0, 0, 0, 0)),
            frame(peer, peer.command_long_encode(1, 1, 512, 0, 148, 0, 0, 0, 0, 0, 0)),
            frame(peer, peer.param_set_encode(1, 1, b"MAV_TYPE", 1.0, 6))]
    fed = 0
    t = 0
    while fed < 100_000:
        kind = rng.random()
        if kind < 0.5:
            data = rng.randbytes(rng.randint(1, 600))
        else:
            data = bytearray(rng.choice(good))
            for _ in range(rng.randint(1, 3)):
                data[rng.randrange(len(data))] = rng.randrange(256)
            if rng.random() < 0.3:
                data = data[:rng.randrange(1, len(data))]
            data = bytes(data)
        rx.feed(link, data, t)
        fed += len(data)
        t += 2500
    s = link.stats
    assert s.rx_garbage > 100 and s.rx_bad_crc > 100
    assert s.rx_handler_errors == 0
    link.last_heartbeat_us = None
    rx.feed(link, bytes(300) + good[0], 10**9)  # flush any partial frame, then a valid heartbeat
    rx.feed(link, good[0], 10**9 + 1)
    assert link.last_heartbeat_us is not None
    ep.streamer.update(10**9)  # the loop still runs


def test_truncated_and_unknown_messages_are_counted():
    bus, link, ep, peer = make()
    hb = frame(peer, peer.heartbeat_encode(6, 8, 0, 0, 0, 3))
    bad_crc = bytearray(hb)
    bad_crc[-1] ^= 0xFF
    unknown = bytearray(hb)
    unknown[7] = 0xEE  # message id 238 is not in the dialect
    ep.receiver.feed(link, bytes(bad_crc) + bytes(unknown) + hb, 0)
    assert (link.stats.rx_bad_crc, link.stats.rx_unknown) == (1, 1)
    assert link.stats.rx_messages == 1 and link.last_heartbeat_us == 0
    sub = bus.subscribe(topics.vehicle_command)
    assert sub.update() is None
