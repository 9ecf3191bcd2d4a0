"""manual_control: COM_RC_IN_MODE selection, COM_RC_LOSS_T, MovingDiff / sticks_moving, module."""

from __future__ import annotations

import math

import pytest
from rc_helpers import make_params

from fcu.bus import Bus
from fcu.msg.manual import SOURCE_MAVLINK_0, SOURCE_RC, ManualControlSetpoint
from fcu.msg.topics import manual_control_input, manual_control_setpoint
from fcu.rc.manual_control import ManualControl, ManualControlSelector, MovingDiff
from fcu.rc.modules import ManualControlModule

M0, M1 = SOURCE_MAVLINK_0, SOURCE_MAVLINK_0 + 1


def sample(source: int, t: int, valid: bool = True, roll: float = 0.0,
           throttle: float = 0.0) -> ManualControlSetpoint:
    return ManualControlSetpoint(timestamp_us=t, timestamp_sample_us=t, valid=valid, data_source=source,
                                 roll=roll, throttle=throttle)


def chosen(sel: ManualControlSelector) -> int | None:
    return sel.setpoint.data_source if sel.setpoint.valid else None


def feed(sel: ManualControlSelector, t: int, *sources: int) -> None:
    for s in sources:
        sel.update_with_sample(t, sample(s, t), 0)


@pytest.mark.parametrize(("mode", "sources", "expected"), [
    (0, (M0, SOURCE_RC), SOURCE_RC),
    (0, (M0,), None),
    (1, (SOURCE_RC, M0), M0),
    (1, (SOURCE_RC,), None),
    (2, (M0, SOURCE_RC), M0),
    (2, (SOURCE_RC, M0), SOURCE_RC),
    (3, (M0, SOURCE_RC), M0),
    (4, (SOURCE_RC, M0), None),
    (5, (M0, SOURCE_RC), SOURCE_RC),
    (6, (SOURCE_RC, M0), M0),
    (7, (M0, M1, SOURCE_RC), SOURCE_RC),
    (8, (SOURCE_RC, M0, M1), M1),
])
def test_selection_after_two_rounds(mode: int, sources: tuple[int, ...], expected: int | None) -> None:
    sel = ManualControlSelector(mode, 500_000)
    feed(sel, 0, *sources)
    feed(sel, 20_000, *sources)
    feed(sel, 40_000, *sources)
    assert chosen(sel) == expected


def test_mode2_falls_back_only_when_current_times_out() -> None:
    sel = ManualControlSelector(2, 500_000)
    feed(sel, 0, SOURCE_RC, M0)
    for t in range(20_000, 600_000, 20_000):
        feed(sel, t, M0)  # RC silent
        if t < 500_000:
            assert chosen(sel) == SOURCE_RC
    assert chosen(sel) == M0
    feed(sel, 620_000, SOURCE_RC, M0)
    assert chosen(sel) == M0  # no switch back while MAVLink is alive


def test_mode3_keeps_first_source_for_ever() -> None:
    sel = ManualControlSelector(3, 500_000)
    feed(sel, 0, M0)
    for t in range(20_000, 2_000_000, 20_000):
        feed(sel, t, SOURCE_RC)
    assert chosen(sel) is None and sel.first_valid_source == M0
    feed(sel, 2_000_000, M0)
    assert chosen(sel) == M0


def test_mode5_rc_priority_takes_back_over_from_mavlink() -> None:
    sel = ManualControlSelector(5, 500_000)
    feed(sel, 0, M0)
    assert chosen(sel) == M0
    feed(sel, 20_000, SOURCE_RC)   # RC appears: MAVLink no longer usable
    feed(sel, 40_000, M0)          # chosen (MAVLink) is dropped on this update
    feed(sel, 60_000, SOURCE_RC)
    assert chosen(sel) == SOURCE_RC


def test_invalid_samples_are_never_chosen() -> None:
    sel = ManualControlSelector(2, 500_000)
    sel.update_with_sample(0, sample(SOURCE_RC, 0, valid=False), 0)
    assert chosen(sel) is None


