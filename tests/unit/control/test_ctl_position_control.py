"""Position controller: NED signs, hover thrust, setpoint types, NaN semantics, limits."""

from __future__ import annotations

import math

import pytest

from fcu.control.mc.control_math import ONE_G, q_dcm_z, q_to_euler
from fcu.control.mc.position_control import PositionControl

NAN3 = (math.nan,) * 3
Z3 = (0.0, 0.0, 0.0)
DT = 0.01


def _ctl(state_pos=(0.0, 0.0, -5.0), state_vel=Z3, yaw=0.0) -> PositionControl:
    c = PositionControl()
    c.set_thrust_limits(0.12, 1.0)
    c.set_state(state_pos, state_vel, Z3, yaw)
    return c


def test_hover_zero_error_gives_hover_thrust_level() -> None:
    c = _ctl()
    c.set_input_setpoint((0.0, 0.0, -5.0), NAN3, NAN3, 0.0, math.nan)
    assert c.update(DT)
    q, thrust, yawrate = c.attitude_setpoint()
    assert thrust == pytest.approx((0.0, 0.0, -0.5))
    assert q_to_euler(q) == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)
    assert yawrate == 0.0


def test_position_error_north_tilts_forward_and_thrusts_north() -> None:
    c = _ctl()
    c.set_input_setpoint((2.0, 0.0, -5.0), NAN3, NAN3, 0.0, math.nan)
    assert c.update(DT)
    assert c.thr_sp[0] > 0.0 and abs(c.thr_sp[1]) < 1e-12
    q, thrust, _ = c.attitude_setpoint()
    roll, pitch, yaw = q_to_euler(q)
    assert pitch < 0.0 and abs(roll) < 1e-9 and abs(yaw) < 1e-9
    assert q_dcm_z(q)[0] < 0.0  # body z points backwards-down, thrust (−z) forwards
    assert thrust[2] < -0.5


def test_position_error_east_rolls_right() -> None:
    c = _ctl()
    c.set_input_setpoint((0.0, 2.0, -5.0), NAN3, NAN3, 0.0, math.nan)
    c.update(DT)
    roll, pitch, _ = q_to_euler(c.attitude_setpoint()[0])
    assert roll > 0.0 and abs(pitch) < 1e-9


def test_climb_setpoint_increases_thrust_and_velocity_limit() -> None:
    c = _ctl()
    c.set_input_setpoint((0.0, 0.0, -50.0), NAN3, NAN3, 0.0, math.nan)
    c.update(DT)
    assert c.vel_sp[2] == pytest.approx(-3.0)  # MPC_Z_VEL_MAX_UP
    assert c.attitude_setpoint()[1][2] < -0.5


def test_horizontal_velocity_limit() -> None:
    c = _ctl()
    c.set_input_setpoint((100.0, 0.0, -5.0), NAN3, NAN3, 0.0, math.nan)
    c.update(DT)
    assert c.vel_sp[0] == pytest.approx(12.0)


def test_velocity_only_setpoint() -> None:
    c = _ctl()
    c.set_input_setpoint(NAN3, (1.0, 0.0, 0.0), NAN3, math.nan, math.nan)
    assert c.update(DT)
    assert c.acc_sp[0] == pytest.approx(1.8)
    assert c.thr_sp[0] > 0.0
    assert c.vel_int[0] > 0.0


def test_velocity_feedforward_added_to_position_control() -> None:
    a = _ctl()
    a.set_input_setpoint((0.0, 0.0, -5.0), NAN3, NAN3, 0.0, math.nan)
    a.update(DT)
    b = _ctl()
    b.set_input_setpoint((0.0, 0.0, -5.0), (1.0, 0.0, 0.0), NAN3, 0.0, math.nan)
    b.update(DT)
    assert b.vel_sp[0] == pytest.approx(1.0) and a.vel_sp[0] == 0.0


def test_acceleration_only_setpoint() -> None:
    c = _ctl()
    c.set_input_setpoint(NAN3, NAN3, (1.0, 0.0, 0.0), math.nan, math.nan)
    assert c.update(DT)
    tilt = math.atan2(c.thr_sp[0], -c.thr_sp[2])
    assert tilt == pytest.approx(math.atan2(1.0, ONE_G), rel=1e-6)
    assert c.thr_sp[2] == pytest.approx(-0.5)  # decoupled: vertical thrust stays hover
    assert c.vel_int == [0.0, 0.0, 0.0]


