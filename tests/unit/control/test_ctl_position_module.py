"""mc_pos_control module: gating, takeoff handling, failsafe setpoints, publication."""

from __future__ import annotations

import math

import pytest

from fcu.control.mc.control_math import q_to_euler
from fcu.control.mc.position_control import MulticopterPositionControl
from fcu.control.mc.takeoff import TakeoffState
from fcu.msg.estimate import VehicleLocalPosition
from fcu.msg.offboard import TrajectorySetpoint
from fcu.msg.status import VehicleControlMode, VehicleLandDetected
from fcu.msg.topics import (
    trajectory_setpoint,
    vehicle_attitude_setpoint,
    vehicle_control_mode,
    vehicle_land_detected,
    vehicle_local_position,
    vehicle_local_position_setpoint,
)

NAN3 = (math.nan,) * 3
TICK = 10_000


def _mode(t_us: int, armed: bool = True, offboard: bool = True, enabled: bool = True) -> VehicleControlMode:
    return VehicleControlMode(t_us, flag_armed=armed, flag_multicopter_position_control_enabled=enabled,
                              flag_control_offboard_enabled=offboard, flag_control_position_enabled=enabled,
                              flag_control_velocity_enabled=enabled, flag_control_attitude_enabled=True,
                              flag_control_rates_enabled=True)


def _lpos(t_us: int, z: float = -5.0, vz: float = 0.0, heading: float = 0.0, valid: bool = True):
    return VehicleLocalPosition(t_us, t_us, valid, valid, valid, valid, 0.0, 0.0, z, 0.0, 0.0, vz,
                                heading=heading)


class Rig:
    def __init__(self, bus, params, landed: bool = False, **kw) -> None:
        self.bus = bus
        self.m = MulticopterPositionControl(bus, params, **kw)
        self.t = 0
        bus.publish(vehicle_land_detected, VehicleLandDetected(0, landed=landed, maybe_landed=landed,
                                                               ground_contact=landed))

    def step(self, sp: TrajectorySetpoint | None = None, n: int = 1, **lpos_kw) -> None:
        for _ in range(n):
            self.t += TICK
            if sp is not None:
                sp.timestamp_us = self.t
                self.bus.publish(trajectory_setpoint, sp)
            self.bus.publish(vehicle_local_position, _lpos(self.t, **lpos_kw))
            self.m.update(self.t)

    def thrust(self) -> float:
        return -self.bus.latest(vehicle_attitude_setpoint).thrust_body[2]


def _flying_rig(bus, params, **kw) -> Rig:
    r = Rig(bus, params, landed=False, **kw)
    bus.publish(vehicle_control_mode, _mode(5))
    climb = TrajectorySetpoint(0, position_ned=(0.0, 0.0, -5.5))
    r.step(climb, n=420)  # spool-up (1 s), takeoff ramp (3 s), flight
    assert r.m.takeoff_state == TakeoffState.FLIGHT
    r.m.control.reset_integral()
    r.step(TrajectorySetpoint(0, position_ned=(0.0, 0.0, -5.0)), n=1)
    return r


def test_silent_when_position_control_disabled(bus, params) -> None:
    r = Rig(bus, params)
    bus.publish(vehicle_control_mode, _mode(5, enabled=False))
    r.step(TrajectorySetpoint(0, position_ned=(0.0, 0.0, -5.0)), n=5)
    assert bus.latest(vehicle_attitude_setpoint) is None


def test_disarmed_or_not_spooled_up_gives_minimal_thrust(bus, params) -> None:
    r = Rig(bus, params, landed=True)
    bus.publish(vehicle_control_mode, _mode(5, armed=False))
    r.step(TrajectorySetpoint(0, position_ned=(0.0, 0.0, -10.0)), n=5, z=0.0)
    assert r.thrust() == pytest.approx(1e-3, abs=1e-6)
    assert r.m.takeoff_state == TakeoffState.DISARMED
    bus.publish(vehicle_control_mode, _mode(r.t, armed=True))
    r.step(TrajectorySetpoint(0, position_ned=(0.0, 0.0, -10.0)), n=50, z=0.0)
    assert r.m.takeoff_state == TakeoffState.SPOOLUP
    assert r.thrust() == pytest.approx(1e-3, abs=1e-6)
    assert r.m.control.vel_int == [0.0, 0.0, 0.0]


def test_landed_without_climb_setpoint_keeps_thrust_minimal(bus, params) -> None:
    r = Rig(bus, params, landed=True)
    bus.publish(vehicle_control_mode, _mode(5))
    r.step(TrajectorySetpoint(0, position_ned=(0.0, 0.0, 1.0)), n=200, z=0.0)  # below ground
    assert r.m.takeoff_state == TakeoffState.READY_FOR_TAKEOFF
    assert r.thrust() == pytest.approx(1e-3, abs=1e-6)


