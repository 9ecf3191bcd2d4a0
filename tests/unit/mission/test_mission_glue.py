"""The MAVLink glue: real frames through MavlinkReceiver on two in-memory links; robustness."""

from __future__ import annotations

import random

from pymavlink.dialects.v20 import common as mavlink2

from fcu.bus import Bus
from fcu.mavlink.link import MavlinkLink
from fcu.mavlink.mission_protocol import MavlinkMissionProtocol
from fcu.mavlink.params import PARAMS
from fcu.mavlink.receiver import MavlinkReceiver
from fcu.msg.topics import mavlink_log, mission
from fcu.params import Parameters


class MemoryTransport:
    description = "memory"
    is_serial = False

    def __init__(self) -> None:
        self.sent = bytearray()

    def peer(self) -> str | None:
        return None

    def read(self) -> bytes:
        return b""

    def write(self, data: bytes) -> None:
        self.sent += data

    def close(self) -> None:
        pass


class Side:
    """A GCS on one link: packs frames for the receiver and parses what the vehicle sent."""

    def __init__(self, link: MavlinkLink, sysid: int = 255, compid: int = 190) -> None:
        self.link = link
        self.mav = mavlink2.MAVLink(None, srcSystem=sysid, srcComponent=compid)
        self.rx = mavlink2.MAVLink(None)
        self.rx.robust_parsing = True

    def frame(self, msg) -> bytes:
        buf = msg.pack(self.mav)
        self.mav.seq = (self.mav.seq + 1) & 0xFF
        return buf

    def received(self) -> list:
        t = self.link.transport
        data, t.sent = bytes(t.sent), bytearray()
        return [m for m in (self.rx.parse_buffer(data) or []) if m.get_type() != "BAD_DATA"]


def setup():
    bus = Bus()
    params = Parameters(PARAMS)
    links = [MavlinkLink(MemoryTransport(), "onboard"), MavlinkLink(MemoryTransport(), "normal")]
    rx = MavlinkReceiver(bus, params, links)
    proto = MavlinkMissionProtocol(rx)
    return bus, rx, proto, [Side(links[0]), Side(links[1], 254, 1)]


def test_answers_go_to_the_requesting_link_and_uploads_are_exclusive():
    bus, rx, proto, (a, b) = setup()
    rx.feed(a.link, a.frame(a.mav.mission_count_encode(1, 1, 2, 0)), 1000)
    (req,) = a.received()
    assert req.get_type() == "MISSION_REQUEST" and req.seq == 0 and req.target_system == 255
    assert b.received() == []
    rx.feed(b.link, b.frame(b.mav.mission_count_encode(1, 1, 2, 0)), 2000)
    (ack,) = b.received()
    assert ack.get_type() == "MISSION_ACK" and ack.type == 1 and ack.target_system == 254
    for seq in range(2):
        item = a.mav.mission_item_int_encode(1, 1, seq, 6, 16, 0, 1, 0, 0, 0, 0, 473977420 + seq, 85455940,
                                             5.0, 0)
        rx.feed(a.link, a.frame(item), 3000 + seq)
    out = a.received()
    assert [m.get_type() for m in out] == ["MISSION_REQUEST_INT", "MISSION_ACK"] and out[-1].type == 0
    m = bus.latest(mission)
    assert m.count == 2 and m.mission_id == proto.store.crc32(0) != 0
    rx.feed(b.link, b.frame(b.mav.mission_request_list_encode(1, 1, 0)), 4000)
    (count,) = b.received()
    assert count.get_type() == "MISSION_COUNT" and count.count == 2


def test_mission_current_on_every_link_and_texts_on_the_bus():
    bus, rx, proto, (a, b) = setup()
    logs = bus.subscribe(mavlink_log)
    proto.update(0)
    for side in (a, b):
        (cur,) = side.received()
        assert cur.get_type() == "MISSION_CURRENT" and cur.total == 0xFFFF
    rx.feed(a.link, a.frame(a.mav.mission_count_encode(1, 1, 1, 0)), 10)
    a.received()
    proto.update(6_000_000)
    proto.update(6_100_000)
    texts = []
    while (log := logs.update()) is not None:
        texts.append((log.text, log.severity))
    assert ("Operation timeout", 2) in texts


