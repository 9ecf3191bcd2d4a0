"""Per-link features: REQUEST_MESSAGE / SET_MESSAGE_INTERVAL for every stream, PX4's rate
multiplier, the serial byte budget, batching, telemetry_status, STATUSTEXT chunking."""

from __future__ import annotations

import pytest
from mavlink_harness import Harness, make_params, publish_everything

from drivers.mavlink.base import TransportStats
from fcu.bus import Bus
from fcu.mavlink import MavlinkEndpoint, MavlinkLink
from fcu.mavlink.link import RATE_MULT_MIN
from fcu.mavlink.streams import STREAMS
from fcu.mavlink.wire import EXTRA_SPECS
from fcu.msg import topics
from fcu.msg.commands import MavlinkLog

ACCEPTED, DENIED = 0, 2
STREAM_IDS = sorted((s.name, s.msg_id) for s in STREAMS.values()
                    if s.name not in EXTRA_SPECS and s.name != "GPS2_RAW")
"""Streams pymavlink's common dialect decodes (ESC_INFO/ESC_STATUS: tests/scenario/test_outputs.py);
GPS2_RAW has no data with one GPS receiver (test_gps2_raw_is_never_sent_with_one_receiver)."""


class Sink:
    """A transport that records every write (optionally with a baud rate)."""

    description = "sink"
    peer = None

    def __init__(self, is_serial: bool = False, baud: int | None = None, max_write: int | None = None):
        self.is_serial = is_serial
        self.baud = baud
        self.max_write = max_write
        self.stats = TransportStats()
        self.writes: list[bytes] = []

    def read(self) -> bytes:
        return b""

    def write(self, data: bytes) -> None:
        self.writes.append(data)

    def close(self) -> None:
        pass

    def fileno(self) -> int:
        return -1


@pytest.fixture
def hf():
    h = Harness(("normal",))
    publish_everything(h.bus, h.now_us)
    yield h
    h.close()


@pytest.mark.parametrize("name,msg_id", STREAM_IDS)
def test_request_message_for_every_stream(hf, name, msg_id):
    hf.peer.inbox.clear()
    hf.command_long(512, msg_id)
    assert [a.result for a in hf.acks() if a.command == 512] == [ACCEPTED]
    assert hf.peer.of_type(name), name


def test_gps2_raw_is_never_sent_with_one_receiver(hf):
    hf.command_long(512, 124)  # GPS2_RAW: PX4 sends it from sensor_gps instance 1 only
    assert [a.result for a in hf.acks() if a.command == 512] == [DENIED]
    hf.tick(400)
    assert not hf.peer.of_type("GPS2_RAW")


@pytest.mark.parametrize("name,msg_id", STREAM_IDS)
def test_set_message_interval_for_every_stream(hf, name, msg_id):
    hf.command_long(511, msg_id, 50_000)  # 20 Hz
    assert [a.result for a in hf.acks() if a.command == 511] == [ACCEPTED]
    hf.command_long(510, msg_id)
    assert hf.peer.of_type("MESSAGE_INTERVAL")[-1].interval_us == 50_000
    hf.peer.inbox.clear()
    for _ in range(400):  # 1 s, data fresh every tick
        publish_everything(hf.bus, hf.now_us)
        hf.tick()
    n = len(hf.peer.poll(0.05) and hf.peer.of_type(name))
    assert 19 <= n <= 21, (name, n)
    hf.command_long(511, msg_id, -1)
    hf.peer.inbox.clear()
    for _ in range(400):
        publish_everything(hf.bus, hf.now_us)
        hf.tick()
    hf.peer.poll(0.05)
    assert not hf.peer.of_type(name)


def test_rate_multiplier_scales_to_the_data_rate():
    link = MavlinkLink(Sink(True, baud=57600), "onboard")
    assert link.datarate_bps == 57600 / 20 and link.line_rate_bps == 5760
    wanted = sum(s.size_avg * s.rate_hz for s in link.timed_slots)
    assert wanted > 2880 and link.rate_mult == pytest.approx((2880 - 21) / wanted)
    att = link.slots["ATTITUDE"]
    assert att.base_interval_us == 10_000 and att.interval_us == round(10_000 / link.rate_mult)
    assert link.stream_interval_us("ATTITUDE") == 10_000  # MESSAGE_INTERVAL reports the configured one
    radio = MavlinkLink(Sink(True, baud=57600), "radio")
    assert radio.datarate_bps == 1200 and radio.rate_mult < 1.0
    tiny = MavlinkLink(Sink(True, baud=57600), "onboard", datarate_bps=10)
    assert tiny.rate_mult == RATE_MULT_MIN
    net = MavlinkLink(Sink(), "onboard")
    assert net.datarate_bps is None and net.rate_mult == 1.0


