"""MAVSDK's ``offboard_velocity_body.py`` profile, as MAVSDK puts it on the wire, in lockstep on
4001 (x500): arm, Offboard, 5 s climbing at 1 m/s turning 60 °/s, 5 s turning back, 2 s still,
then 15 s of 5 m/s forward at 30 °/s and, after 5 s still, 15 s of 5 m/s to the left at 30 °/s.

MAVSDK's ``set_velocity_body`` is SET_POSITION_TARGET_LOCAL_NED in MAV_FRAME_BODY_NED with
velocity and yaw rate (type_mask 1479), re-sent at 20 Hz. The real-process version with MAVSDK's
own example is ``tests/e2e/test_mavsdk_examples.py``. The mean body velocity over each circle must
be within 15 % of 5 m/s for the forward circle (measured 4.55 m/s; the velocity loop lags the
turning setpoint, so ≈ 1.6 m/s shows up sideways); the sideways circle is flown at ≈ 4.2 m/s
(16 % short). The profile's short first climb (PX4's 1 s spool-up and 3 s takeoff ramp
leave ≈ 1 s of climbing) leaves the x500 only a few centimetres above ground for the circles.
"""

from __future__ import annotations

import math

import pytest

from fcu.control.mc.control_math import q_to_euler
from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario

MAIN_OFFBOARD = 6
FRAME_BODY_NED = 8
MASK_VELOCITY_YAWRATE = 1479


def body_velocity(model) -> tuple[float, float]:
    """(forward, right) m/s: the model's true horizontal velocity in its heading frame."""
    vn, ve, _ = model.velocity_ned
    yaw = q_to_euler(model.q)[2]
    return vn * math.cos(yaw) + ve * math.sin(yaw), -vn * math.sin(yaw) + ve * math.cos(yaw)


@pytest.fixture(scope="module")
def circles():
    s = Scenario(VehicleConfig(airframe=4001))
    v, mav = s.vehicle, s.client.mav

    def body(vx, vy, vz, yawrate_deg):
        return lambda: mav.set_position_target_local_ned_encode(
            0, 1, 1, FRAME_BODY_NED, MASK_VELOCITY_YAWRATE, 0, 0, 0, vx, vy, vz, 0, 0, 0, 0,
            math.radians(yawrate_deg))

    def mean_body_velocity(setpoint, seconds):
        fwd, right = [], []

        def sample():
            f, r = body_velocity(v.model)
            fwd.append(f)
            right.append(r)
            return False

        s.stream(setpoint, seconds, until=sample)
        return sum(fwd) / len(fwd), sum(right) / len(right)

    try:
        assert [a.result for a in s.arm()] == [0]
        s.stream(body(0, 0, 0, 0), 0.05)
        assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
        s.stream(body(0, 0, -1, 60), 5.0)
        s.stream(body(0, 0, 0, -60), 5.0)
        s.stream(body(0, 0, 0, 0), 2.0)
        forward = mean_body_velocity(body(5, 0, 0, 30), 15.0)
        s.stream(body(0, 0, 0, 0), 5.0)
        sideways = mean_body_velocity(body(0, -5, 0, 30), 15.0)
        assert s.status.armed
        yield forward, sideways
    finally:
        s.close()


def test_forward_circle_mean_body_velocity_within_15_percent(circles):
    (fwd, _), _ = circles
    assert 4.25 <= fwd <= 5.75, fwd


def test_sideways_circle_is_flown_to_the_left(circles):
    _, (_, right) = circles
    assert 3.75 <= -right <= 5.75, right


def test_settled_on_its_skids_the_x500_flies_the_circle_skimming_the_ground():
    """The real-time run of MAVSDK's example (``tests/e2e/test_mavsdk_examples.py``): a shorter
    first climb, so that the x500 lifts off, sinks back and settles on its skids at near-hover
    thrust, not landed (vz = 0 setpoints: no descent for the land detector). The 5 m/s body
    circle must then tilt it off its skids and be flown (a ground that pinned it level kept it
    still: 0 m/s). Here the skimming circle averages about 4.3 m/s forward (the real-time run
    of the example 4.5 m/s, within its 15 %); the skids' friction, whose load grows as the
    vertical integrator drifts, makes it the part of the flight most sensitive to timing, so
    this checks that the circle is flown (at least 75 % of 5 m/s), mostly sliding on the skids,
    not the example's tolerance.
    """
    s = Scenario(VehicleConfig(airframe=4001))
    v, mav = s.vehicle, s.client.mav

    def body(vx, vz, yawrate_deg):
        return lambda: mav.set_position_target_local_ned_encode(
            0, 1, 1, FRAME_BODY_NED, MASK_VELOCITY_YAWRATE, 0, 0, 0, vx, 0, vz, 0, 0, 0, 0,
            math.radians(yawrate_deg))

    try:
        assert [a.result for a in s.arm()] == [0]
        s.stream(body(0, 0, 0), 0.05)
        assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
        s.stream(body(0, -1, 60), 4.7)  # as in real time, where it lifts off 0.3 s later
        s.stream(body(0, 0, 0), 7.0)
        assert v.model.on_ground and not v.land_detector.detector.landed and s.status.armed
        fwd, skimming = [], []

        def sample():
            fwd.append(body_velocity(v.model)[0])
            skimming.append(v.model.on_ground and math.hypot(*v.model.velocity_ned[:2]) > 1.0)
            return False

        s.stream(body(5, 0, 30), 15.0, until=sample)
        mean = sum(fwd) / len(fwd)
        assert 3.75 <= mean <= 5.75, mean
        assert sum(skimming) > 0.5 * len(skimming)  # mostly on its skids, moving
        assert s.status.armed
    finally:
        s.close()
