"""PX4's mission protocol state machine: upload, download, clear, ACK codes, retries, timeouts."""

from __future__ import annotations

import math

import pytest

from fcu.mission.items import (
    FRAME_GLOBAL_INT,
    FRAME_GLOBAL_RELATIVE_ALT,
    FRAME_GLOBAL_RELATIVE_ALT_INT,
    FRAME_MISSION,
    MAV_MISSION_ACCEPTED,
    MAV_MISSION_ERROR,
    MAV_MISSION_INVALID_PARAM1,
    MAV_MISSION_NO_SPACE,
    MAV_MISSION_OPERATION_CANCELLED,
    MAV_MISSION_UNSUPPORTED,
    MAV_MISSION_UNSUPPORTED_FRAME,
    MISSION_TYPE_ALL,
    MISSION_TYPE_FENCE,
    MISSION_TYPE_MISSION,
    MISSION_TYPE_RALLY,
    WireItem,
)
from fcu.mission.protocol import (
    AckOut,
    CountOut,
    CurrentOut,
    ItemOut,
    MissionManager,
    RequestOut,
    WpmState,
)
from fcu.mission.store import MissionStore

GCS = (255, 190)
OTHER = (254, 1)
LAT, LON = 473977420, 85455940


def wp(seq: int, dlat: int = 0, alt: float = 10.0, cmd: int = 16, frame: int = FRAME_GLOBAL_RELATIVE_ALT_INT,
       mission_type: int = MISSION_TYPE_MISSION, is_int: bool = True, **kw) -> WireItem:
    return WireItem(seq, frame, cmd, x=LAT + dlat, y=LON + dlat, z=alt, mission_type=mission_type,
                    is_int=is_int, **kw)


def mission(n: int = 5) -> list[WireItem]:
    items = [wp(0, cmd=22, alt=5.0)]
    items += [wp(i, dlat=100 * i, param1=1.0, param2=0.5) for i in range(1, n - 1)]
    items.append(wp(n - 1, cmd=21, alt=0.0))
    return items


@pytest.fixture
def store() -> MissionStore:
    return MissionStore()


@pytest.fixture
def mgr(store) -> MissionManager:
    return MissionManager(store)


def outs(m: MissionManager) -> list:
    return m.take_outbox()


def upload(m: MissionManager, items: list[WireItem], now_us: int = 1_000_000,
           mission_type: int = MISSION_TYPE_MISSION, src=GCS) -> list:
    """Run a whole upload, answering every request with the requested item; returns everything
    the vehicle sent."""
    sent = []
    m.on_mission_count(src, 1, 1, len(items), mission_type, now_us)
    while True:
        out = outs(m)
        sent += out
        reqs = [o for o in out if isinstance(o, RequestOut)]
        if not reqs:
            return sent
        now_us += 10_000
        m.on_mission_item(src, 1, 1, items[reqs[-1].seq], now_us)


def download(m: MissionManager, mission_type: int = MISSION_TYPE_MISSION, now_us: int = 2_000_000,
             is_int: bool = True) -> list[WireItem]:
    m.on_mission_request_list(GCS, 1, 1, mission_type, now_us)
    (count,) = outs(m)
    assert isinstance(count, CountOut) and count.mission_type == mission_type
    got = []
    for seq in range(count.count):
        m.on_mission_request(GCS, 1, 1, seq, mission_type, is_int, now_us)
        (item,) = outs(m)
        assert isinstance(item, ItemOut) and item.item.seq == seq
        got.append(item.item)
    m.on_mission_ack(GCS, 1, 1, MAV_MISSION_ACCEPTED, mission_type, now_us)
    assert m.state == WpmState.IDLE
    return got


def test_upload_requests_every_item_then_acks_accepted(mgr, store):
    sent = upload(mgr, mission(5))
    reqs = [o for o in sent if isinstance(o, RequestOut)]
    assert [r.seq for r in reqs] == [0, 1, 2, 3, 4]
    assert reqs[0].is_int is False, "PX4 starts a link in float mode (MISSION_REQUEST)"
    assert all(r.is_int for r in reqs[1:]), "switches to MISSION_REQUEST_INT after a MISSION_ITEM_INT"
    assert all((r.target_system, r.target_component) == GCS for r in reqs)
    ack = sent[-1]
    assert isinstance(ack, AckOut) and ack.type == MAV_MISSION_ACCEPTED and ack.mission_type == 0
    assert ack.opaque_id == store.crc32(MISSION_TYPE_MISSION) != 0
    assert store.count(MISSION_TYPE_MISSION) == 5 and not store.transfer_in_progress
    assert store.land_index == 4 and store.land_start_index == 4


