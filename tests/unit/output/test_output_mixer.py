"""PX4 mixer-module output logic (fcu.output.mixer)."""

from __future__ import annotations

import math

import pytest

from fcu.output.mixer import (
    INIT,
    OFF,
    ON,
    RAMP,
    UAVCAN_ESC_DISARMED,
    ArmState,
    ChannelConfig,
    OutputMixer,
    thrust_curve,
)
from fcu.output.params import PARAMS
from fcu.params.store import Parameters

NAN = float("nan")
ARMED = ArmState(armed=True)
DISARMED = ArmState()


def make(prefix="PWM_MAIN", funcs=(101, 102, 103, 104), **sets) -> tuple[OutputMixer, Parameters]:
    p = Parameters(PARAMS)
    for i, f in enumerate(funcs, 1):
        p.set(f"{prefix}_FUNC{i}", f)
    for k, v in sets.items():
        p.set(k, v)
    return OutputMixer(ChannelConfig.from_params(p, prefix), float(p["THR_MDL_FAC"])), p


def run(m: OutputMixer, motors, arm=ARMED, servos=None, rev=0, t0=0, seconds=0.6, dt=2500):
    out = None
    t = t0
    while t <= t0 + seconds * 1e6:
        out = m.update(t, motors, rev, servos, arm)
        t += dt
    return out, t


def test_px4_pwm_law_non_reversible():
    m, _ = make()
    out, _ = run(m, (0.0, 0.25, 0.5, 1.0))
    assert out[:4] == (1000.0, 1250.0, 1500.0, 2000.0)
    assert out[4:] == (1000.0,) * 4  # no function: disarmed value (the PWM driver sends no pulse)


def test_reversible_motor_maps_minus_one_to_one():
    m, _ = make()
    out, _ = run(m, (-1.0, 0.0, 1.0, -0.5), rev=0b1111)
    assert out[:4] == (1000.0, 1500.0, 2000.0, 1250.0)


def test_negative_on_non_reversible_is_nan_is_disarmed():
    m, _ = make(PWM_MAIN_DIS2=900)
    out, _ = run(m, (0.5, -0.2, -1e-9, NAN))
    assert out[:4] == (1500.0, 900.0, 1000.0, 1000.0)  # tiny negatives are 0 (epsilon), NaN → DIS


def test_uavcan_scaling_and_disarmed_sentinel():
    m, _ = make("UAVCAN_EC")
    out, _ = run(m, (0.0, 0.5, 1.0, NAN))
    assert [round(v) for v in out[:3]] == [1, 4096, 8191]
    assert out[3] == UAVCAN_ESC_DISARMED
    d = m.update(10**7, (0.5,) * 4, 0, None, DISARMED)
    assert d[:4] == (UAVCAN_ESC_DISARMED,) * 4 and m.stop_motors


def test_rev_bit_and_min_max_swap():
    m, _ = make(PWM_MAIN_REV=0b1)
    out, _ = run(m, (1.0, 1.0, 0.0, 0.0))
    assert out[0] == 1000.0 and out[1] == 2000.0  # channel 1 range reversed
    e, _ = make("UAVCAN_EC", UAVCAN_EC_MIN2=8000, UAVCAN_EC_MAX2=100)
    out, _ = run(e, (1.0, 1.0, 0.0, 0.0))
    assert e.config.minimum[1] == 100.0 and out[1] == 8000.0  # swapped, not reversed


def test_init_state_waits_50ms_then_ramp_blends_disarmed_to_min():
    m, _ = make(PWM_MAIN_DIS1=900)
    assert m.state == INIT
    assert m.update(0, (0.0,) * 4, 0, None, ARMED)[0] == 900.0
    assert m.update(49_000, (0.0,) * 4, 0, None, ARMED)[0] == 900.0
    m.update(50_000, (0.0,) * 4, 0, None, ARMED)
    assert m.state == OFF
    m.update(52_500, (0.0,) * 4, 0, None, ARMED)  # OFF → RAMP, ramp time starts here
    assert m.state == RAMP
    half = m.update(52_500 + 250_000, (0.0,) * 4, 0, None, ARMED)
    assert half[0] == pytest.approx(950.0)  # idle blends 900 → 1000
    full_cmd = m.update(52_500 + 250_000, (1.0,) * 4, 0, None, ARMED)
    assert full_cmd[0] == 2000.0
    m.update(52_500 + 500_000, (0.0,) * 4, 0, None, ARMED)
    assert m.state == ON
    m.update(10**6, (0.0,) * 4, 0, None, DISARMED)
    assert m.state == OFF  # re-arming ramps again, without the INIT wait


def test_dronecan_has_no_ramp():
    m, _ = make("UAVCAN_EC")
    run(m, (0.0,) * 4, seconds=0.06)
    assert m.state == ON


def test_failsafe_defaults_by_function():
    m, _ = make(funcs=(101, 201, 1, 2, 401), PWM_MAIN_FAIL6=1234, PWM_MAIN_FUNC6=202)
    run(m, (0.5,) * 4, servos=(0.3,) * 8)
    out = m.update(10**6, (0.5,) * 4, 0, (0.3,) * 8, ArmState(armed=True, termination=True))
    assert out[:6] == (1000.0, 1500.0, 1000.0, 2000.0, 2000.0, 1234.0)


