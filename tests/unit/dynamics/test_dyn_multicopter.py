"""hil.dynamics.Multicopter: forces, moments and their signs, ground contact, factory."""

import math

import pytest

from fcu.params import Parameters, param_float, param_int
from hil.dynamics import (
    GENERIC_QUAD_X,
    GRAVITY,
    Multicopter,
    MulticopterConfig,
    Rotor,
    VehicleModel,
    multicopter_config_from_params,
    multicopter_from_params,
)
from hil.dynamics.multicopter import yaw_of
from hil.dynamics.params import PARAMS as SIH_PARAMS

DT = 0.0025


def run(m: Multicopter, cmds, seconds: float) -> None:
    for _ in range(round(seconds / DT)):
        m.step(cmds, DT)


def euler(q):
    w, x, y, z = q
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    return roll, pitch, yaw_of(q)


def airborne(z=-20.0, **cfg) -> Multicopter:
    m = Multicopter(MulticopterConfig(**cfg))
    m.reset((0.0, 0.0, z))
    return m


def test_is_a_vehicle_model():
    assert isinstance(Multicopter(), VehicleModel)


def test_hover_thrust_matches_sih_defaults():
    assert MulticopterConfig().hover_thrust() == pytest.approx(GRAVITY / 20.0)
    assert 0.48 < MulticopterConfig().hover_thrust() < 0.5


def test_free_fall_accelerates_at_g():
    m = airborne(drag_n_per_mps=0.0)
    m.step((), DT)
    assert m.accel_ned == pytest.approx((0.0, 0.0, GRAVITY))
    run(m, (), 1.0 - DT)
    assert m.velocity_ned[2] == pytest.approx(GRAVITY, rel=1e-9)
    assert m.specific_force_frd() == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)


def test_free_fall_with_drag_starts_at_g_then_slows():
    m = airborne()
    m.step((float("nan"),) * 4, DT)
    assert m.accel_ned[2] == pytest.approx(GRAVITY)
    run(m, (), 2.0)
    assert 0.0 < m.accel_ned[2] < GRAVITY * 0.5


@pytest.mark.parametrize("thrust", [0.0, 0.3, 0.48])
def test_resting_on_ground_neither_sinks_nor_bounces(thrust):
    m = Multicopter()
    m.reset()
    for _ in range(round(10.0 / DT)):
        m.step((thrust,) * 4, DT)
        assert m.position_ned == (0.0, 0.0, 0.0)
        assert m.velocity_ned == (0.0, 0.0, 0.0)
    assert m.on_ground
    assert m.rates_frd == (0.0, 0.0, 0.0)
    assert m.specific_force_frd() == pytest.approx((0.0, 0.0, -GRAVITY))


def test_hover_thrust_holds_altitude_open_loop():
    m = airborne(-10.0)
    h = m.config.hover_thrust()
    m.set_motor_outputs((h,) * 4)
    run(m, (h,) * 4, 5.0)
    assert m.position_ned[2] == pytest.approx(-10.0, abs=0.03)
    assert m.velocity_ned == pytest.approx((0.0, 0.0, 0.0), abs=0.01)
    assert m.rates_frd == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)


def test_lifts_off_when_thrust_exceeds_weight_and_lands_without_bounce():
    m = Multicopter()
    m.reset()
    run(m, (0.6,) * 4, 2.0)
    assert not m.on_ground
    assert m.position_ned[2] < -1.0
    run(m, (0.0,) * 4, 0.05)
    touched = False
    for _ in range(round(5.0 / DT)):
        m.step((0.3,) * 4, DT)
        z = m.position_ned[2]
        assert z <= 0.0
        if touched:
            assert z == 0.0, "bounced"
        if z == 0.0:
            assert m.velocity_ned[2] <= 0.0
        touched = touched or z == 0.0
    assert touched and m.on_ground and m.velocity_ned == (0.0, 0.0, 0.0)


def test_motor_lag_is_first_order_with_sih_tau():
    m = Multicopter()
    m.reset((0, 0, -5))
    n = round(0.05 / DT)
    for _ in range(n):
        m.step((1.0,) * 4, DT)
    assert m.motor_outputs[0] == pytest.approx(1.0 - math.exp(-1.0), rel=1e-9)


def test_commands_are_clamped_and_nan_stops():
    m = Multicopter()
    m.reset((0, 0, -5))
    m.set_motor_outputs((0.5,) * 4)
    m.step((float("nan"), -1.0, 7.0), DT)  # 4th missing
    u = m.motor_outputs
    a = 1.0 - math.exp(-DT / 0.05)
    assert u == pytest.approx((0.5 - a * 0.5, 0.5 - a * 0.5, 0.5 + a * 0.5, 0.5 - a * 0.5))


def test_bad_dt():
    m = Multicopter()
    m.step((), 0.0)
    assert m.time_s == 0.0
    with pytest.raises(ValueError):
        m.step((), -0.001)
    with pytest.raises(ValueError):
        m.step((), float("nan"))