def test_download_returns_what_was_uploaded(mgr):
    items = mission(5)
    upload(mgr, items)
    got = download(mgr)
    for a, b in zip(items, got, strict=True):
        assert (b.frame, b.command, b.x, b.y, b.z, b.param1, b.param2) == (a.frame, a.command, a.x, a.y, a.z,
                                                                         a.param1, a.param2)
    assert [g.current for g in got] == [1, 0, 0, 0, 0]


def test_download_in_float_mode_uses_mission_item_and_float_frames(mgr):
    upload(mgr, mission(3))
    got = download(mgr, is_int=False)
    assert all(not g.is_int for g in got)
    assert got[1].frame == FRAME_GLOBAL_RELATIVE_ALT
    assert got[1].x == pytest.approx((LAT + 100) * 1e-7, abs=1e-5)


def test_px4_conversions_on_the_round_trip(mgr):
    items = [wp(0, param3=7.0, param4=-90.0), wp(1, cmd=22, param1=15.0, param4=float("nan")),
             WireItem(2, FRAME_MISSION, 178, param1=1.0, param2=5.0, param3=-1.0, is_int=True)]
    upload(mgr, items)
    got = download(mgr)
    assert got[0].param3 == 0.0, "waypoint param3 is not stored by PX4"
    assert got[0].param4 == pytest.approx(270.0, abs=1e-3), "yaw wraps to [0, 360)"
    assert got[1].param1 == 0.0 and math.isnan(got[1].param4)
    g = got[2]
    assert (g.frame, g.command, g.param1, g.param2, g.param3) == (2, 178, 1.0, 5.0, -1.0)


def test_wrong_sequence_item_is_ignored_and_request_retried_then_timeout(mgr, store):
    mgr.on_mission_count(GCS, 1, 1, 3, 0, 1_000_000)
    assert [o.seq for o in outs(mgr)] == [0]
    mgr.on_mission_item(GCS, 1, 1, wp(2), 1_010_000)
    assert outs(mgr) == []
    mgr.update(1_010_000 + 240_000, send_current=False)
    assert outs(mgr) == []
    mgr.update(1_010_000 + 260_000, send_current=False)
    (retry,) = outs(mgr)
    assert isinstance(retry, RequestOut) and retry.seq == 0
    t = 1_300_000
    while t < 1_010_000 + 5_000_000:
        mgr.update(t, send_current=False)
        t += 20_000
    assert mgr.state == WpmState.GETLIST
    mgr.update(1_010_000 + 5_000_001 + 20_000, send_current=False)
    mgr.update(1_010_000 + 5_000_001 + 40_000, send_current=False)
    assert ("Operation timeout", 2) in mgr.take_texts()
    assert mgr.state == WpmState.IDLE and not store.transfer_in_progress
    assert store.count(0) == 0


def test_download_unexpected_request_gets_error(mgr):
    upload(mgr, mission(3))
    mgr.on_mission_request_list(GCS, 1, 1, 0, 2_000_000)
    outs(mgr)
    mgr.on_mission_request(GCS, 1, 1, 2, 0, True, 2_000_000)
    (ack,) = outs(mgr)
    assert isinstance(ack, AckOut) and ack.type == MAV_MISSION_ERROR
    assert ("WPM: REJ. CMD: Req. WP was unexpected", 2) in mgr.take_texts()
    assert mgr.state == WpmState.IDLE


def test_repeated_request_is_answered_again(mgr):
    upload(mgr, mission(3))
    mgr.on_mission_request_list(GCS, 1, 1, 0, 2_000_000)
    outs(mgr)
    mgr.on_mission_request(GCS, 1, 1, 0, 0, True, 2_000_000)
    mgr.on_mission_request(GCS, 1, 1, 0, 0, True, 2_000_000)
    assert [o.item.seq for o in outs(mgr)] == [0, 0]


def test_count_zero_clears(mgr, store):
    upload(mgr, mission(3))
    mgr.on_mission_count(GCS, 1, 1, 0, 0, 3_000_000)
    (ack,) = outs(mgr)
    assert ack.type == MAV_MISSION_ACCEPTED and store.count(0) == 0 and store.crc32(0) == 0


