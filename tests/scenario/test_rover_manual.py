"""Rover manual modes over MAVLink MANUAL_CONTROL (x pitch, y roll, z throttle 0..1000 with 500 =
stop for a rover, r yaw), lockstep, each rover type: Manual drives on the throttle, Acro turns
at the stick's yaw rate, Position holds speed and course, centred sticks stop.

Speeds and yaw rates are checked within 20 %: the airframes' speed and yaw-rate loops are
mostly feed-forward (RO_MAX_THR_SPEED, RD_/RM_WHEEL_TRACK with RO_SPEED_P/I, RO_YAW_RATE_I of
0.01), and the simulated rovers' response to a throttle is not exactly that feed-forward (10048:
0.84 m/s at half throttle, where RO_MAX_THR_SPEED 2 expects 1.0)."""

from __future__ import annotations

import math

import pytest

from fcu.msg import NavState
from fcu.msg import topics as t
from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario

TYPES = {"differential": 10048, "ackermann": 10045, "mecanum": 10049}
MAIN_MANUAL, MAIN_POSCTL, MAIN_ACRO = 1, 3, 5


def start(kind: str, main_mode: int, nav: int) -> Scenario:
    s = Scenario(VehicleConfig(airframe=TYPES[kind]))
    s.heartbeat_period_s = 1.0
    s.stream(lambda: sticks(s), 1.0)
    assert [a.result for a in s.set_mode(main_mode)] == [0]
    assert [a.result for a in s.arm()] == [0]
    assert s.status.nav_state == nav and s.status.armed
    return s


def sticks(s: Scenario, throttle: float = 0.0, steer: float = 0.0, kind: str = ""):
    """MANUAL_CONTROL with throttle and steering in [−1, 1] (mecanum steers with the yaw stick)."""
    yaw, roll = (steer, 0.0) if kind == "mecanum" else (0.0, steer)
    return s.client.mav.manual_control_encode(1, 0, round(roll * 1000), round(500 + throttle * 500),
                                              round(yaw * 1000), 0)


def forward_speed(s: Scenario) -> float:
    p = s.pos
    return p.vx * math.cos(p.heading) + p.vy * math.sin(p.heading)


@pytest.mark.parametrize("kind", list(TYPES))
def test_manual_drives_on_the_throttle_and_stops_centred(kind):
    s = start(kind, MAIN_MANUAL, NavState.MANUAL)
    try:
        s.stream(lambda: sticks(s, 0.5, kind=kind), 4.0)
        assert forward_speed(s) > 0.5 and s.pos.x > 1.5
        assert abs(s.pos.y) < 0.2 and abs(s.pos.heading) < math.radians(3.0)
        s.stream(lambda: sticks(s, -0.5, kind=kind), 6.0)
        assert forward_speed(s) < -0.5  # reverse
        s.stream(lambda: sticks(s, kind=kind), 4.0)
        assert math.hypot(s.pos.vx, s.pos.vy) < 0.05
    finally:
        s.close()


@pytest.mark.parametrize("kind", list(TYPES))
def test_acro_turns_at_the_sticks_yaw_rate(kind):
    s = start(kind, MAIN_ACRO, NavState.ACRO)
    try:
        s.stream(lambda: sticks(s, 0.5, 0.25, kind=kind), 5.0)
        rates = []

        def sample() -> bool:
            rates.append(s.vehicle.bus.latest(t.vehicle_angular_velocity).xyz[2])
            return False

        s.stream(lambda: sticks(s, 0.5, 0.25, kind=kind), 2.0, until=sample)
        expected = 0.25 * math.radians(s.vehicle.params["RO_YAW_RATE_LIM"])  # 45°/s
        assert sum(rates) / len(rates) == pytest.approx(expected, rel=0.2)
    finally:
        s.close()


@pytest.mark.parametrize("kind", list(TYPES))
def test_position_mode_holds_speed_and_course(kind):
    s = start(kind, MAIN_POSCTL, NavState.POSCTL)
    try:
        s.stream(lambda: sticks(s, 0.5, kind=kind), 6.0)
        headings, speeds = [], []

        def sample() -> bool:
            headings.append(s.pos.heading)
            speeds.append(forward_speed(s))
            return False

        s.stream(lambda: sticks(s, 0.5, kind=kind), 4.0, until=sample)
        expected = 0.5 * s.vehicle.params["RO_SPEED_LIM"]
        assert sum(speeds) / len(speeds) == pytest.approx(expected, rel=0.2)
        assert max(abs(h) for h in headings) < math.radians(5.0)
        assert abs(s.pos.y) < 0.3  # on the course line
        s.stream(lambda: sticks(s, kind=kind), 5.0)
        assert math.hypot(s.pos.vx, s.pos.vy) < 0.05
    finally:
        s.close()
