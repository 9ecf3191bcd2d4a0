"""Unit tests of the navigator pieces: mission feasibility, DO_JUMP resolution, geofence
geometry, orbit parameter sanitising, failure-injection decoding, MISSION_CURRENT states."""

from __future__ import annotations

import math

import pytest

from fcu.bus import Bus
from fcu.commander.failure_injector import FailureInjector, decode
from fcu.geo import MapProjection
from fcu.mission.items import StoredItem
from fcu.mission.protocol import CurrentOut, MissionManager, ReachedOut
from fcu.mission.store import MissionStore
from fcu.msg import topics as t
from fcu.msg.commands import VehicleCommand
from fcu.msg.mission import MissionResult
from fcu.navigation.geofence import Geofence, inside_polygon
from fcu.navigation.mission_feasibility import check_mission
from fcu.navigation.mission_jumps import resolve_jumps
from fcu.navigation.tasks.orbit import sanitize

HOME = (47.397742, 8.545594, 488.0)
PROJ = MapProjection(HOME[0], HOME[1])
PARAMS = {"MIS_TKO_LAND_REQ": 0, "MIS_DIST_1WP": 10000.0}


def pos_item(cmd: int, north: float = 0.0, east: float = 0.0, alt: float = 10.0) -> StoredItem:
    lat, lon = PROJ.reproject(north, east)
    it = StoredItem(cmd, 6, lat, lon, altitude_is_relative=True)
    it.params[6] = alt
    return it


def jump(target: int, repeat: int) -> StoredItem:
    return StoredItem(177, 2, do_jump_mission_index=target, do_jump_repeat_count=repeat)


R = "Mission rejected: "


def check(items, landed=True, home_alt=HOME[2], **kw):
    return check_mission(items, home_alt=home_alt, landed=landed, position=HOME[:2],
                         param=lambda n: {**PARAMS, **kw}[n])


def test_feasibility_accepts_a_plain_mission_and_reports_px4_texts():
    assert check([pos_item(22), pos_item(16, 10), pos_item(21, 0, 0, 0)]) == (True, [])
    assert check([]) == (False, [])
    assert check([pos_item(16)], home_alt=math.nan) == \
        (False, [R + "No home pos, WP 1 uses rel alt"])
    assert check([pos_item(18)]) == (False, [R + "item 1: unsupported cmd: 18"])
    assert check([pos_item(21, alt=0)]) == (False, [R + "starts with landing"])
    assert check([pos_item(21, alt=0)], landed=False)[0]
    assert check([pos_item(22, alt=-1)]) == (False, [R + "Takeoff altitude below home altitude!"])
    assert check([pos_item(16), pos_item(22)]) == (False, [R + "takeoff not first waypoint item"])
    assert check([pos_item(16)], MIS_TKO_LAND_REQ=1) == (False, [R + "Takeoff waypoint required."])
    assert check([pos_item(22)], MIS_TKO_LAND_REQ=4) == \
        (False, [R + "Add Landing item or remove Takeoff."])
    ok, (text,) = check([pos_item(16, 20100)])
    assert ok and text.startswith("First waypoint too far away: 20") and text.endswith("m, 10000 max")


def test_feasibility_checks_waypoints_against_the_geofence():
    ok, texts = check_mission([pos_item(16, 50)], home_alt=HOME[2], landed=True, position=None,
                              param=PARAMS.__getitem__, fence_check=lambda lat, lon, alt: lat < HOME[0])
    assert (ok, texts) == (False, ["Geofence violation for waypoint 1"])


def test_do_jump_resolution_counts_repeats_and_stops_at_bad_targets():
    items = [pos_item(16), pos_item(16), jump(0, 2), pos_item(16)]
    jumps = [0] * len(items)
    assert [resolve_jumps(items, jumps, 2) for _ in range(3)] == [0, 0, 3]
    assert jumps == [0, 0, 2, 0]
    assert resolve_jumps([jump(0, 3), pos_item(16)], [0, 0], 0) == 1  # a self-jump is used up, then skipped
    assert resolve_jumps([jump(5, 1), pos_item(16)], [0, 0], 0) is None
    assert resolve_jumps([jump(1, 100), jump(0, 100)], [0, 0], 0) is None  # at most 10 jumps in a row: ends