@pytest.mark.parametrize(("count", "mission_type", "result"), [
    (10001, MISSION_TYPE_MISSION, MAV_MISSION_NO_SPACE),
    (65, MISSION_TYPE_FENCE, MAV_MISSION_NO_SPACE),
    (33, MISSION_TYPE_RALLY, MAV_MISSION_NO_SPACE),
    (3, 7, MAV_MISSION_NO_SPACE),
    (0, 7, MAV_MISSION_ACCEPTED),
])
def test_count_limits_and_unknown_types(mgr, store, count, mission_type, result):
    mgr.on_mission_count(GCS, 1, 1, count, mission_type, 1_000_000)
    (ack,) = outs(mgr)
    assert isinstance(ack, AckOut) and ack.type == result and ack.mission_type == mission_type
    assert mgr.state == WpmState.IDLE and not store.transfer_in_progress


@pytest.mark.parametrize(("item", "result"), [
    (wp(0, frame=1), MAV_MISSION_UNSUPPORTED_FRAME),
    (wp(0, frame=FRAME_GLOBAL_INT, is_int=False), MAV_MISSION_UNSUPPORTED_FRAME),
    (wp(0, frame=11), MAV_MISSION_UNSUPPORTED_FRAME),
    (wp(0, cmd=9999), MAV_MISSION_UNSUPPORTED),
    (WireItem(0, FRAME_MISSION, 531), MAV_MISSION_UNSUPPORTED),
    (wp(0, cmd=201, param1=4.0), MAV_MISSION_INVALID_PARAM1),
    (wp(0, cmd=5001, param1=4.0), MAV_MISSION_ERROR),
    (wp(0, cmd=5100), MAV_MISSION_ERROR),
    (wp(0, mission_type=MISSION_TYPE_RALLY), MAV_MISSION_ERROR),
])
def test_invalid_items_end_the_upload_with_px4_codes(mgr, store, item, result):
    mgr.on_mission_count(GCS, 1, 1, 2, 0, 1_000_000)
    outs(mgr)
    mgr.on_mission_item(GCS, 1, 1, item, 1_010_000)
    (ack,) = outs(mgr)
    assert isinstance(ack, AckOut) and ack.type == result
    if result != MAV_MISSION_ERROR or item.mission_type == 0:
        assert mgr.state == WpmState.IDLE and not store.transfer_in_progress
    assert store.count(0) == 0


def test_geofence_upload_checks_vertices_and_stores_only_fence_fields(mgr, store):
    poly = [wp(i, dlat=1000 * i, cmd=5001, param1=3.0, mission_type=MISSION_TYPE_FENCE, param2=9.0)
            for i in range(3)]
    assert upload(mgr, poly, mission_type=MISSION_TYPE_FENCE)[-1].type == MAV_MISSION_ACCEPTED
    got = download(mgr, MISSION_TYPE_FENCE)
    assert [g.frame for g in got] == [FRAME_GLOBAL_INT] * 3, "PX4 returns fence points as GLOBAL_INT"
    assert [(g.param1, g.param2, g.autocontinue) for g in got] == [(3.0, 0.0, 0)] * 3
    bad = [wp(i, cmd=5001, param1=2.0, mission_type=MISSION_TYPE_FENCE) for i in range(2)]
    sent = upload(mgr, bad, mission_type=MISSION_TYPE_FENCE)
    assert sent[-1].type == MAV_MISSION_ERROR and store.count(MISSION_TYPE_FENCE) == 3


def test_one_upload_at_a_time_across_links(store):
    a, b = MissionManager(store), MissionManager(store)
    a.on_mission_count(GCS, 1, 1, 2, 0, 1_000_000)
    b.on_mission_count(OTHER, 1, 1, 2, 0, 1_000_000)
    (ack,) = b.take_outbox()
    assert ack.type == MAV_MISSION_ERROR and (ack.target_system, ack.target_component) == OTHER


def test_other_partner_during_upload_is_rejected(mgr):
    mgr.on_mission_count(GCS, 1, 1, 2, 0, 1_000_000)
    outs(mgr)
    mgr.on_mission_count(OTHER, 1, 1, 2, 0, 1_000_000)
    (ack,) = outs(mgr)
    assert ack.type == MAV_MISSION_ERROR and (ack.target_system, ack.target_component) == OTHER
    mgr.on_mission_item(OTHER, 1, 1, wp(0), 1_000_000)
    assert ("REJ. MIS ITEM: partner id mismatch", 2) in mgr.take_texts()


