"""Sensor failures of the built-in world seen through the whole vehicle: the sensor-fed
estimator invalidates what it can no longer estimate and the commander's failsafes react as
for the estimator's injected faults (tests/scenario/test_failsafes.py)."""

from __future__ import annotations

import pytest

from fcu.msg.status import NavState
from hil.runner import VehicleConfig
from hil.sensors import inject_sensor_failure
from tests.scenario.harness import Scenario

ACCEPTED = 0
NOAID_TOUT_S = 5.0


@pytest.fixture
def s():
    sc = Scenario(VehicleConfig(airframe=10040))
    yield sc
    sc.close()


def fly(s: Scenario) -> None:
    sp = lambda: s.position_sp(0, 0, -3.0, yaw=0.0)  # noqa: E731
    s.stream(sp, 0.5)
    assert [a.result for a in s.set_mode(6)] == [ACCEPTED]
    assert [a.result for a in s.arm()] == [ACCEPTED]
    s.stream(sp, 5.0)
    assert s.status.nav_state == NavState.OFFBOARD
    assert s.vehicle.estimator.imu_source == s.vehicle.estimator.position_source == "sensors"


def test_gps_off_dead_reckons_then_position_loss_failsafe(s):
    fly(s)
    inject_sensor_failure(s.vehicle.world.sense_modules, "gps", "off")
    t0 = s.t
    assert s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), NOAID_TOUT_S + 1.0,
                    until=lambda: s.status.nav_state != NavState.OFFBOARD)
    # EKF2_NOAID_TOUT after the last fused sample (up to 0.1 s before the failure), then the 10 Hz check
    assert NOAID_TOUT_S - 0.1 <= s.t - t0 <= NOAID_TOUT_S + 0.2
    assert s.status.nav_state == NavState.ALTCTL and s.status.failsafe  # as the "gps" fault
    assert not s.pos.xy_valid and s.pos.z_valid
    z = s.vehicle.model.position_ned[2]
    s.run(2.0)
    assert abs(s.vehicle.model.position_ned[2] - z) < 0.5  # baro holds the altitude


def test_gps_back_returns_to_offboard(s):
    fly(s)
    inject_sensor_failure(s.vehicle.world.sense_modules, "gps", "off")
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), NOAID_TOUT_S + 0.5)
    assert s.status.nav_state == NavState.ALTCTL
    inject_sensor_failure(s.vehicle.world.sense_modules, "gps", "ok")
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 1.0)
    assert s.status.nav_state == NavState.OFFBOARD and not s.status.failsafe


def test_baro_off_keeps_flying_on_gps_height(s):
    fly(s)
    inject_sensor_failure(s.vehicle.world.sense_modules, "baro", "off")
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 8.0)
    assert s.status.nav_state == NavState.OFFBOARD and not s.status.failsafe
    assert s.pos.z_valid and abs(s.vehicle.model.position_ned[2] + 3.0) < 0.3


def test_unknown_sensor_or_mode(s):
    with pytest.raises(KeyError):
        inject_sensor_failure(s.vehicle.world.sense_modules, "lidar", "off")
    with pytest.raises(ValueError):
        inject_sensor_failure(s.vehicle.world.sense_modules, "gps", "melted")
