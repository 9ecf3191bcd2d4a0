"""One contract, every output driver: what reaches the wire, NaN, disarm, kill, termination,
stall (watchdog), arming refusal, close."""

from __future__ import annotations

import time

import pytest

from tests.contract.conftest import TICK_US

NAN = float("nan")
ARM_TICKS = 240  # 0.6 s: INIT (50 ms) + the 500 ms PWM ramp


def _close(rig, got, want):
    assert len(got) == len(want)
    for g, w in zip(got, want, strict=True):
        assert abs(g - w) <= rig.tol, (rig.kind, got, want)


def test_starts_disarmed(make_rig):
    rig = make_rig()
    rig.start()
    rig.tick((0.5, 0.5, 0.5, 0.5), armed=False, n=3)
    _close(rig, rig.read(), (rig.disarmed,) * 4)


def test_commands_reach_the_wire_with_px4_scaling(make_rig):
    rig = make_rig()
    rig.start()
    u = (0.0, 0.25, 0.5, 1.0)
    rig.tick(u, n=ARM_TICKS)
    _close(rig, rig.read(), tuple(rig.expect(x) for x in u))
    assert rig.driver.stats.errors == 0


def test_nan_and_negative_give_the_disarmed_value(make_rig):
    rig = make_rig()
    rig.start()
    rig.tick((0.5, NAN, -0.5, 0.5), n=ARM_TICKS)
    _close(rig, rig.read(), (rig.expect(0.5), rig.disarmed, rig.disarmed, rig.expect(0.5)))


@pytest.mark.parametrize("how", ["disarm", "kill", "lockdown"])
def test_disarm_kill_lockdown_within_one_period(make_rig, how):
    rig = make_rig()
    rig.start()
    rig.tick((0.6,) * 4, n=ARM_TICKS)
    _close(rig, rig.read(), (rig.expect(0.6),) * 4)
    if how == "disarm":
        rig.tick((0.6,) * 4, armed=False)
    else:
        rig.tick((0.6,) * 4, armed=True, **{how: True})
    _close(rig, rig.read(), (rig.disarmed,) * 4)


def test_termination_gives_failsafe_values(make_rig):
    rig = make_rig()
    fail = 1100 if rig.group == "PWM_MAIN" else 500
    rig.params.set(f"{rig.group}_FAIL1", fail)
    rig.start()
    rig.tick((0.6,) * 4, n=ARM_TICKS)
    rig.tick((0.6,) * 4, termination=True)
    _close(rig, rig.read(), (float(fail), rig.disarmed, rig.disarmed, rig.disarmed))


def test_stall_drives_disarmed_within_50ms(make_rig):
    rig = make_rig()
    rig.start()
    rig.tick((0.7,) * 4, n=ARM_TICKS)
    _close(rig, rig.read(), (rig.expect(0.7),) * 4)
    trips = rig.driver.stats.watchdog_trips
    last_write_us = rig.now_us - TICK_US  # tick() steps the time after each update
    rig.now_us = last_write_us + 49_000  # not yet a stall: the watchdog must stay quiet
    time.sleep(0.05)
    assert rig.driver.stats.watchdog_trips == trips and not rig.driver.stalled
    rig.now_us = last_write_us + 51_000  # 51 ms of simulated time without a command
    deadline = time.monotonic() + 3.0  # generous: the assertion is on what happens, not how fast
    while time.monotonic() < deadline and rig.driver.stats.watchdog_trips == trips:
        time.sleep(0.01)
    assert rig.driver.stats.watchdog_trips == trips + 1
    assert rig.driver.stalled
    _close(rig, rig.read(), (rig.disarmed,) * 4)
    rig.tick((0.7,) * 4)  # the next command resumes output
    _close(rig, rig.read(), (rig.expect(0.7),) * 4)


def test_refuses_to_arm_without_permission(make_rig):
    rig = make_rig("arm=0")
    mod = rig.start()
    rig.tick((0.8,) * 4, n=ARM_TICKS)
    _close(rig, rig.read(), (rig.disarmed,) * 4)
    assert rig.driver.stats.arm_refused > 0
    if rig.driver.real:
        assert any("not enabled for arming" in r for r in mod.prearm_check())


def test_close_writes_disarmed_and_is_idempotent(make_rig):
    rig = make_rig()
    rig.start()
    rig.tick((0.9,) * 4, n=ARM_TICKS)
    rig.driver.close()
    _close(rig, rig.read(), (rig.disarmed,) * 4)
    rig.driver.close()
    rig.tick((0.9,) * 4)  # writes after close are ignored
    _close(rig, rig.read(), (rig.disarmed,) * 4)


def test_context_manager_disarms_on_exception(make_rig):
    rig = make_rig()
    rig.start()
    with pytest.raises(RuntimeError), rig.driver:
        rig.tick((0.9,) * 4, n=ARM_TICKS)
        raise RuntimeError("control loop crashed")
    assert rig.driver.closed
    _close(rig, rig.read(), (rig.disarmed,) * 4)
