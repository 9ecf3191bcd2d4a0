"""rc_update: calibration, mapping, validity, signal loss, republish rules, switches."""

from __future__ import annotations

import pytest
from rc_helpers import CALIBRATED, make_params

from fcu.hysteresis import Hysteresis
from fcu.msg.manual import SOURCE_RC
from fcu.msg.rc import (
    RC_INPUT_SOURCE_MAVLINK,
    RC_INPUT_SOURCE_PX4FMU_SBUS,
    SWITCH_POS_NONE,
    SWITCH_POS_OFF,
    SWITCH_POS_ON,
    InputRc,
)
from fcu.rc.rc_update import RcUpdate, interpolate_nxy

PERIOD = 10_000


def rc(t: int, roll=1500, pitch=1500, thr=1000, yaw=1500, rest=(1000,) * 14, count=18,
       source=RC_INPUT_SOURCE_PX4FMU_SBUS, lost=False, failsafe=False) -> InputRc:
    vals = (roll, pitch, thr, yaw) + tuple(rest)
    return InputRc(timestamp_us=t, channel_count=count, values=vals[:18], rssi=255, rc_lost=lost,
                   rc_failsafe=failsafe, input_source=source, timestamp_last_signal_us=t)


def run(algo: RcUpdate, msgs):
    return [algo.update(m, m.timestamp_us) for m in msgs]


def stream(algo: RcUpdate, t0: int, n: int, **kw):
    return run(algo, [rc(t0 + i * PERIOD, **kw) for i in range(n)])


SETTLE = 15  # > 100 ms of good frames: past the signal-regain hysteresis


def last_manual(out):
    return [o.manual_control_input for o in out if o.manual_control_input is not None][-1]


def test_interpolate_nxy() -> None:
    xs, ys = (1000.0, 1490.0, 1510.0, 2000.0), (-1.0, 0.0, 0.0, 1.0)
    assert interpolate_nxy(900, xs, ys) == -1.0
    assert interpolate_nxy(1245, xs, ys) == pytest.approx(-0.5)
    assert interpolate_nxy(1500, xs, ys) == 0.0
    assert interpolate_nxy(1755, xs, ys) == pytest.approx(0.5)
    assert interpolate_nxy(2100, xs, ys) == 1.0


def test_sticks_calibrated_with_deadzone(params) -> None:
    algo = RcUpdate(params)
    out = stream(algo, 0, SETTLE, roll=2000, pitch=1000, thr=1500, yaw=1755)
    m = last_manual(out)
    assert m is not None and m.valid and m.data_source == SOURCE_RC
    assert (m.roll, m.pitch, m.throttle) == (1.0, -1.0, 0.0)
    assert m.yaw == pytest.approx((1755 - 1510) / 490)
    assert out[-1].rc_channels.channels[0] == 1.0


def test_deadzone_zero_and_reverse() -> None:
    algo = RcUpdate(make_params(**CALIBRATED, RC1_DZ=0.0, RC2_REV=-1))
    m = last_manual(stream(algo, 0, SETTLE, roll=1505, pitch=1750))
    assert m.roll == pytest.approx(5 / 500)
    assert m.pitch == pytest.approx(-(1750 - 1510) / 490)  # RC2_DZ default 10 µs, reversed


def test_throttle_trim_at_min_is_centred_as_px4() -> None:
    algo = RcUpdate(make_params(**CALIBRATED, RC3_TRIM=1000.0, RC3_DZ=0.0))
    assert algo.trim[2] == 1500
    assert last_manual(stream(algo, 0, SETTLE, thr=1000)).throttle == -1.0
    assert last_manual(stream(algo, 150_000, 3, thr=1750)).throttle == pytest.approx(0.5)


def test_uncalibrated_input_is_not_valid() -> None:
    algo = RcUpdate(make_params(RC_MAP_ROLL=1))  # RC_CHAN_CNT = 0
    m = last_manual(stream(algo, 0, SETTLE))
    assert not m.valid


def test_unmapped_stick_is_zero() -> None:
    algo = RcUpdate(make_params(RC_CHAN_CNT=8, RC_MAP_ROLL=1))
    m = last_manual(stream(algo, 0, SETTLE, thr=1000))
    assert m.throttle == 0.0 and m.valid


def test_first_message_and_unstable_source_publish_nothing(params) -> None:
    algo = RcUpdate(params)
    stream(algo, 0, SETTLE)
    out = run(algo, [rc(SETTLE * PERIOD, source=RC_INPUT_SOURCE_MAVLINK, roll=1600),
                     rc((SETTLE + 1) * PERIOD, roll=1700)])
    assert all(o.manual_control_input is None and o.rc_channels is not None for o in out)
    out = run(algo, [rc((SETTLE + 2) * PERIOD, roll=1800)])
    assert out[0].manual_control_input is not None


def test_very_first_message_publishes_no_manual_input(params) -> None:
    out = run(RcUpdate(params), [rc(0)])
    assert out[0].manual_control_input is None and out[0].rc_channels.signal_lost


