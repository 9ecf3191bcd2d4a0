"""TECS (fcu.control.fw.tecs) on a point-mass energy model: altitude and airspeed steps converge,
underspeed protection, limits, height-rate mode, gliding, airspeed-less flight, resets."""

from __future__ import annotations

import math

import pytest

from fcu.control.fw.params import PARAMS as FW_PARAMS
from fcu.control.fw.tecs import TECS, TECS_MODE_NORMAL, TECS_MODE_UNDERSPEED, airspeed_filter_gains
from fcu.params import Parameters

G = 9.80665
DT = 0.02
NAN = math.nan


class PointMass:
    """Longitudinal point mass: pitch follows its setpoint (0.3 s lag), the flight-path angle
    follows pitch (0.5 s lag, zero angle of attack at trim); thrust = throttle·a_max, drag ∝ V²
    so that FW_THR_TRIM 0.6 flies level at 15 m/s and full throttle climbs ≈ FW_T_CLMB_MAX."""

    def __init__(self, h: float = 100.0, v: float = 15.0) -> None:
        self.h, self.v, self.gamma, self.theta = h, v, 0.0, 0.0
        self.a_max = 8.17
        self.accel_x = 0.0

    @property
    def climb_rate(self) -> float:
        return self.v * math.sin(self.gamma)

    def step(self, pitch_sp: float, throttle: float) -> None:
        self.theta += (pitch_sp - self.theta) * DT / 0.3
        self.gamma += (self.theta - self.gamma) * DT / 0.5
        drag = 0.6 * self.a_max * (self.v / 15.0) ** 2
        self.accel_x = throttle * self.a_max - drag - G * math.sin(self.gamma)
        self.v += self.accel_x * DT
        self.h += self.v * math.sin(self.gamma) * DT


@pytest.fixture
def params() -> Parameters:
    return Parameters(FW_PARAMS)


def fly(tecs: TECS, m: PointMass, seconds: float, alt_sp: float, eas_sp: float, rate_sp: float = NAN,
        eas: float | None = None, **kw) -> dict[str, list[float]]:
    log: dict[str, list[float]] = {"h": [], "v": [], "pitch": [], "thr": []}
    for _ in range(int(round(seconds / DT))):
        pitch, thr = tecs.update(DT, m.h, alt_sp, rate_sp, m.climb_rate, m.v if eas is None else eas, eas_sp,
                                 m.theta, speed_deriv_forward_m_s2=m.accel_x, **kw)
        m.step(pitch, thr)
        for k, x in (("h", m.h), ("v", m.v), ("pitch", pitch), ("thr", thr)):
            log[k].append(x)
    return log


def test_level_flight_at_trim_stays_at_trim(params) -> None:
    t, m = TECS(params), PointMass()
    log = fly(t, m, 20.0, 100.0, 15.0)
    assert max(abs(h - 100.0) for h in log["h"]) < 1e-6
    assert log["thr"][-1] == pytest.approx(0.6)
    assert t.mode == TECS_MODE_NORMAL and t.underspeed_ratio == 0.0


def test_climb_step_converges_with_airspeed_held(params) -> None:
    t, m = TECS(params), PointMass()
    fly(t, m, 5.0, 100.0, 15.0)
    log = fly(t, m, 60.0, 130.0, 15.0)
    assert m.h == pytest.approx(130.0, abs=0.5)
    assert m.v == pytest.approx(15.0, abs=0.3)
    assert min(log["v"]) > 14.0 and max(log["v"]) < 16.0
    assert max(log["h"]) < 131.0  # no overshoot worth the name
    # the reference model climbs at FW_T_CLMB_R_SP (3 m/s): 30 m take at least 10 s
    assert log["h"][int(10.0 / DT)] < 130.0
    assert max(log["thr"]) > 0.7  # the climb is paid with throttle