def test_takeoff_ramp_raises_thrust_smoothly(bus, params) -> None:
    r = Rig(bus, params, landed=True)
    bus.publish(vehicle_control_mode, _mode(5))
    up = TrajectorySetpoint(0, position_ned=(0.0, 0.0, -5.0))
    r.step(up, n=101, z=0.0)
    assert r.m.takeoff_state == TakeoffState.RAMPUP
    thrusts = []
    for _ in range(300):
        r.step(up, z=0.0)
        thrusts.append(r.thrust())
    assert thrusts[0] < 0.05
    assert all(b >= a - 1e-9 for a, b in zip(thrusts, thrusts[1:], strict=False))
    assert thrusts[-1] > 0.5
    bus.publish(vehicle_land_detected, VehicleLandDetected(r.t, landed=False, maybe_landed=False,
                                                           ground_contact=False))
    r.step(up, n=10, z=-1.0)
    assert r.m.takeoff_state == TakeoffState.FLIGHT


def test_offboard_takeoff_needs_a_fresh_setpoint(bus, params) -> None:
    r = Rig(bus, params, landed=True)
    bus.publish(vehicle_control_mode, _mode(5))
    r.step(TrajectorySetpoint(0, position_ned=(0.0, 0.0, -5.0)), n=1, z=0.0)
    r.step(None, n=200, z=0.0)  # setpoint now > 1 s old
    assert r.m.takeoff_state == TakeoffState.READY_FOR_TAKEOFF


def test_hover_in_flight_gives_hover_thrust(bus, params) -> None:
    r = _flying_rig(bus, params)
    assert r.m.takeoff_state == TakeoffState.FLIGHT
    assert r.thrust() == pytest.approx(0.5, abs=1e-6)
    lps = bus.latest(vehicle_local_position_setpoint)
    assert (lps.x, lps.y, lps.z) == (0.0, 0.0, -5.0)


def test_all_nan_setpoint_falls_back_to_stop_and_wait(bus, params) -> None:
    r = _flying_rig(bus, params)
    r.step(TrajectorySetpoint(0), n=3, vz=0.5)
    lps = bus.latest(vehicle_local_position_setpoint)
    assert (lps.vx, lps.vy, lps.vz) == (0.0, 0.0, 0.0)
    assert math.isnan(lps.x) and math.isnan(lps.z)
    assert r.thrust() > 0.5  # braking the 0.5 m/s descent


def test_last_setpoint_is_kept_without_new_messages(bus, params) -> None:
    r = _flying_rig(bus, params)
    r.step(TrajectorySetpoint(0, position_ned=(3.0, 0.0, -5.0)), n=1)
    r.step(None, n=300)  # 3 s without a new trajectory_setpoint
    assert bus.latest(vehicle_local_position_setpoint).x == 3.0


def test_setpoint_from_before_enable_is_replaced_by_failsafe(bus, params) -> None:
    r = Rig(bus, params, landed=False)
    bus.publish(vehicle_control_mode, _mode(5, enabled=False))
    r.step(TrajectorySetpoint(0, position_ned=(9.0, 0.0, -5.0)), n=1)
    bus.publish(vehicle_control_mode, _mode(r.t + 1))
    r.step(None, n=2)
    lps = bus.latest(vehicle_local_position_setpoint)
    assert math.isnan(lps.x) and lps.vx == 0.0


def test_nan_yaw_follows_heading_and_latch_option(bus, params) -> None:
    r = _flying_rig(bus, params)
    r.step(TrajectorySetpoint(0, position_ned=(0.0, 0.0, -5.0)), n=1, heading=0.7)
    assert q_to_euler(bus.latest(vehicle_attitude_setpoint).q_d)[2] == pytest.approx(0.7)
    r.step(TrajectorySetpoint(0, position_ned=(0.0, 0.0, -5.0), yaw=0.2), n=1, heading=0.7)
    assert q_to_euler(bus.latest(vehicle_attitude_setpoint).q_d)[2] == pytest.approx(0.2)

    bus2 = type(bus)()
    r2 = _flying_rig(bus2, params, latch_nan_yaw=True)
    r2.step(TrajectorySetpoint(0, position_ned=(0.0, 0.0, -5.0)), n=1, heading=0.3)
    r2.step(TrajectorySetpoint(0, position_ned=(0.0, 0.0, -5.0)), n=1, heading=0.9)
    yaw = q_to_euler(bus2.latest(vehicle_attitude_setpoint).q_d)[2]
    assert yaw == pytest.approx(0.0)  # heading when yaw first became NaN (during spool-up)


def test_yawspeed_feedforward_published(bus, params) -> None:
    r = _flying_rig(bus, params)
    r.step(TrajectorySetpoint(0, position_ned=(0.0, 0.0, -5.0), yawspeed=0.4), n=1)
    assert bus.latest(vehicle_attitude_setpoint).yaw_sp_move_rate == 0.4


def test_lost_velocity_estimate_descends(bus, params) -> None:
    r = _flying_rig(bus, params)
    r.step(TrajectorySetpoint(0, position_ned=(0.0, 0.0, -5.0)), n=2, valid=False)
    lps = bus.latest(vehicle_local_position_setpoint)
    assert lps.acceleration[0] == 0.0 and lps.acceleration[2] == pytest.approx(0.3)
    assert r.thrust() < 0.5
