"""The navigator flying PX4's SIH airplane (airframe 10041) over MAVLink, lockstep: Hold with a
DO_REPOSITION (the loiter circle moves to the new point), Return (RTL_TYPE 0: climb, return over
home, descend to RTL_DESCEND_ALT, circular landing at home) and Return to a mission's landing
pattern (RTL_TYPE 1, the airframe's value: the mission from its DO_LAND_START to touchdown)."""

from __future__ import annotations

import math

from fcu.geo import MapProjection
from fcu.msg import NavState
from fcu.msg import topics as t
from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario

NAN = float("nan")
CMD_NAV_TAKEOFF, CMD_NAV_RETURN_TO_LAUNCH, CMD_DO_REPOSITION = 22, 20, 192
NAV_WAYPOINT, NAV_LAND, NAV_TAKEOFF, DO_LAND_START = 16, 21, 22, 189
FRAME_MISSION, FRAME_GLOBAL_RELATIVE_ALT_INT = 2, 6
MAIN_AUTO, SUB_MISSION = 4, 4
LOITER_RAD = 80.0


def airplane(**params: float) -> Scenario:
    s = Scenario(VehicleConfig(airframe=10041, params=params))
    s.heartbeat_period_s = 1.0
    s.run(3.0)
    return s


def projection(s: Scenario) -> MapProjection:
    return MapProjection(s.pos.ref_lat, s.pos.ref_lon)


def height(s: Scenario) -> float:
    return -s.pos.z


def take_off(s: Scenario, rel_alt: float = 40.0) -> None:
    home = s.vehicle.bus.latest(t.home_position)
    assert [a.result for a in s.command(CMD_NAV_TAKEOFF, 0, 0, 0, NAN, NAN, NAN, home.alt + rel_alt)] == [0]
    assert [a.result for a in s.arm()] == [0]
    assert s.run(120.0, until=lambda: s.status.nav_state == NavState.AUTO_LOITER), "takeoff not done"


def distances(s: Scenario, seconds: float, north: float, east: float) -> list[float]:
    out: list[float] = []
    s.run(seconds, until=lambda: out.append(math.hypot(s.pos.x - north, s.pos.y - east)) and False)
    return out


def test_goto_moves_the_loiter_then_return_lands_at_home():
    s = airplane(RTL_TYPE=0, RTL_RETURN_ALT=60.0, RTL_DESCEND_ALT=30.0, RTL_LAND_DELAY=0.0)
    try:
        take_off(s)
        lat, lon = projection(s).reproject(600.0, 300.0)
        home = s.vehicle.bus.latest(t.home_position)
        assert [a.result for a in s.command(CMD_DO_REPOSITION, -1, 1, 0, NAN, lat, lon, home.alt + 50)] == [0]
        s.run(90.0)
        d = distances(s, 40.0, 600.0, 300.0)
        assert LOITER_RAD - 15 < min(d) and max(d) < LOITER_RAD + 15, (min(d), max(d))
        assert abs(height(s) - 50.0) < 5.0 and s.status.nav_state == NavState.AUTO_LOITER

        assert [a.result for a in s.command(CMD_NAV_RETURN_TO_LAUNCH)] == [0]
        s.run(0.5)
        home = s.vehicle.bus.latest(t.home_position)
        start = f"RTL: start return at {math.ceil(home.alt + 60.0)} m (60 m above destination)"
        assert start in [text for _, text in s.statustexts()]
        peak = [0.0]
        assert s.run(150.0, until=lambda: (peak.__setitem__(0, max(peak[0], height(s))), False)[1]
                     or "RTL: land at destination" in s.texts()), "no landing at home"
        assert abs(peak[0] - 60.0) < 6.0, peak  # the return altitude
        hx, hy = home.x, home.y
        assert math.hypot(s.pos.x - hx, s.pos.y - hy) < LOITER_RAD + 20  # on the circle over home
        assert abs(height(s) - 30.0) < 6.0  # RTL_DESCEND_ALT
        assert s.run(150.0, until=lambda: not s.status.armed), "not landed and disarmed"
        assert "Landing, flaring" in s.texts() and height(s) < 0.5
        assert math.hypot(s.pos.x - hx, s.pos.y - hy) < LOITER_RAD + 30  # a circular landing at home
    finally:
        s.close()


def upload(s: Scenario, items: list[tuple]) -> int:
    """Upload (cmd, frame, north, east, rel_alt) items with the mission protocol; the ACK type."""
    mav, proj = s.client.mav, projection(s)
    before = len(s.client.of_type("MISSION_ACK"))
    s.send(mav.mission_count_encode(1, 1, len(items), 0))
    s.run(0.05)
    for seq, (cmd, frame, north, east, alt) in enumerate(items):
        lat, lon = proj.reproject(north, east) if frame != FRAME_MISSION else (0.0, 0.0)
        s.send(mav.mission_item_int_encode(1, 1, seq, frame, cmd, 0, 1, 0, 0, 0, NAN, round(lat * 1e7),
                                           round(lon * 1e7), alt, 0))
        s.run(0.05)
    return s.client.of_type("MISSION_ACK")[before].type


def test_return_flies_the_mission_landing_pattern():
    s = airplane()  # RTL_TYPE 1 (airframe 10041, PX4's rc.fw_defaults)
    try:
        rel = FRAME_GLOBAL_RELATIVE_ALT_INT
        land = (0.0, -300.0)
        plan = [(NAV_TAKEOFF, rel, 0.0, 0.0, 40.0), (NAV_WAYPOINT, rel, 700.0, 0.0, 50.0),
                (NAV_WAYPOINT, rel, 700.0, 700.0, 50.0), (DO_LAND_START, FRAME_MISSION, 0.0, 0.0, 0.0),
                (NAV_WAYPOINT, rel, 400.0, -300.0, 25.0), (NAV_LAND, rel, *land, 0.0)]
        assert upload(s, plan) == 0
        s.run(0.5)
        assert [a.result for a in s.arm()] == [0]
        assert [a.result for a in s.set_mode(MAIN_AUTO, SUB_MISSION)] == [0]
        assert s.run(150.0, until=lambda: 1 in [m.seq for m in s.client.of_type("MISSION_ITEM_REACHED")])
        assert [a.result for a in s.command(CMD_NAV_RETURN_TO_LAUNCH)] == [0]
        modes = set()
        assert s.run(300.0, until=lambda: not s.status.armed or modes.add(s.status.nav_state)), \
            "not landed and disarmed"
        assert modes == {NavState.AUTO_RTL}, modes  # Return flew the landing to touchdown
        assert "Landing, flaring" in s.texts()
        assert abs(s.pos.y - land[1]) < 15.0, s.pos.y  # on the landing line north → south
        assert -150.0 < land[0] - s.pos.x < 150.0, s.pos.x
        reached = [m.seq for m in s.client.of_type("MISSION_ITEM_REACHED")]
        assert reached == [0, 1], reached  # Return is not the mission: no more items reported
    finally:
        s.close()