def test_descent_step_converges(params) -> None:
    t, m = TECS(params), PointMass()
    fly(t, m, 5.0, 100.0, 15.0)
    log = fly(t, m, 90.0, 60.0, 15.0)
    assert m.h == pytest.approx(60.0, abs=0.5)
    assert m.v == pytest.approx(15.0, abs=0.3)
    assert min(log["thr"]) < 0.5
    # FW_T_SINK_R_SP 2 m/s: 40 m take at least 20 s
    assert log["h"][int(19.0 / DT)] > 60.5


def test_airspeed_step_converges_at_constant_altitude(params) -> None:
    t, m = TECS(params), PointMass()
    fly(t, m, 5.0, 100.0, 15.0)
    log = fly(t, m, 120.0, 100.0, 18.0)
    assert m.v == pytest.approx(18.0, abs=0.3)
    assert m.h == pytest.approx(100.0, abs=1.0)
    assert min(log["h"]) > 98.0
    assert log["thr"][-1] == pytest.approx(0.6 * (18.0 / 15.0) ** 2, abs=0.03)


def test_airspeed_setpoint_limited_to_min_max(params) -> None:
    t, m = TECS(params), PointMass()
    fly(t, m, 1.0, 100.0, 40.0)
    assert t.true_airspeed_setpoint_m_s == pytest.approx(params["FW_AIRSPD_MAX"])
    fly(t, m, 1.0, 100.0, 2.0)
    assert t.true_airspeed_setpoint_m_s == pytest.approx(params["FW_AIRSPD_MIN"])
    fly(t, m, 1.0, 100.0, 16.0, eas_to_tas=1.1)
    assert t.true_airspeed_setpoint_m_s == pytest.approx(17.6)


def _hold_airspeed(t: TECS, seconds: float, eas: float, alt_sp: float, **kw) -> tuple[float, float]:
    out = (0.0, 0.0)
    for _ in range(int(round(seconds / DT))):
        out = t.update(DT, 100.0, alt_sp, NAN, 0.0, eas, 15.0, 0.0, **kw)
    return out


def test_underspeed_gives_full_throttle_and_trades_height_for_speed(params) -> None:
    t = TECS(params)
    _hold_airspeed(t, 2.0, 15.0, 100.0)
    # TAS below FW_AIRSPD_MIN − 2 × 15 % of FW_AIRSPD_TRIM (5.5 m/s): fully undersped
    pitch, thr = _hold_airspeed(t, 8.0, 5.0, 120.0)
    assert t.underspeed_ratio == pytest.approx(1.0)
    assert t.mode == TECS_MODE_UNDERSPEED
    assert thr == pytest.approx(params["FW_THR_MAX"])
    assert pitch < 0.0  # nose down despite the altitude demand above
    _hold_airspeed(t, 8.0, 6.5, 120.0)  # between fully (5.5) and starting (7.75) to underspeed
    assert 0.0 < t.underspeed_ratio < 1.0
    _hold_airspeed(t, 8.0, 15.0, 120.0)
    assert t.mode == TECS_MODE_NORMAL and t.underspeed_ratio == 0.0


def test_underspeed_detection_can_be_disabled(params) -> None:
    t, m = TECS(params), PointMass(v=15.0)
    fly(t, m, 2.0, 100.0, 15.0)
    _hold_airspeed(t, 8.0, 5.0, 120.0, underspeed_detection=False)
    assert t.underspeed_ratio == 0.0 and t.mode == TECS_MODE_NORMAL


def test_outputs_respect_limits(params) -> None:
    t, m = TECS(params), PointMass()
    kw = dict(throttle_min=0.2, throttle_max=0.8, pitch_min_rad=math.radians(-10.0),
              pitch_max_rad=math.radians(12.0))
    up = fly(t, m, 30.0, 400.0, 15.0, **kw)
    down = fly(t, m, 60.0, 0.0, 15.0, **kw)
    for log in (up, down):
        assert all(0.2 - 1e-9 <= x <= 0.8 + 1e-9 for x in log["thr"])
        assert all(math.radians(-10.0) - 1e-9 <= x <= math.radians(12.0) + 1e-9 for x in log["pitch"])
    assert max(up["thr"]) == pytest.approx(0.8)
    assert min(down["thr"]) < 0.45