def test_gap_longer_than_a_third_second_drops_sample(params) -> None:
    algo = RcUpdate(params)
    stream(algo, 0, SETTLE)
    t_last = (SETTLE - 1) * PERIOD
    out = run(algo, [rc(t_last + 340_000, roll=1600)])
    assert out[0].manual_control_input is None
    out = run(algo, [rc(t_last + 350_000, roll=1700)])
    assert out[0].manual_control_input is not None


def test_republish_only_on_change_or_300ms(params) -> None:
    algo = RcUpdate(params)
    out = stream(algo, 0, 40)  # constant sticks, 10 ms apart
    times = [i * PERIOD for i, o in enumerate(out) if o.manual_control_input is not None]
    assert times[0] == 100_000
    assert all(b - a > 300_000 for a, b in zip(times, times[1:], strict=False))
    out = run(algo, [rc(40 * PERIOD, roll=1600)])
    assert out[0].manual_control_input is not None


@pytest.mark.parametrize("kw", [{"lost": True}, {"failsafe": True}, {"count": 3}])
def test_signal_lost_conditions(params, kw) -> None:
    algo = RcUpdate(params)
    stream(algo, 0, SETTLE)
    out = stream(algo, SETTLE * PERIOD, 3, **kw)
    assert all(o.manual_control_input is None and o.rc_channels.signal_lost for o in out)


def test_regaining_signal_needs_100ms(params) -> None:
    algo = RcUpdate(params)
    out = stream(algo, 0, 15)
    first = next(i for i, o in enumerate(out) if not o.rc_channels.signal_lost)
    assert first * PERIOD == 100_000


def test_rc_fails_thr_on_throttle_channel() -> None:
    algo = RcUpdate(make_params(**CALIBRATED, RC_FAILS_THR=950))
    stream(algo, 0, 15, thr=1000)
    out = stream(algo, 150_000, 3, thr=900)
    assert all(o.rc_channels.signal_lost for o in out)


def test_hysteresis() -> None:
    h = Hysteresis(True, time_from_true_us=100)
    assert h.set_state_and_update(False, 0)
    assert h.set_state_and_update(False, 99)
    assert not h.set_state_and_update(False, 100)
    assert h.set_state_and_update(True, 101)


@pytest.mark.parametrize(("us", "slot"), [(1000, 1), (1100, 1), (1250, 2), (1420, 3), (1500, 4), (1580, 4),
                                          (1750, 5), (2000, 6)])
def test_mode_slot(us: int, slot: int) -> None:
    algo = RcUpdate(make_params(**CALIBRATED, RC_MAP_FLTMODE=5, RC5_DZ=0.0))
    rest = (us,) + (1000,) * 13
    out = stream(algo, 0, SETTLE, rest=rest)
    sw = [o.switches for o in out if o.switches is not None]
    assert sw and sw[-1].mode_slot == slot


def test_mode_slot_formula_points() -> None:
    algo = RcUpdate(make_params(RC_MAP_FLTMODE=5))
    for value, slot in ((-1.0, 1), (0.0, 4), (1.0, 6)):
        algo._channels[4] = value
        assert algo.mode_slot() == slot


def test_switches_need_two_agreeing_samples_and_publish_on_change(params) -> None:
    params.set("RC_MAP_KILL_SW", 6)
    algo = RcUpdate(params)
    out = stream(algo, 0, SETTLE)
    sw = [o.switches for o in out if o.switches is not None]
    assert sw[0].kill_switch == SWITCH_POS_OFF and sw[0].arm_switch == SWITCH_POS_NONE
    n = len(sw)
    out = stream(algo, SETTLE * PERIOD, 1, rest=(1000, 2000) + (1000,) * 12)
    assert out[0].switches is None  # first sample of a new position
    out = stream(algo, (SETTLE + 1) * PERIOD, 1, rest=(1000, 2000) + (1000,) * 12)
    assert out[0].switches.kill_switch == SWITCH_POS_ON
    assert out[0].switches.switch_changes == sw[-1].switch_changes + 1
    assert n >= 1


def test_malformed_inputs_never_crash(params) -> None:
    import random

    rng = random.Random(7)
    algo = RcUpdate(params)
    for k in range(300):
        n = rng.randrange(0, 25)
        vals = tuple(rng.choice((0, 65535, rng.randrange(0, 3000))) for _ in range(n))
        msg = InputRc(timestamp_us=k * 1000, channel_count=rng.randrange(-3, 40), values=vals,
                      rc_lost=rng.random() < 0.1, input_source=RC_INPUT_SOURCE_PX4FMU_SBUS,
                      timestamp_last_signal_us=k * 1000)
        out = algo.update(msg, k * 1000)
        assert all(-1.0 <= c <= 1.0 for c in out.rc_channels.channels)
        if out.manual_control_input is not None:
            m = out.manual_control_input
            assert all(-1.0 <= v <= 1.0 for v in (m.roll, m.pitch, m.yaw, m.throttle))