def test_serial_budget_drops_what_the_wire_cannot_carry():
    sink = Sink(True, baud=9600)  # 960 B/s
    link = MavlinkLink(sink, "onboard", datarate_bps=100_000)  # streams not scaled: overrun
    bus = Bus()
    ep = MavlinkEndpoint(bus, make_params(), [link])
    now = 0
    for _ in range(4000):  # 10 s
        publish_everything(bus, now)
        ep.receiver.update(now)
        ep.streamer.update(now)
        now += 2500
    sent = sum(map(len, sink.writes))
    assert sent <= 960 * 10 + 1500 and sent > 960 * 9
    assert link.stats.tx_overruns > 0


def test_frames_batched_per_tick_and_split_at_max_write():
    sink = Sink(max_write=300)
    link = MavlinkLink(sink, "onboard")
    bus = Bus()
    ep = MavlinkEndpoint(bus, make_params(), [link])
    publish_everything(bus, 0)
    ep.streamer.update(0)
    assert len(sink.writes) >= 2 and all(len(w) <= 300 for w in sink.writes)
    from pymavlink.dialects.v20 import common as mavlink2
    mav = mavlink2.MAVLink(None)
    msgs = mav.parse_buffer(b"".join(sink.writes))
    assert len(msgs) == link.stats.tx_messages and {"HEARTBEAT", "ATTITUDE"} <= {m.get_type() for m in msgs}
    seqs = [m.get_seq() for m in msgs]
    assert seqs == list(range(len(seqs)))


def test_telemetry_status_gcs_heartbeat_timeout():
    h = Harness(("normal",))
    try:
        sub = h.bus.subscribe(topics.telemetry_status)
        h.tick(400)
        st = [m for m in iter(sub.update, None)]
        assert st and st[-1].heartbeat_type_gcs and st[-1].remote_system_id == 255
        first = st[-1].heartbeat_gcs_last_us
        h.tick(400 * 3)  # 3 s without heartbeats: > 2.5 s
        st = [m for m in iter(sub.update, None)]
        assert not st[-1].heartbeat_type_gcs and st[-1].heartbeat_gcs_last_us == first
        h.send(h.peer.mav.heartbeat_encode(6, 8, 0, 0, 0, 4))
        st = [m for m in iter(sub.update, None)]
        assert st and st[-1].heartbeat_type_gcs, "published at once when the GCS comes back"
    finally:
        h.close()


@pytest.mark.parametrize("length,chunks", [(50, 1), (51, 2), (100, 3), (130, 3)])
def test_statustext_chunking(length, chunks):
    h = Harness(("onboard",))
    try:
        text = "".join(chr(65 + i % 26) for i in range(length))
        h.bus.publish(topics.mavlink_log, MavlinkLog(h.now_us, text, 3))
        h.tick()
        msgs = h.peer.poll(0.05) and h.peer.of_type("STATUSTEXT")
        assert len(msgs) == chunks and all(m.severity == 3 for m in msgs)
        if chunks == 1:
            assert msgs[0].id == 0 and msgs[0].text == text
        else:
            assert len({m.id for m in msgs}) == 1 and msgs[0].id > 0
            assert [m.chunk_seq for m in msgs] == list(range(chunks))
            assert "".join(m.text for m in msgs) == text
    finally:
        h.close()


def test_open_link_takes_the_rate_option():
    from fcu.mavlink import open_link

    link = open_link("pty://?baud=57600&rate=1000", "onboard")
    try:
        assert link.datarate_bps == 1000 and link.line_rate_bps == 5760 and link.rate_mult < 0.1
    finally:
        link.close()
    with pytest.raises(ValueError, match="rate must be"):
        open_link("pty://?rate=fast")
    with pytest.raises(ValueError, match="unknown stream profile"):
        open_link("pty://", "turbo")
