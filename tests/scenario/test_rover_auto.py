"""Rover auto modes over MAVLink, lockstep, each rover type: the navigator's
position_setpoint_triplet driven by the rover modules — a 20 m square mission (Mission),
DO_REPOSITION in Hold, then Return (RTL drives home)."""

from __future__ import annotations

import math

import pytest

from fcu.geo import MapProjection
from fcu.msg import NavState
from fcu.msg import topics as t
from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario

TYPES = {"differential": 10048, "ackermann": 10045, "mecanum": 10049}
NAV_WAYPOINT, FRAME_GLOBAL_RELATIVE_ALT_INT = 16, 6
CMD_DO_REPOSITION, CMD_NAV_RETURN_TO_LAUNCH = 192, 20
MAIN_AUTO, SUB_LOITER, SUB_MISSION = 4, 3, 4
NAN = float("nan")


def rover(kind: str) -> Scenario:
    s = Scenario(VehicleConfig(airframe=TYPES[kind]))
    s.heartbeat_period_s = 1.0
    s.run(3.0)
    return s


def projection(s: Scenario) -> MapProjection:
    lp = s.pos
    return MapProjection(lp.ref_lat, lp.ref_lon)


def upload(s: Scenario, points: list[tuple[float, float]]) -> int:
    """Upload waypoints (north, east m) with the mission protocol; the MISSION_ACK type."""
    mav, proj = s.client.mav, projection(s)
    before = len(s.client.of_type("MISSION_ACK"))
    s.send(mav.mission_count_encode(1, 1, len(points), 0))
    s.run(0.05)
    for seq, (north, east) in enumerate(points):
        lat, lon = proj.reproject(north, east)
        s.send(mav.mission_item_int_encode(1, 1, seq, FRAME_GLOBAL_RELATIVE_ALT_INT, NAV_WAYPOINT, 0, 1,
                                           0, 0, 0, NAN, round(lat * 1e7), round(lon * 1e7), 0.0, 0))
        s.run(0.05)
    return s.client.of_type("MISSION_ACK")[before].type


@pytest.mark.parametrize("kind", list(TYPES))
def test_mission_square(kind):
    s = rover(kind)
    try:
        square = [(20.0, 0.0), (20.0, 20.0), (0.0, 20.0), (0.0, 0.0)]
        assert upload(s, square) == 0
        assert [a.result for a in s.set_mode(MAIN_AUTO, SUB_MISSION)] == [0]
        assert [a.result for a in s.arm()] == [0]
        assert s.run(90.0, until=lambda: s.status.nav_state != NavState.AUTO_MISSION)
        s.run(0.5)
        assert "Mission finished, loitering" in s.texts()
        assert [m.seq for m in s.client.of_type("MISSION_ITEM_REACHED")] == [0, 1, 2, 3]
        assert s.status.nav_state == NavState.AUTO_LOITER and s.status.armed
        assert math.hypot(s.pos.x, s.pos.y) < 1.0  # the last waypoint, within NAV_ACC_RAD + margin
        s.run(3.0)
        assert math.hypot(s.pos.vx, s.pos.vy) < 0.1  # Hold: stopped
    finally:
        s.close()


@pytest.mark.parametrize("kind", list(TYPES))
def test_hold_reposition_then_return(kind):
    s = rover(kind)
    try:
        assert [a.result for a in s.set_mode(MAIN_AUTO, SUB_LOITER)] == [0]
        assert [a.result for a in s.arm()] == [0]
        s.run(2.0)
        assert math.hypot(s.pos.x, s.pos.y) < 0.1  # Hold on the ground: stays
        lat, lon = projection(s).reproject(15.0, 10.0)
        alt = s.vehicle.bus.latest(t.vehicle_global_position).alt
        assert [a.result for a in s.command(CMD_DO_REPOSITION, -1, 1, 0, NAN, lat, lon, alt)] == [0]
        assert s.run(30.0, until=lambda: math.hypot(s.pos.x - 15.0, s.pos.y - 10.0) < 0.6)
        s.run(3.0)
        assert math.hypot(s.pos.x - 15.0, s.pos.y - 10.0) < 0.6
        assert math.hypot(s.pos.vx, s.pos.vy) < 0.1
        assert [a.result for a in s.command(CMD_NAV_RETURN_TO_LAUNCH)] == [0]
        assert s.status.nav_state == NavState.AUTO_RTL
        assert s.run(40.0, until=lambda: math.hypot(s.pos.x, s.pos.y) < 0.6)
        s.run(3.0)
        assert math.hypot(s.pos.x, s.pos.y) < 0.6 and math.hypot(s.pos.vx, s.pos.vy) < 0.1
    finally:
        s.close()
