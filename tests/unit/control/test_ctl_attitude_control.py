"""Attitude loop: error signs, yaw weighting, feed-forward, limits, module gating."""

from __future__ import annotations

import math

import pytest

from fcu.control.mc.attitude_control import AttitudeControl, MulticopterAttitudeControl
from fcu.control.mc.control_math import q_dcm_z, q_from_euler
from fcu.msg.estimate import VehicleAttitude
from fcu.msg.offboard import VehicleAttitudeSetpoint
from fcu.msg.status import VehicleControlMode
from fcu.msg.topics import (
    vehicle_attitude,
    vehicle_attitude_setpoint,
    vehicle_control_mode,
    vehicle_rates_setpoint,
)

LEVEL = (1.0, 0.0, 0.0, 0.0)


def _ctl() -> AttitudeControl:
    c = AttitudeControl()
    c.set_proportional_gain((4.0, 4.0, 2.8), 0.4)
    return c


def test_roll_error_gives_positive_roll_rate() -> None:
    c = _ctl()
    c.set_attitude_setpoint(q_from_euler(math.radians(10.0), 0.0, 0.0), 0.0)
    r = c.update(LEVEL)
    assert r[0] == pytest.approx(4.0 * 2.0 * math.sin(math.radians(5.0)), rel=1e-6)
    assert abs(r[1]) < 1e-9 and abs(r[2]) < 1e-9


def test_pitch_error_sign() -> None:
    c = _ctl()
    c.set_attitude_setpoint(q_from_euler(0.0, math.radians(-10.0), 0.0), 0.0)
    r = c.update(LEVEL)
    assert r[1] < 0.0 and abs(r[0]) < 1e-9


def test_pure_yaw_error_gives_yaw_p_times_error_for_small_angles() -> None:
    c = _ctl()
    c.set_attitude_setpoint(q_from_euler(0.0, 0.0, math.radians(5.0)), 0.0)
    r = c.update(LEVEL)
    # the weight divides out for small yaw errors: rate ≈ MC_YAW_P · error
    assert r[2] == pytest.approx(2.8 * math.radians(5.0), rel=0.01)


def test_yaw_weight_scales_the_heading_rotation() -> None:
    sp = q_from_euler(0.0, 0.0, math.radians(90.0))
    for w in (0.4, 1.0):
        c = AttitudeControl()
        c.set_proportional_gain((4.0, 4.0, 2.8), w)
        c.set_rate_limit((10.0, 10.0, 10.0))
        c.set_attitude_setpoint(sp, 0.0)
        r = c.update(LEVEL)
        # only the fraction w of the 90° heading rotation is used; the gain is divided by w
        assert r[2] == pytest.approx(2.0 * math.sin(w * math.radians(90.0) / 2.0) * 2.8 / w)


def test_tilt_is_corrected_first_with_combined_error() -> None:
    sp = q_from_euler(math.radians(20.0), 0.0, math.radians(90.0))
    c = _ctl()
    c.set_attitude_setpoint(sp, 0.0)
    r = c.update(LEVEL)
    # the tilt error (desired body z vs current) is corrected fully: rates around the
    # horizontal axis that turns z towards the setpoint's z, whatever the heading error
    zd = q_dcm_z(sp)
    axis = (-zd[1], zd[0])  # z × zd in the horizontal plane, body = world here
    assert r[0] * axis[0] + r[1] * axis[1] > 0.0
    tilt = math.acos(zd[2])
    assert math.hypot(r[0], r[1]) == pytest.approx(4.0 * 2.0 * math.sin(tilt / 2.0), rel=0.05)


def test_yaw_weight_zero_ignores_heading() -> None:
    c = AttitudeControl()
    c.set_proportional_gain((4.0, 4.0, 2.8), 0.0)
    c.set_attitude_setpoint(q_from_euler(0.0, 0.0, 1.0), 0.0)
    assert c.update(LEVEL) == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)


def test_yaw_feedforward_in_body_frame_and_rate_limit() -> None:
    c = _ctl()
    c.set_attitude_setpoint(LEVEL, 0.5)
    assert c.update(LEVEL) == pytest.approx((0.0, 0.0, 0.5), abs=1e-9)
    c.set_attitude_setpoint(q_from_euler(math.radians(170.0), 0.0, 0.0), 0.0)
    assert c.update(LEVEL)[0] == pytest.approx(math.radians(220.0))


def test_nan_setpoint_gives_nan_rates() -> None:
    c = _ctl()
    c.set_attitude_setpoint((math.nan, 0.0, 0.0, 0.0), 0.0)
    assert all(math.isnan(x) for x in c.update(LEVEL))


def test_module_passes_thrust_and_requires_attitude_flag(bus, params) -> None:
    m = MulticopterAttitudeControl(bus, params)
    bus.publish(vehicle_attitude_setpoint, VehicleAttitudeSetpoint(
        0, q_from_euler(math.radians(10.0), 0.0, 0.0), (0.0, 0.0, -0.55), 0.0))
    bus.publish(vehicle_control_mode, VehicleControlMode(0, flag_control_attitude_enabled=False))
    bus.publish(vehicle_attitude, VehicleAttitude(5000, 5000, LEVEL))
    m.update(5000)
    assert bus.latest(vehicle_rates_setpoint) is None
    bus.publish(vehicle_control_mode, VehicleControlMode(0, flag_control_attitude_enabled=True))
    bus.publish(vehicle_attitude, VehicleAttitude(10000, 10000, LEVEL))
    m.update(10000)
    out = bus.latest(vehicle_rates_setpoint)
    assert out.roll > 0.0 and out.thrust_body == (0.0, 0.0, -0.55)


def _reference_rates(q, qd, gain, w, ff):
    """The control law written plainly with quaternion products (for the inlined version)."""
    from fcu.control.mc.control_math import q_canonical, q_from_two_vectors, q_inv, q_mul, q_world_z_in_body
    red = q_from_two_vectors(q_dcm_z(q), q_dcm_z(qd))
    red = q_mul(red, q)
    mix = q_canonical(q_mul(q_inv(red), qd))
    qd2 = q_mul(red, (math.cos(w * math.acos(max(-1, min(1, mix[0])))), 0.0, 0.0,
                      math.sin(w * math.asin(max(-1, min(1, mix[3]))))))
    qe = q_canonical(q_mul(q_inv(q), qd2))
    z = q_world_z_in_body(q)
    return tuple(2.0 * qe[i + 1] * gain[i] + z[i] * ff for i in range(3))


def test_inlined_law_matches_reference() -> None:
    import random
    rng = random.Random(7)
    c = AttitudeControl()
    c.set_proportional_gain((4.0, 4.0, 2.8), 0.4)
    c.set_rate_limit((100.0, 100.0, 100.0))
    for _ in range(200):
        q = q_from_euler(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-3, 3))
        qd = q_from_euler(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-3, 3))
        ff = rng.uniform(-1, 1)
        c.set_attitude_setpoint(qd, ff)
        assert c.update(q) == pytest.approx(_reference_rates(q, qd, c.gain, 0.4, ff), abs=1e-9)