def test_acceleration_coupled_tilt_when_decouple_off() -> None:
    c = _ctl()
    c.decouple = False
    c.set_input_setpoint(NAN3, NAN3, (1.0, 0.0, -2.0), math.nan, math.nan)
    c.update(DT)
    tilt = math.atan2(c.thr_sp[0], -c.thr_sp[2])
    assert tilt == pytest.approx(math.atan2(1.0, ONE_G + 2.0), rel=1e-6)


def test_tilt_limit() -> None:
    c = _ctl()
    c.set_tilt_limit(math.radians(45.0))
    c.set_input_setpoint(NAN3, NAN3, (30.0, 0.0, 0.0), math.nan, math.nan)
    c.update(DT)
    tilt = math.atan2(math.hypot(c.thr_sp[0], c.thr_sp[1]), -c.thr_sp[2])
    assert tilt == pytest.approx(math.radians(45.0), abs=1e-6)


def test_mixed_axes_position_xy_velocity_z() -> None:
    c = _ctl()
    c.set_input_setpoint((1.0, 0.0, math.nan), (math.nan, math.nan, -1.0), NAN3, 0.0, math.nan)
    assert c.update(DT)
    assert c.vel_sp[0] == pytest.approx(0.95) and c.vel_sp[2] == -1.0


def test_nan_axis_without_any_setpoint_is_invalid() -> None:
    c = _ctl()
    c.set_input_setpoint((1.0, 0.0, math.nan), NAN3, NAN3, 0.0, math.nan)
    assert not c.update(DT)
    c = _ctl()
    c.set_input_setpoint(NAN3, NAN3, NAN3, math.nan, math.nan)
    assert not c.update(DT)


def test_unpaired_xy_is_invalid() -> None:
    c = _ctl()
    c.set_input_setpoint((1.0, math.nan, -5.0), (math.nan, 0.0, math.nan), NAN3, 0.0, math.nan)
    assert not c.update(DT)


def test_missing_estimate_for_controlled_state_is_invalid() -> None:
    c = _ctl(state_pos=(math.nan, math.nan, -5.0))
    c.set_input_setpoint((1.0, 0.0, -5.0), NAN3, NAN3, 0.0, math.nan)
    assert not c.update(DT)


def test_nan_yaw_uses_current_heading_and_yawspeed_feedforward() -> None:
    c = _ctl(yaw=1.2)
    c.set_input_setpoint((0.0, 0.0, -5.0), NAN3, NAN3, math.nan, 0.3)
    c.update(DT)
    q, _, yawrate = c.attitude_setpoint()
    assert q_to_euler(q)[2] == pytest.approx(1.2)
    assert yawrate == 0.3


def test_vertical_integrator_anti_windup_at_min_thrust() -> None:
    c = _ctl(state_vel=(0.0, 0.0, -3.0))
    c.set_input_setpoint(NAN3, (0.0, 0.0, 3.0), NAN3, 0.0, math.nan)
    for _ in range(100):
        c.update(DT)
    # thrust at minimum with a positive (downward) error: no integration downwards
    assert c.thr_sp[2] == pytest.approx(-0.12)
    assert c.vel_int[2] == 0.0


def test_vertical_integral_limited_to_g() -> None:
    c = _ctl(state_vel=(0.0, 0.0, 0.2))
    c.set_thrust_limits(0.12, 1.0)
    c.set_input_setpoint(NAN3, (0.0, 0.0, 0.0), NAN3, 0.0, math.nan)
    for _ in range(10000):
        c.update(DT)
    assert abs(c.vel_int[2]) <= ONE_G + 1e-9


def test_horizontal_thrust_limited_by_max_thrust_with_vertical_priority() -> None:
    c = _ctl()
    c.set_tilt_limit(math.radians(89.0))
    c.set_input_setpoint(NAN3, NAN3, (50.0, 0.0, -30.0), math.nan, math.nan)
    c.update(DT)
    t = c.thr_sp
    assert math.sqrt(t[0] ** 2 + t[1] ** 2 + t[2] ** 2) == pytest.approx(1.0)
    assert math.hypot(t[0], t[1]) >= 0.3 - 1e-9  # MPC_THR_XY_MARG kept
