"""IMU_GYRO_RATEMAX 250 (PX4's setting for slower boards): the whole loop ticks at 250 Hz and
the vehicle still takes off and holds an Offboard position setpoint."""

from __future__ import annotations

from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario

MAIN_OFFBOARD = 6


def test_offboard_hover_at_250_hz():
    s = Scenario(VehicleConfig(params={"IMU_GYRO_RATEMAX": 250}))
    try:
        assert s.vehicle.scheduler.tick_us == 4000
        s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 0.5)
        assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
        assert [a.result for a in s.arm()] == [0]
        s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 8.0)
        assert abs(s.pos.z + 3.0) < 0.3, s.pos.z
        assert abs(s.pos.x) < 0.3 and abs(s.pos.y) < 0.3
        ticks = s.vehicle.scheduler.stats.ticks
        assert abs(ticks / s.t - 250) < 2
    finally:
        s.close()