def test_geofence_inclusion_exclusion_polygons_and_circles():
    square = [PROJ.reproject(n, e) for n, e in ((-10, -10), (10, -10), (10, 10), (-10, 10))]
    assert inside_polygon(*HOME[:2], square)
    assert not inside_polygon(*PROJ.reproject(20, 0), square)
    fence = Geofence()
    items = []
    for lat, lon in square:
        it = StoredItem(5001, 6, lat, lon)
        it.u16 = 4
        items.append(it)
    hole = StoredItem(5004, 6, *PROJ.reproject(5, 5))
    hole.params[0] = 2.0
    fence.load(items + [hole])
    assert fence.inside(*HOME[:2])
    assert not fence.inside(*PROJ.reproject(5, 5))
    assert not fence.inside(*PROJ.reproject(0, 30))
    empty_circle = StoredItem(5003, 6, 0.0, 0.0)  # MAVSDK's "no circle": radius 0 at 0/0
    fence.load(items + [empty_circle])
    assert fence.inside(*HOME[:2])


def test_orbit_parameters_are_sanitised_as_px4():
    assert sanitize(10.0, 2.0, 1000.0) == (10.0, 2.0)
    assert sanitize(0.2, 1.0, 1000.0) == (1.0, 1.0)
    r, v = sanitize(2.0, -5.0, 1000.0)
    assert r == 2.0 and v == pytest.approx(-2.0)
    assert sanitize(5000.0, 50.0, 1000.0) == (1000.0, 10.0)


def test_failure_injector_decodes_as_px4_and_acks():
    cmd = VehicleCommand(0, 420, 3.6, 0.6, 1.4, source_system=255, source_component=190)
    assert decode(cmd) == (4, 1, 1)
    assert decode(VehicleCommand(0, 420)) == (0, 0, 0)
    calls = []
    bus = Bus()
    acks = bus.subscribe(t.vehicle_command_ack)
    fi = FailureInjector(bus, {4: lambda ftype, inst: calls.append((ftype, inst)) or ftype in (0, 1)})
    bus.publish(t.vehicle_command, VehicleCommand(0, 420, 4, 1, 0, source_system=255, source_component=190))
    bus.publish(t.vehicle_command, VehicleCommand(0, 420, 4, 4, 0))
    bus.publish(t.vehicle_command, VehicleCommand(0, 420, 101, 1, 1))
    fi.update(1)
    results = []
    while (a := acks.update()) is not None:
        results.append((a.command, a.result))
    assert results == [(420, 0), (420, 3), (420, 3)]
    assert fi.active == {(4, 0): 1}


def test_mission_current_states_and_item_reached_follow_the_navigator():
    store = MissionStore()
    store.replace(0, [pos_item(16), pos_item(16)], 0xABC)
    m = MissionManager(store)
    def current(result, in_mission=False):
        m.update(m._next_current_us, result=result, in_mission=in_mission)
        out = m.take_outbox()
        cur = [o for o in out if isinstance(o, CurrentOut)]
        return cur, [o.seq for o in out if isinstance(o, ReachedOut)]
    cur, reached = current(None)
    assert cur[0].mission_state == 2 and reached == []
    r = MissionResult(0, valid=True, seq_total=2, seq_current=1, seq_reached=0, mission_id=0xABC,
                      started=True)
    cur, reached = current(r, in_mission=True)
    assert (cur[0].seq, cur[0].mission_state, reached) == (1, 3, [0])
    cur, reached = current(r)
    assert (cur[0].mission_state, reached) == (4, [])
    r.complete, r.seq_reached = True, 1
    cur, reached = current(r)
    assert (cur[0].mission_state, reached) == (5, [1])
    store.clear(0)
    cur, _ = current(r)
    assert cur[0].mission_state == 1
