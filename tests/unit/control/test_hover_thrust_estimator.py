"""PX4's hover-thrust estimator: the 1-state filter, the module's gating, mc_pos_control's use."""

import math
import random

import pytest

from fcu.bus import Bus
from fcu.control.mc.control_math import ONE_G
from fcu.control.mc.hover_thrust_estimator import MulticopterHoverThrustEstimator, ZeroOrderHoverThrustEkf
from fcu.control.mc.hover_thrust_estimator_params import PARAMS as HTE_PARAMS
from fcu.control.mc.params import PARAMS as MC_PARAMS
from fcu.control.mc.position_control import PositionControl
from fcu.msg.actuators import ControlAllocatorStatus
from fcu.msg.estimate import VehicleAttitude, VehicleLocalPosition
from fcu.msg.offboard import VehicleThrustSetpoint
from fcu.msg.status import ArmingState, VehicleLandDetected, VehicleStatus
from fcu.msg.topics import (
    control_allocator_status,
    hover_thrust_estimate,
    vehicle_attitude,
    vehicle_land_detected,
    vehicle_local_position,
    vehicle_status,
    vehicle_thrust_setpoint,
)
from fcu.params import Parameters


def ekf(start: float = 0.6) -> ZeroOrderHoverThrustEkf:
    e = ZeroOrderHoverThrustEkf()
    e.set_hover_thrust(start)
    e.set_hover_thrust_std_dev(0.1)
    e.set_process_noise_std_dev(0.0036)
    e.hover_thr_min, e.hover_thr_max = 0.4, 0.8
    return e


def test_filter_converges_to_the_true_hover_thrust():
    e, rng = ekf(), random.Random(3)
    for _ in range(1000):  # 10 s at 100 Hz, thrust wandering around hover, noisy accel
        thrust = 0.73 + rng.uniform(-0.05, 0.05)
        e.predict(0.01)
        e.fuse_acc_z(ONE_G * thrust / 0.73 - ONE_G + rng.gauss(0.0, 0.5), thrust)
    assert e.hover_thr == pytest.approx(0.73, abs=0.01)
    assert e.state_var < 0.001
    assert 1.0 <= e.acc_var < 2.0  # learned from the residuals (true 0.25), limited to [1, 400]


def test_measurement_noise_is_learned_within_px4_limits():
    e = ekf()
    for _ in range(2000):
        e.predict(0.01)
        e.fuse_acc_z(ONE_G * 0.7 / 0.6 - ONE_G, 0.7)
    assert e.acc_var == 1.0  # lower limit
    assert e.hover_thr == pytest.approx(0.6, abs=1e-4)


def test_estimate_is_bounded_and_outliers_are_gated():
    e = ekf()
    for _ in range(3000):
        e.predict(0.01)
        e.fuse_acc_z(ONE_G * 0.5 / 0.95 - ONE_G, 0.5)  # true hover 0.95, beyond MPC_THR_HOVER + range
    assert e.hover_thr == 0.8
    e = ekf()
    e.predict(0.01)
    e.fuse_acc_z(50.0, 0.6)  # one wild sample: rejected
    assert e.hover_thr == 0.6 and e.innov_test_ratio > 1.0


def _rig():
    bus = Bus()
    params = Parameters([*MC_PARAMS, *HTE_PARAMS])
    params.set("MPC_THR_HOVER", 0.6)
    return bus, params, MulticopterHoverThrustEstimator(bus, params)


def _tick(bus, hte, t_us: int, thrust: float, true_hover: float, dist: float, landed=False, armed=True):
    state = ArmingState.ARMED if armed else ArmingState.DISARMED
    bus.publish(vehicle_status, VehicleStatus(t_us, arming_state=state))
    bus.publish(vehicle_land_detected, VehicleLandDetected(t_us, landed=landed))
    bus.publish(vehicle_attitude, VehicleAttitude(t_us, t_us))
    bus.publish(vehicle_thrust_setpoint, VehicleThrustSetpoint(t_us, t_us, (0.0, 0.0, -thrust)))
    bus.publish(control_allocator_status, ControlAllocatorStatus(t_us))
    az = -(ONE_G * thrust / true_hover - ONE_G)
    bus.publish(vehicle_local_position, VehicleLocalPosition(t_us, t_us, az=az, dist_bottom=dist))
    hte.update(t_us)