def hover_with(delta: dict[int, float], seconds=0.3):
    m = airborne()
    h = m.config.hover_thrust()
    m.set_motor_outputs((h,) * 4)
    cmds = [h] * 4
    for i, d in delta.items():
        cmds[i] += d
    run(m, cmds, seconds)
    return m


def test_left_motors_up_rolls_right_wing_down():
    m = hover_with({1: 0.05, 2: 0.05, 0: -0.05, 3: -0.05})
    roll, pitch, yaw = euler(m.q)
    assert m.rates_frd[0] > 0.5 and roll > 0.05
    assert abs(pitch) < 1e-9 and abs(yaw) < 1e-9
    # right wing (body +y) points down: NED z component of body y axis > 0
    w, x, y, z = m.q
    assert 2 * (y * z + w * x) > 0.0
    assert m.velocity_ned[1] > 0.0  # and it slides right


def test_front_motors_up_pitches_nose_up():
    m = hover_with({0: 0.05, 2: 0.05, 1: -0.05, 3: -0.05})
    roll, pitch, _ = euler(m.q)
    assert m.rates_frd[1] > 0.5 and pitch > 0.05 and abs(roll) < 1e-9
    assert m.velocity_ned[0] < 0.0  # nose up accelerates backwards


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_yaw_reaction_follows_km_sign(sign):
    ccw_up = {0: 0.05, 1: 0.05, 2: -0.05, 3: -0.05}  # rotors 0, 1 have KM > 0
    if sign < 0:
        ccw_up = {i: -d for i, d in ccw_up.items()}
    m = hover_with(ccw_up, 0.5)
    assert math.copysign(1.0, m.rates_frd[2]) == sign
    assert math.copysign(1.0, yaw_of(m.q)) == sign
    assert abs(m.rates_frd[0]) < 1e-9 and abs(m.rates_frd[1]) < 1e-9
    assert m.position_ned[2] == pytest.approx(-20.0, abs=0.02)


def test_reversing_km_reverses_yaw():
    rotors = tuple(Rotor(r.position_frd, r.axis_frd, -r.km) for r in GENERIC_QUAD_X)
    m = Multicopter(MulticopterConfig(rotors=rotors))
    m.reset((0, 0, -20))
    run(m, (0.55, 0.55, 0.45, 0.45), 0.3)
    assert m.rates_frd[2] < -0.1


def test_gyroscopic_coupling_with_unequal_inertia():
    m = airborne(inertia=((0.01, 0, 0), (0, 0.02, 0), (0, 0, 0.04)), damping_nm_per_radps=0.0)
    m.rates_frd = (1.0, 1.0, 0.0)
    m.step((), DT)
    # Iz*wz' = -(wx*Iy*wy - wy*Ix*wx) = -(0.02 - 0.01)
    assert m.rates_frd[2] == pytest.approx(-0.01 / 0.04 * DT)


def test_ground_levels_attitude_and_keeps_yaw():
    m = Multicopter()
    m.reset(yaw=1.0)
    c, s = math.cos(0.15), math.sin(0.15)
    w, x, y, z = m.q
    m.q = (w * c - x * s, w * s + x * c, y * c + z * s, z * c - y * s)  # add a 0.3 rad roll
    m.step((0.0,) * 4, DT)
    roll, pitch, yaw = euler(m.q)
    assert roll == 0.0 and pitch == 0.0
    assert yaw == pytest.approx(1.0)


def test_reset_and_disturbance():
    m = Multicopter()
    m.reset((1.0, 2.0, -3.0), yaw=0.5)
    assert m.position_ned == (1.0, 2.0, -3.0) and not m.on_ground
    assert yaw_of(m.q) == pytest.approx(0.5)
    m.set_motor_outputs((m.config.hover_thrust(),) * 4)
    m.set_disturbance(force_ned=(2.0, 0.0, 0.0), torque_frd=(0.0, 0.0, 0.1))
    run(m, (m.config.hover_thrust(),) * 4, 0.5)
    assert m.velocity_ned[0] > 0.5
    assert m.rates_frd[2] > 0.5


def test_wind_drags_vehicle_along():
    m = airborne(wind_ne=(0.0, 5.0))
    m.set_motor_outputs((m.config.hover_thrust(),) * 4)
    run(m, (m.config.hover_thrust(),) * 4, 3.0)
    assert m.velocity_ned[1] > 3.0


def test_invalid_config():
    with pytest.raises(ValueError):
        MulticopterConfig(mass_kg=0.0)
    with pytest.raises(ValueError):
        MulticopterConfig(inertia=((0, 0, 0), (0, 1, 0), (0, 0, 1)))
    with pytest.raises(ValueError):
        MulticopterConfig(rotors=())


def ca_defs(count: int, rotors) -> list:
    defs = [param_int("CA_ROTOR_COUNT", count, 0, 12)]
    for i, r in enumerate(rotors):
        for axis, v in zip(("PX", "PY", "PZ"), r.position_frd, strict=True):
            defs.append(param_float(f"CA_ROTOR{i}_{axis}", v))
        for axis, v in zip(("AX", "AY", "AZ"), r.axis_frd, strict=True):
            defs.append(param_float(f"CA_ROTOR{i}_{axis}", v))
        defs.append(param_float(f"CA_ROTOR{i}_KM", r.km))
    return defs