def test_loss_exactly_after_com_rc_loss_t() -> None:
    sel = ManualControlSelector(3, 500_000)
    feed(sel, 1_000_000, SOURCE_RC)
    sel.update_validity(1_499_999)
    assert sel.setpoint.valid
    sel.update_validity(1_500_000)
    assert not sel.setpoint.valid and sel.instance == -1


def test_stale_sample_rejected() -> None:
    sel = ManualControlSelector(3, 500_000)
    sel.update_with_sample(2_000_000, sample(SOURCE_RC, 1_400_000), 0)
    assert not sel.setpoint.valid


def test_moving_diff_filter() -> None:
    d = MovingDiff()
    assert d.update(0.5, 0.02) == 0.0  # first sample
    v = d.update(0.51, 0.02)
    assert v == pytest.approx(0.02 / 0.12 * 0.5)
    assert math.isnan(d.update(float("nan"), 0.02))
    assert math.isnan(d.update(0.6, 0.0))
    d.reset()
    assert d.update(1.0, 0.02) == 0.0


@pytest.mark.parametrize(("rate", "moving"), [(0.35, True), (0.25, False), (-0.35, True)])
def test_sticks_moving_threshold_is_a_rate(rate: float, moving: bool) -> None:
    mc = ManualControl(3, 500_000, 30.0)
    flags = []
    for k in range(60):
        t = k * 20_000
        out = mc.process(t, [(0, sample(SOURCE_RC, t, roll=rate * t * 1e-6))])
        flags.append(out.sticks_moving)
    assert flags[-1] is moving
    assert flags[0] is False


def test_large_constant_deflection_is_not_moving() -> None:
    mc = ManualControl(3, 500_000, 30.0)
    outs = [mc.process(t, [(0, sample(SOURCE_RC, t, roll=0.9))]) for t in range(0, 400_000, 20_000)]
    assert not any(o.sticks_moving for o in outs)


def test_process_publishes_invalid_once() -> None:
    mc = ManualControl(3, 500_000, 30.0)
    assert mc.process(0, []).valid is False
    assert mc.process(200_000, []) is None
    assert mc.process(220_000, [(0, sample(SOURCE_RC, 220_000))]).valid
    assert mc.process(800_000, []).valid is False
    assert mc.process(1_000_000, []) is None


def _run_module(mod: ManualControlModule, bus: Bus, t0: int, t1: int, step: int, source=None, z=None):
    sub = bus.subscribe(manual_control_setpoint)
    sub.get()
    out = []
    for t in range(t0, t1, step):
        if source is not None and t % 20_000 == 0 and t > 0:
            bus.publish(manual_control_input, sample(source, t, throttle=z if z is not None else 0.0))
        mod.update(t)
        m = sub.update()
        if m is not None:
            out.append((t, m))
    return out


def test_module_timeout_and_reschedule() -> None:
    bus = Bus()
    mod = ManualControlModule(bus, make_params(COM_RC_LOSS_T=0.5), rate_hz=100)
    out = _run_module(mod, bus, 0, 1_000_000, 10_000, source=M0)
    assert out[0] == (0, out[0][1]) and not out[0][1].valid
    first_valid = next(t for t, m in out if m.valid)
    assert first_valid == 200_000  # PX4 runs every 200 ms until a source is chosen
    valid_times = [t for t, m in out if m.valid]
    assert all(b - a == 20_000 for a, b in zip(valid_times, valid_times[1:], strict=False))
    lost = _run_module(mod, bus, 1_000_000, 2_000_000, 10_000)
    t_invalid = next(t for t, m in lost if not m.valid)
    assert 980_000 + 500_000 <= t_invalid <= 980_000 + 500_000 + 200_000
    assert sum(1 for _, m in lost if not m.valid) == 1


def test_module_reads_params_and_rejects_slow_rate() -> None:
    bus = Bus()
    p = make_params(COM_RC_IN_MODE=0)
    mod = ManualControlModule(bus, p)
    assert mod.algo.selector.rc_in_mode == 0
    p.set("COM_RC_IN_MODE", 1)
    mod.update(0)
    assert mod.algo.selector.rc_in_mode == 1
    with pytest.raises(ValueError):
        ManualControlModule(bus, p, rate_hz=10)
