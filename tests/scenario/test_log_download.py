"""MAVLink log download as PX4's mavlink_log_handler (issue 10 §3), over UDP in lockstep:
LOG_REQUEST_LIST → LOG_ENTRY per log (oldest first, ids from 0), LOG_REQUEST_DATA → 90-byte
LOG_DATA ending with a short one (byte-identical file), a missing id answered with nothing, an
offset beyond the end with one empty LOG_DATA, LOG_ERASE deleting the logs (and nothing
outside log/), LOG_REQUEST_END stopping a transfer."""

from __future__ import annotations

import os
import random
import time

import pytest

from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario

LOGS = {"2026-12-18/09_00_05.ulg": 20_000, "2026-12-19/14_03_12.ulg": 4_567, "2026-12-19/14_30_00.ulg": 180}


@pytest.fixture
def run_dir(tmp_path):
    rng = random.Random(10)
    for name, size in LOGS.items():
        path = tmp_path / "log" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(bytes(rng.getrandbits(8) for _ in range(size)))
    return tmp_path


@pytest.fixture
def s(run_dir):
    scenario = Scenario(VehicleConfig(log_dir=run_dir))
    yield scenario
    scenario.close()


def entries(s: Scenario, start: int = 0, end: int = 0xFFFF) -> list:
    before = len(s.client.of_type("LOG_ENTRY"))
    s.send(s.client.mav.log_request_list_encode(1, 1, start, end))
    s.run(0.2)
    return s.client.of_type("LOG_ENTRY")[before:]


def download(s: Scenario, log_id: int, ofs: int = 0, count: int = 0xFFFFFFFF, seconds: float = 2.0) -> list:
    before = len(s.client.of_type("LOG_DATA"))
    s.send(s.client.mav.log_request_data_encode(1, 1, log_id, ofs, count))
    s.run(seconds)
    return s.client.of_type("LOG_DATA")[before:]


def joined(packets: list) -> bytes:
    out = bytearray()
    for p in packets:
        assert p.ofs == len(out)
        out += bytes(p.data[:p.count])
    return bytes(out)


def test_list_gives_every_log_oldest_first(s, run_dir):
    got = entries(s)
    sizes = list(LOGS.values())
    assert [(e.id, e.num_logs, e.last_log_num, e.size) for e in got] == [
        (i, 3, 2, sizes[i]) for i in range(3)]
    assert time.gmtime(got[1].time_utc)[:6] == (2026, 12, 19, 14, 3, 12)


def test_list_range_is_clamped_as_px4(s):
    assert [e.id for e in entries(s, 1, 1)] == [1]
    assert [e.id for e in entries(s, 2, 99)] == [2]
    assert [e.id for e in entries(s, 7, 9)] == [2]


def test_download_is_byte_identical_and_ends_with_a_short_packet(s, run_dir):
    entries(s)
    for i, name in enumerate(LOGS):
        packets = download(s, i)
        assert all(p.id == i for p in packets)
        assert all(p.count == 90 for p in packets[:-1])
        assert packets[-1].count < 90 or LOGS[name] % 90 == 0  # PX4 stops when all was sent
        assert joined(packets) == (run_dir / "log" / name).read_bytes()


def test_partial_requests_and_offsets(s, run_dir):
    entries(s)
    data = (run_dir / "log" / "2026-12-18/09_00_05.ulg").read_bytes()
    packets = download(s, 0, ofs=1000, count=200)
    assert [p.count for p in packets] == [90, 90, 20]
    assert b"".join(bytes(p.data[:p.count]) for p in packets) == data[1000:1200]


def test_offset_beyond_the_end_gets_one_empty_log_data(s):
    entries(s)
    packets = download(s, 2, ofs=180, count=90, seconds=0.2)
    assert [(p.ofs, p.count) for p in packets] == [(180, 0)]
    packets = download(s, 2, ofs=10**6, count=90, seconds=0.2)
    assert [(p.ofs, p.count) for p in packets] == [(10**6, 0)]


def test_a_missing_id_or_a_request_before_any_list_gets_no_answer(s):
    assert download(s, 0, seconds=0.3) == []  # no list yet: PX4 ignores it
    entries(s)
    assert download(s, 3, seconds=0.3) == []
    assert download(s, 0xFFFF, seconds=0.3) == []
    assert len(download(s, 2, seconds=0.3)) == 2  # 180 bytes; the handler still answers afterwards


def test_request_end_stops_a_transfer(s):
    entries(s)
    s.send(s.client.mav.log_request_data_encode(1, 1, 0, 0, 0xFFFFFFFF))
    s.send(s.client.mav.log_request_end_encode(1, 1))
    s.run(0.5)
    assert len(s.client.of_type("LOG_DATA")) < 20_000 // 90


def test_erase_deletes_every_log_and_nothing_else(s, run_dir, tmp_path_factory):
    outside = tmp_path_factory.mktemp("outside") / "keep.ulg"
    outside.write_bytes(b"precious")
    os.symlink(outside.parent, run_dir / "log" / "linked")
    (run_dir / "notes.txt").write_text("not a log")
    s.send(s.client.mav.log_erase_encode(1, 1))
    s.run(0.1)
    got = entries(s)
    assert [(e.id, e.num_logs, e.size) for e in got] == [(0, 0, 0)]
    assert outside.read_bytes() == b"precious"
    assert (run_dir / "notes.txt").exists()
    assert not any((run_dir / "log" / name).exists() for name in LOGS)


def test_no_log_directory_lists_no_logs(tmp_path):
    scenario = Scenario(VehicleConfig(log_dir=tmp_path))
    try:
        assert [(e.id, e.num_logs) for e in entries(scenario)] == [(0, 0)]
    finally:
        scenario.close()