def test_ack_unsupported_toggles_int_mode(mgr):
    mgr.on_mission_count(GCS, 1, 1, 1, 0, 1_000_000)
    (req,) = outs(mgr)
    assert not req.is_int
    mgr.on_mission_ack(GCS, 1, 1, MAV_MISSION_UNSUPPORTED, 0, 1_010_000)
    (req,) = outs(mgr)
    assert req.is_int and req.seq == 0


def test_ack_cancelled_aborts_upload(mgr, store):
    mgr.on_mission_count(GCS, 1, 1, 2, 0, 1_000_000)
    outs(mgr)
    mgr.on_mission_ack(GCS, 1, 1, MAV_MISSION_OPERATION_CANCELLED, 0, 1_010_000)
    assert mgr.state == WpmState.IDLE and not store.transfer_in_progress


def test_duplicate_last_item_after_completion_is_acked_again(mgr):
    items = mission(3)
    upload(mgr, items)
    mgr.on_mission_item(GCS, 1, 1, items[-1], 1_500_000)
    (ack,) = outs(mgr)
    assert ack.type == MAV_MISSION_ACCEPTED


def test_item_without_transfer_is_error(mgr):
    mgr.transfer_partner = GCS
    mgr.on_mission_item(GCS, 1, 1, wp(3), 1_000_000)
    (ack,) = outs(mgr)
    assert ack.type == MAV_MISSION_ERROR
    assert ("IGN MISSION_ITEM: No transfer", 2) in mgr.take_texts()


def test_clear_all_types(mgr, store):
    upload(mgr, mission(3))
    upload(mgr, [wp(0, cmd=5100, mission_type=MISSION_TYPE_RALLY)], mission_type=MISSION_TYPE_RALLY)
    assert store.count(0) == 3 and store.count(2) == 1
    mgr.on_mission_clear_all(GCS, 1, 1, MISSION_TYPE_ALL, 3_000_000)
    (ack,) = outs(mgr)
    assert ack.type == MAV_MISSION_ACCEPTED and ack.mission_type == MISSION_TYPE_ALL
    assert store.count(0) == store.count(1) == store.count(2) == 0


def test_messages_for_other_systems_are_ignored(mgr, store):
    mgr.on_mission_count(GCS, 2, 1, 3, 0, 1_000_000)
    mgr.on_mission_count(GCS, 1, 5, 3, 0, 1_000_000)
    mgr.on_mission_request_list(GCS, 7, 0, 0, 1_000_000)
    mgr.on_mission_clear_all(GCS, 2, 0, 0, 1_000_000)
    assert outs(mgr) == [] and not store.transfer_in_progress


def test_download_busy_during_download_from_other_partner(mgr):
    upload(mgr, mission(3))
    mgr.on_mission_request_list(GCS, 1, 1, 0, 2_000_000)
    outs(mgr)
    mgr.on_mission_request_list(OTHER, 1, 1, 0, 2_000_000)
    assert outs(mgr) == []
    assert ("Mission download request ignored, already active", 6) in mgr.take_texts()


def test_mission_current_at_1hz(mgr):
    for t in range(0, 3_000_000, 20_000):
        mgr.update(t)
    cur = [o for o in outs(mgr) if isinstance(o, CurrentOut)]
    assert len(cur) == 3 and cur[0].total == 0xFFFF and cur[0].mission_state == 1
    upload(mgr, mission(4))
    mgr.update(3_100_000)
    (c,) = [o for o in outs(mgr) if isinstance(o, CurrentOut)]
    assert c.total == 4 and c.seq == 0 and c.mission_id == mgr.store.crc32(0)


def test_set_current(mgr, store):
    upload(mgr, mission(4))
    mgr.on_mission_set_current(1, 1, 2, 2_000_000)
    assert store.current_seq == 2
    mgr.on_mission_set_current(1, 1, 9, 2_000_000)
    assert store.current_seq == 2 and ("WPM: WP CURR CMD: Not in list", 2) in mgr.take_texts()


def test_store_persists_plans(tmp_path, mgr, store):
    upload(mgr, mission(4))
    upload(mgr, [wp(0, cmd=5100, mission_type=MISSION_TYPE_RALLY)], mission_type=MISSION_TYPE_RALLY)
    path = tmp_path / "dataman.json"
    store.save(path)
    other = MissionStore()
    other.load(path)
    assert other.count(0) == 4 and other.count(2) == 1 and other.crc32(0) == store.crc32(0)
    assert download(MissionManager(other)) == download(mgr)
    path.write_text(path.read_text()[:-20])
    with pytest.raises(ValueError, match="not a mission file"):
        MissionStore().load(path)