def test_module_estimates_in_the_air_and_becomes_valid_after_2_s():
    bus, params, hte = _rig()
    sub = bus.subscribe(hover_thrust_estimate)
    for k in range(100):  # on the ground: nothing
        _tick(bus, hte, 10_000 * (k + 1), 0.7, 0.73, 0.0)
    assert sub.update() is None
    first_valid_us = None
    for k in range(100, 1200):
        t = 10_000 * (k + 1)
        _tick(bus, hte, t, 0.73 + 0.03 * math.sin(k / 10), 0.73, 3.0)
        msg = sub.update()
        assert msg is not None and msg.timestamp_sample_us == t
        if msg.valid and first_valid_us is None:
            first_valid_us = t
    assert msg.hover_thrust == pytest.approx(0.73, abs=0.005)
    assert first_valid_us is not None and first_valid_us - 1_010_000 >= 2_000_000
    _tick(bus, hte, 12_020_000, 0.7, 0.73, 0.0, landed=True)  # landing invalidates once
    msg = sub.update()
    assert msg is not None and not msg.valid and math.isnan(msg.hover_thrust)
    _tick(bus, hte, 12_030_000, 0.7, 0.73, 0.0, landed=True)
    assert sub.update() is None
    assert hte.ekf.hover_thr == pytest.approx(0.73, abs=0.005)  # kept while armed
    _tick(bus, hte, 12_040_000, 0.0, 0.73, 0.0, landed=True, armed=False)
    assert hte.ekf.hover_thr == 0.6 and hte.ekf.state_var == pytest.approx(0.01)  # reset when disarmed


def test_stale_thrust_setpoint_is_not_fused():
    bus, params, hte = _rig()
    sub = bus.subscribe(hover_thrust_estimate)
    _tick(bus, hte, 10_000, 0.7, 0.73, 3.0)
    assert sub.update() is not None
    bus.publish(vehicle_thrust_setpoint, VehicleThrustSetpoint(10_000, 10_000, (0.0, 0.0, -0.7)))
    bus.publish(control_allocator_status, ControlAllocatorStatus(10_000))
    bus.publish(vehicle_local_position, VehicleLocalPosition(40_000, 40_000, dist_bottom=3.0))
    hte.update(40_000)
    assert sub.update() is None


def test_update_hover_thrust_keeps_the_thrust_of_the_current_setpoint():
    c = PositionControl()
    c.set_hover_thrust(0.6)
    c.set_state((0.0, 0.0, -5.0), (0.0, 0.0, 0.3), (0.0, 0.0, 0.0), 0.0)
    c.set_input_setpoint((math.nan,) * 3, (0.0, 0.0, -1.0), (math.nan,) * 3, 0.0, 0.0)
    c.update(0.0)
    before = c.thr_sp[2]
    c.update_hover_thrust(0.73)
    c.set_input_setpoint((math.nan,) * 3, (0.0, 0.0, -1.0), (math.nan,) * 3, 0.0, 0.0)
    c.update(0.0)
    assert c.hover_thrust == 0.73
    assert c.thr_sp[2] == pytest.approx(before, abs=1e-9)


def test_range_follows_mpc_thr_hover_and_never_reaches_zero():
    bus, params, hte = _rig()
    assert (hte.ekf.hover_thr_min, hte.ekf.hover_thr_max) == pytest.approx((0.4, 0.8))
    params.set("MPC_THR_HOVER", 0.2)
    params.set("HTE_THR_RANGE", 0.4)
    _tick(bus, hte, 10_000, 0.2, 0.2, 0.0)
    assert (hte.ekf.hover_thr_min, hte.ekf.hover_thr_max) == pytest.approx((0.1, 0.6))