def test_random_mission_traffic_never_raises():
    rng = random.Random(7)
    bus, rx, proto, (a, _b) = setup()
    mav = a.mav
    makers = [
        lambda: mav.mission_count_encode(rng.choice([1, 2]), rng.choice([0, 1, 190, 5]),
                                         rng.randrange(0, 70000) % 65536, rng.choice([0, 1, 2, 3, 255])),
        lambda: mav.mission_item_int_encode(1, rng.choice([0, 1]), rng.randrange(0, 8), rng.randrange(0, 20),
                                            rng.choice([16, 21, 22, 177, 201, 5001, 5003, 5100, 9999, 20]),
                                            rng.randrange(0, 3), rng.randrange(0, 3),
                                            *(rng.choice([0.0, 1.0, -7.5, 1e30, float("nan"), 3.0])
                                              for _ in range(4)),
                                            rng.randrange(-2**31, 2**31), rng.randrange(-2**31, 2**31),
                                            rng.choice([0.0, float("inf"), -1e9]), rng.choice([0, 1, 2, 9])),
        lambda: mav.mission_item_encode(1, 1, rng.randrange(0, 8), rng.randrange(0, 20), 16, 0, 1, 0.0, 0.0,
                                        0.0, float("nan"), rng.uniform(-1e9, 1e9), float("nan"), 1.0, 0),
        lambda: mav.mission_request_int_encode(1, 1, rng.randrange(0, 10), rng.choice([0, 1, 2, 7])),
        lambda: mav.mission_request_encode(1, 1, rng.randrange(0, 10), 0),
        lambda: mav.mission_request_list_encode(1, 1, rng.choice([0, 1, 2, 9])),
        lambda: mav.mission_ack_encode(1, 1, rng.randrange(0, 16), rng.choice([0, 1, 2])),
        lambda: mav.mission_clear_all_encode(1, 1, rng.choice([0, 1, 2, 255, 4])),
        lambda: mav.mission_set_current_encode(1, 1, rng.randrange(0, 10)),
    ]
    t = 0
    for _ in range(3000):
        t += rng.randrange(0, 400_000)
        rx.feed(a.link, a.frame(rng.choice(makers)()), t)
        if rng.random() < 0.2:
            proto.update(t)
        a.received()
    assert a.link.stats.rx_handler_errors == 0
    for mtype in (0, 1, 2):
        assert proto.store.count(mtype) <= proto.store.max_count(mtype)


def test_mission_file_keeps_plans_across_restart(tmp_path):
    path = tmp_path / "dataman.json"
    bus = Bus()
    params = Parameters(PARAMS)
    link = MavlinkLink(MemoryTransport(), "onboard")
    rx = MavlinkReceiver(bus, params, [link])
    MavlinkMissionProtocol(rx, mission_file=path)
    gcs = Side(link)
    rx.feed(link, gcs.frame(gcs.mav.mission_count_encode(1, 1, 1, 0)), 1000)
    item = gcs.mav.mission_item_int_encode(1, 1, 0, 6, 16, 0, 1, 0, 0, 0, 0, 473977420, 85455940, 5.0, 0)
    rx.feed(link, gcs.frame(item), 2000)
    assert path.exists()
    rx2 = MavlinkReceiver(Bus(), params, [MavlinkLink(MemoryTransport(), "onboard")])
    assert MavlinkMissionProtocol(rx2, mission_file=path).store.count(0) == 1
    path.write_text("{broken")
    rx3 = MavlinkReceiver(Bus(), params, [MavlinkLink(MemoryTransport(), "onboard")])
    assert MavlinkMissionProtocol(rx3, mission_file=path).store.count(0) == 0


def test_ack_count_and_current_carry_px4_crc_in_extension_fields():
    import struct

    bus, rx, proto, (a, _b) = setup()
    rx.feed(a.link, a.frame(a.mav.mission_count_encode(1, 1, 1, 0)), 1000)
    a.received()
    item = a.mav.mission_item_int_encode(1, 1, 0, 6, 16, 1, 1, 0, 0, 0, 0, 473977420, 85455940, 5.0, 0)
    rx.feed(a.link, a.frame(item), 2000)
    (ack,) = a.received()
    crc = proto.store.crc32(0)
    buf = bytes(ack.get_msgbuf())
    payload = buf[10:10 + buf[1]] + bytes(9)
    assert struct.unpack_from("<BBBBI", payload) == (255, 190, 0, 0, crc) and crc != 0
    rx.feed(a.link, a.frame(a.mav.mission_request_list_encode(1, 1, 0)), 3000)
    (count,) = a.received()
    buf = bytes(count.get_msgbuf())
    assert struct.unpack_from("<HBBBI", buf[10:10 + buf[1]] + bytes(9)) == (1, 255, 190, 0, crc)
    proto.update(4000)
    (cur,) = [m for m in a.received() if m.get_type() == "MISSION_CURRENT"]
    buf = bytes(cur.get_msgbuf())
    assert struct.unpack_from("<HHBBIII", buf[10:10 + buf[1]] + bytes(20)) == (0, 1, 2, 2, crc, 0, 0)
