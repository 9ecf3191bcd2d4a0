"""Rate loop: signs, integrator, NaN handling, module gating."""

from __future__ import annotations

import math

import pytest

from fcu.control.mc.rate_control import MulticopterRateControl, RateControl
from fcu.msg.estimate import VehicleAngularVelocity
from fcu.msg.offboard import VehicleRatesSetpoint
from fcu.msg.status import VehicleControlMode, VehicleLandDetected
from fcu.msg.topics import (
    vehicle_angular_velocity,
    vehicle_control_mode,
    vehicle_land_detected,
    vehicle_rates_setpoint,
    vehicle_thrust_setpoint,
    vehicle_torque_setpoint,
)

Z = (0.0, 0.0, 0.0)


def test_positive_rate_error_gives_positive_torque_on_each_axis() -> None:
    rc = RateControl()
    for axis in range(3):
        sp = [0.0, 0.0, 0.0]
        sp[axis] = 1.0
        out = rc.update(Z, tuple(sp), Z, 0.0025, landed=False)
        assert out[axis] > 0.0
        assert all(abs(out[i]) < 1e-12 for i in range(3) if i != axis)
        rc.reset_integral()


def test_p_gain_value_and_d_on_measurement() -> None:
    rc = RateControl()
    out = rc.update(Z, (1.0, 0.0, 0.0), Z, 0.0025, landed=True)
    assert out[0] == pytest.approx(0.15)
    out = rc.update(Z, Z, (10.0, 0.0, 0.0), 0.0025, landed=True)
    assert out[0] == pytest.approx(-0.003 * 10.0)


def test_k_scales_p_i_d() -> None:
    rc = RateControl()
    rc.set_gains((0.15, 0.15, 0.2), (0.2, 0.2, 0.1), (0.003, 0.003, 0.0), Z, (2.0, 1.0, 1.0))
    assert rc.update(Z, (1.0, 0.0, 0.0), Z, 0.0025, True)[0] == pytest.approx(0.3)


def test_integrator_grows_and_is_limited() -> None:
    rc = RateControl()
    rc.integrator_limit = (0.3, 0.3, 0.3)
    for _ in range(4000):
        rc.update(Z, (1.0, -1.0, 1.0), Z, 0.0025, landed=False)
    assert rc.integral == pytest.approx([0.3, -0.3, 0.3])
    out = rc.update(Z, Z, Z, 0.0025, landed=False)
    assert out == pytest.approx((0.3, -0.3, 0.3))


def test_integrator_frozen_while_landed_and_saturated() -> None:
    rc = RateControl()
    rc.update(Z, (1.0, 1.0, 1.0), Z, 0.01, landed=True)
    assert rc.integral == [0.0, 0.0, 0.0]
    rc.set_saturation((True, False, False), (False, True, False))
    rc.update(Z, (1.0, -1.0, 1.0), Z, 0.01, landed=False)
    assert rc.integral[0] == 0.0 and rc.integral[1] == 0.0 and rc.integral[2] > 0.0
    rc.update(Z, (-1.0, 1.0, 0.0), Z, 0.01, landed=False)
    assert rc.integral[0] < 0.0 and rc.integral[1] > 0.0


def test_large_error_reduces_integration() -> None:
    rc = RateControl()
    rc.update(Z, (math.radians(400.0), 0.0, 0.0), Z, 0.01, landed=False)
    assert rc.integral[0] == 0.0


def _feed(bus, t_us: int, rates=Z, sp=None, armed=True, rates_enabled=True) -> None:
    bus.publish(vehicle_control_mode, VehicleControlMode(t_us, flag_armed=armed,
                                                         flag_control_rates_enabled=rates_enabled))
    bus.publish(vehicle_angular_velocity, VehicleAngularVelocity(t_us, t_us, rates))
    if sp is not None:
        bus.publish(vehicle_rates_setpoint, sp)


def test_module_nan_setpoint_holds_measured_rate(bus, params) -> None:
    m = MulticopterRateControl(bus, params)
    bus.publish(vehicle_land_detected, VehicleLandDetected(0, landed=False, maybe_landed=False))
    sp = VehicleRatesSetpoint(0, math.nan, 0.5, math.nan, (0.0, 0.0, -0.6))
    _feed(bus, 2500, rates=(0.7, 0.0, -0.3), sp=sp)
    m.update(2500)
    torque = bus.latest(vehicle_torque_setpoint).xyz
    assert torque[0] == pytest.approx(0.0)
    assert torque[1] == pytest.approx(0.15 * 0.5)
    assert torque[2] == pytest.approx(0.0)
    assert bus.latest(vehicle_thrust_setpoint).xyz == (0.0, 0.0, -0.6)


def test_module_yaw_torque_low_passed(bus, params) -> None:
    m = MulticopterRateControl(bus, params)
    _feed(bus, 2500, sp=VehicleRatesSetpoint(0, 0.0, 0.0, 1.0, (0.0, 0.0, -0.5)))
    m.update(2500)
    tz = bus.latest(vehicle_torque_setpoint).xyz[2]
    assert 0.0 < tz < 0.2 * 1.0 * 0.1
    for k in range(2, 800):
        _feed(bus, 2500 * k)
        m.update(2500 * k)
    assert bus.latest(vehicle_torque_setpoint).xyz[2] == pytest.approx(0.2, rel=1e-3)


def test_module_silent_when_rates_disabled_and_resets_when_disarmed(bus, params) -> None:
    m = MulticopterRateControl(bus, params)
    _feed(bus, 2500, sp=VehicleRatesSetpoint(0, 1.0, 0.0, 0.0), rates_enabled=False)
    m.update(2500)
    assert bus.latest(vehicle_torque_setpoint) is None
    bus.publish(vehicle_land_detected, VehicleLandDetected(0, landed=False, maybe_landed=False))
    for k in range(2, 50):
        _feed(bus, 2500 * k)
        m.update(2500 * k)
    assert m.control.integral[0] > 0.0
    before = m.control.integral[0]
    _feed(bus, 2500 * 60, armed=False)
    m.update(2500 * 60)
    # reset, then one integration step (dt clamped to 20 ms), as PX4
    assert m.control.integral[0] == pytest.approx(0.2 * 1.0 * 0.02 * (1 - (1 / math.radians(400.0)) ** 2))
    assert m.control.integral[0] < before


def test_module_runs_only_on_new_gyro_sample(bus, params) -> None:
    m = MulticopterRateControl(bus, params)
    _feed(bus, 2500, sp=VehicleRatesSetpoint(0, 1.0, 0.0, 0.0))
    m.update(2500)
    m.update(5000)
    assert bus.generation(vehicle_torque_setpoint) == 1


def test_module_rereads_params(bus, params) -> None:
    m = MulticopterRateControl(bus, params)
    params.set("MC_ROLLRATE_P", 0.3)
    _feed(bus, 2500, sp=VehicleRatesSetpoint(0, 1.0, 0.0, 0.0))
    m.update(2500)
    assert bus.latest(vehicle_torque_setpoint).xyz[0] == pytest.approx(0.3)