def test_pitch_rate_limited_by_vertical_acceleration(params) -> None:
    t, m = TECS(params), PointMass()
    log = fly(t, m, 2.0, 100.0, 15.0, rate_sp=5.0)
    steps = [abs(b - a) for a, b in zip(log["pitch"], log["pitch"][1:], strict=False)]
    assert max(steps) <= DT * params["FW_T_VERT_ACC"] / 15.0 * 1.1


def test_height_rate_setpoint_flies_that_rate_then_locks(params) -> None:
    t, m = TECS(params), PointMass()
    fly(t, m, 2.0, NAN, 15.0, rate_sp=0.0)
    fly(t, m, 25.0, NAN, 15.0, rate_sp=2.0)
    assert m.climb_rate == pytest.approx(2.0, abs=0.2)
    fly(t, m, 40.0, NAN, 15.0, rate_sp=0.0)
    h_locked = t.altitude_reference_m
    fly(t, m, 20.0, NAN, 15.0, rate_sp=0.0)
    assert m.h == pytest.approx(h_locked, abs=0.5)
    assert abs(m.climb_rate) < 0.1


def test_gliding_keeps_airspeed_with_throttle_off(params) -> None:
    t, m = TECS(params), PointMass()
    fly(t, m, 2.0, 100.0, 15.0)
    # this model glides at 30° (drag = half its weight at 15 m/s): widen the pitch limit
    log = fly(t, m, 60.0, 100.0, 15.0, gliding=True, throttle_min=0.0, pitch_min_rad=math.radians(-45.0))
    assert all(x == 0.0 for x in log["thr"])
    assert m.v == pytest.approx(15.0, abs=1.0)
    assert log["v"][-1] > log["v"][int(40.0 / DT)] > log["v"][int(20.0 / DT)]  # the pitch loop closes in
    assert m.h < 60.0  # it sinks rather than slowing down
    assert t.pitch_integrator < -0.1
    fly(t, m, DT, 100.0, 15.0)  # leaving the glide clears the pitch integrator (PX4's fast-descend ramp)
    assert abs(t.pitch_integrator) < 1e-3


def test_airspeed_less_mode_controls_height_with_pitch(params) -> None:
    t, m = TECS(params), PointMass()
    fly(t, m, 2.0, 100.0, 15.0, eas=NAN)
    fly(t, m, 60.0, 110.0, 15.0, eas=NAN)
    assert m.h == pytest.approx(110.0, abs=1.0)
    assert t.true_airspeed_filtered_m_s == pytest.approx(params["FW_AIRSPD_TRIM"])
    assert t.throttle_integrator == 0.0


def test_dt_handling(params) -> None:
    t, m = TECS(params), PointMass()
    fly(t, m, 2.0, 100.0, 15.0)
    before = t.update(DT, m.h, 150.0, NAN, 0.0, 15.0, 15.0, 0.0)
    assert t.update(0.0005, m.h, 150.0, NAN, 0.0, 15.0, 15.0, 0.0) == before
    t.update(2.0, 120.0, 150.0, NAN, 0.0, 15.0, 15.0, 0.0)  # long gap: re-initialised here
    assert t.altitude_reference_m == 120.0 and t.pitch_integrator == 0.0


def test_airspeed_filter_gains_solve_the_riccati_equation() -> None:
    sv, sa, sq = 0.2, 0.3, 0.1
    k00, k01, k10, k11 = airspeed_filter_gains(sv, sa, sq)
    rv, ra, q = sv * sv, sa * sa, sq * sq
    p00, p01, p11 = k00 * rv, k01 * ra, k11 * ra
    assert k10 * rv == pytest.approx(p01, rel=1e-6)
    assert 2.0 * p01 == pytest.approx(p00 * p00 / rv + p01 * p01 / ra, rel=1e-5)
    assert p11 == pytest.approx(p00 * p01 / rv + p01 * p11 / ra, rel=1e-5)
    assert q == pytest.approx(p01 * p01 / rv + p11 * p11 / ra, rel=1e-5)