def test_factory_reads_sih_and_ca_params_by_name():
    p = Parameters([*SIH_PARAMS, *ca_defs(4, GENERIC_QUAD_X)])
    cfg = multicopter_config_from_params(p)
    assert cfg == MulticopterConfig()
    p.set("SIH_MASS", 2.0)
    p.set("CA_ROTOR2_KM", 0.05)
    p.set("CA_ROTOR0_PY", 0.3)
    cfg = multicopter_config_from_params(p)
    assert cfg.mass_kg == 2.0 and cfg.rotors[2].km == 0.05 and cfg.rotors[0].position_frd[1] == 0.3
    assert cfg.hover_thrust() == pytest.approx(2 * GRAVITY / 20.0)
    m = multicopter_from_params(p)
    assert m.on_ground and m.num_rotors == 4


def test_factory_hexa_and_undeclared_defaults():
    hexa = tuple(Rotor((0.2 * math.cos(k * math.pi / 3), 0.2 * math.sin(k * math.pi / 3), 0.0),
                       km=0.05 if k % 2 else -0.05) for k in range(6))
    m = multicopter_from_params(Parameters([*SIH_PARAMS, *ca_defs(6, hexa)]))
    assert m.num_rotors == 6
    assert m.config.hover_thrust() == pytest.approx(GRAVITY / 30.0)
    assert multicopter_config_from_params(Parameters([])) == MulticopterConfig()


def test_factory_rejects_zero_rotors():
    with pytest.raises(ValueError, match="CA_ROTOR_COUNT"):
        multicopter_from_params(Parameters(ca_defs(0, [])))


def test_forward_thruster_pushes_along_body_x_rotated_by_yaw():
    rotors = (*GENERIC_QUAD_X, Rotor((0.0, 0.0, 0.0), (2.0, 0.0, 0.0), 0.0))
    m = Multicopter(MulticopterConfig(rotors=rotors, drag_n_per_mps=0.0))
    m.reset((0.0, 0.0, -20.0), yaw=math.pi / 2)  # facing east
    h = GRAVITY / 20.0
    m.set_motor_outputs((h, h, h, h, 0.2))
    m.step((h, h, h, h, 0.2), DT)
    assert m.accel_ned == pytest.approx((0.0, 0.2 * 5.0, 0.0), abs=1e-9)
    assert m.rates_frd == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)


def test_reset_rejects_non_finite():
    m = Multicopter()
    with pytest.raises(ValueError):
        m.reset((0.0, float("nan"), 0.0))
    with pytest.raises(ValueError):
        m.reset(yaw=float("inf"))


def _reference_rotor_sum(m: Multicopter, cmds, alpha: float) -> tuple[float, ...]:
    """The rotor lag and force/moment sums written as a plain loop (what step unrolls)."""
    sums = [0.0] * 6
    for i, coef in enumerate(m._coef):
        c = cmds[i] if i < len(cmds) else 0.0
        c = 0.0 if not c > 0.0 else min(c, 1.0)
        m._u[i] += alpha * (c - m._u[i])
        for k in range(6):
            sums[k] += coef[k] * m._u[i]
    return tuple(sums)


@pytest.mark.parametrize("axis", [(0.0, 0.0, -1.0), (0.2, -0.1, -1.0)])
def test_unrolled_rotor_sum_matches_the_loop(axis):
    rotors = tuple(Rotor(r.position_frd, axis, r.km) for r in GENERIC_QUAD_X)
    a, b = Multicopter(MulticopterConfig(rotors=rotors)), Multicopter(MulticopterConfig(rotors=rotors))
    cmds = (0.3, 1.7, math.nan, -0.2, 0.9)
    for _ in range(5):
        got = a._rotor_sum(cmds, a._u, 0.05)
        want = _reference_rotor_sum(b, cmds, 0.05)
        cols = (2, 3, 4, 5) if a._upright else range(6)
        assert got == tuple(want[k] for k in cols)
        assert a._u == b._u
    assert a._upright == (axis == (0.0, 0.0, -1.0))


def test_diagonal_inertia_shortcut_matches_the_full_product():
    a, b = Multicopter(), Multicopter()
    assert a._diagonal
    b._diagonal = False
    for m in (a, b):
        m.reset((0.0, 0.0, -10.0))
        m.set_motor_outputs([0.5] * 4)
    for k in range(400):
        cmds = (0.55, 0.45 + 0.0005 * k, 0.6, 0.4)
        a.step(cmds, DT)
        b.step(cmds, DT)
    assert a.rates_frd == b.rates_frd and a.q == b.q and a.position_ned == b.position_ned
    assert abs(a.rates_frd[2]) > 0.1  # the gyroscopic and yaw terms were exercised