def test_lockdown_wins_over_termination_and_kill_disarms():
    m, _ = make(PWM_MAIN_DIS1=950)
    run(m, (0.5,) * 4)
    out = m.update(10**6, (0.5,) * 4, 0, None, ArmState(armed=True, termination=True, lockdown=True))
    assert out[0] == 950.0 and m.stop_motors
    out = m.update(10**6 + 2500, (0.5,) * 4, 0, None, ArmState(armed=True, kill=True))
    assert out[:4] == (950.0, 1000.0, 1000.0, 1000.0) and m.stop_motors


def test_prearmed_servos_live_motors_not():
    m, _ = make(funcs=(101, 201))
    out = m.update(0, (0.5,) * 4, 0, (1.0,) * 8, ArmState(prearmed=True))
    assert out[0] == 1000.0 and out[1] == 2000.0


def test_function_change_waits_until_disarmed():
    m, p = make()
    run(m, (0.5,) * 4)
    p.set("PWM_MAIN_FUNC1", 0)
    p.set("PWM_MAIN_MAX2", 1900)
    m.set_config(ChannelConfig.from_params(p, "PWM_MAIN"), armed=True)
    out = m.update(10**6, (0.5,) * 4, 0, None, ARMED)
    assert m.config.functions[0] == 101 and out[0] == 1500.0
    assert out[1] == 1450.0  # limits apply at once
    m.update(10**6 + 2500, (0.5,) * 4, 0, None, DISARMED)
    assert m.config.functions[0] == 0


@pytest.mark.parametrize("fac,c,x", [(0.0, 0.25, 0.25), (1.0, 0.25, 0.5), (0.5, 0.0, 0.0),
                                     (1.0, -0.25, -0.5)])
def test_thrust_curve_inverts_model(fac, c, x):
    assert thrust_curve(c, fac) == pytest.approx(x)
    if fac > 0 and c > 0:
        assert fac * x * x + (1 - fac) * x == pytest.approx(c)


def test_thrust_curve_in_mixer():
    m, _ = make(THR_MDL_FAC=1.0)
    out, _ = run(m, (0.25,) * 4)
    assert out[0] == pytest.approx(1500.0)


def test_inf_and_out_of_range_clamped():
    m, _ = make()
    out, _ = run(m, (math.inf, 2.0, -math.inf, 0.5))
    assert out[:4] == (1000.0, 2000.0, 1000.0, 1500.0)


def test_params_declared_with_px4_defaults():
    by = {d.name: d for d in PARAMS}
    assert by["PWM_MAIN_DIS1"].default == 1000 and by["PWM_MAIN_MIN8"].default == 1000
    assert by["PWM_MAIN_MAX1"].default == 2000 and by["PWM_MAIN_FAIL3"].default == -1
    assert by["UAVCAN_EC_MIN1"].default == 1 and by["UAVCAN_EC_MAX1"].default == 8191
    assert "UAVCAN_EC_DIS1" not in by
    assert by["UAVCAN_SV_DIS1"].default == 500 and by["UAVCAN_NODE_ID"].default == 1
    assert all(len(d.name) <= 16 for d in PARAMS)
    with pytest.raises(ValueError):
        Parameters(PARAMS).set("PWM_MAIN_MIN1", 700)


def _test(t, func, value, action=1, timeout_ms=0):
    from fcu.msg.outputs import ActuatorTest

    return ActuatorTest(t, action, func, value, timeout_ms)


def test_actuator_test_spins_one_motor_while_disarmed_then_times_out():
    m, _ = make(PWM_MAIN_FUNC5=201)
    t = 1_000_000
    m.update(t, None, 0, None, DISARMED, [_test(t, 102, 0.5, timeout_ms=1000)])
    assert m.test.in_test_mode and not m.stop_motors
    out = None
    while t < 1_000_000 + 700_000:  # INIT 50 ms + ramp
        t += 2500
        out = m.update(t, None, 0, None, DISARMED)
    assert out[:5] == (1000.0, 1500.0, 1000.0, 1000.0, 1000.0)
    out = m.update(t + 2500, None, 0, None, DISARMED, [_test(t, 201, 1.0, timeout_ms=1000)])
    assert out[1] == 1500.0 and out[4] == 2000.0  # servo added to the test
    assert m.update(t + 900_000, None, 0, None, DISARMED)[4] == 2000.0
    out = m.update(t + 1_100_000, None, 0, None, DISARMED)  # past the last 1000 ms timeout
    assert not m.test.in_test_mode and out[:5] == (1000.0,) * 5 and m.stop_motors


def test_actuator_test_release_stale_and_kill():
    m, _ = make()
    t = 2_000_000
    m.update(t, None, 0, None, DISARMED, [_test(t - 200_000, 101, 1.0)])  # older than 100 ms
    assert not m.test.in_test_mode
    m.update(t, None, 0, None, DISARMED, [_test(t, 101, 1.0)])
    for k in range(300):
        out = m.update(t + k * 2500, None, 0, None, DISARMED)
    assert out[0] == 2000.0
    out = m.update(t + 800_000, None, 0, None, ArmState(kill=True))
    assert out[0] == 1000.0
    m.update(t + 802_500, None, 0, None, DISARMED, [_test(t + 802_500, 101, 0.0, action=0)])
    assert not m.test.in_test_mode


def test_actuator_test_ignored_while_armed():
    m, _ = make()
    run(m, (0.2,) * 4)
    out = m.update(10**6, (0.2,) * 4, 0, None, ARMED, [_test(10**6, 101, 1.0)])
    assert out[0] == 1200.0
