"""Whole RC chain in lockstep on the scheduler: virtual receiver -> rc_update -> manual_control."""

from __future__ import annotations

import pytest
from rc_helpers import CALIBRATED, make_params

from drivers.rc.base import RcInputModule
from drivers.rc.virtual import VirtualCrsfInput, VirtualSbusInput
from fcu.bus import Bus
from fcu.msg.manual import SOURCE_RC
from fcu.msg.topics import manual_control_setpoint, rc_channels
from fcu.rc.modules import ManualControlModule, RcUpdateModule
from fcu.scheduler import Scheduler
from hil.clock import LockstepClock


def build(receiver, **params):
    bus = Bus()
    p = make_params(**CALIBRATED, **params)
    sched = Scheduler(LockstepClock(), tick_hz=400.0)
    mods = (RcInputModule(bus, receiver), RcUpdateModule(bus, p), ManualControlModule(bus, p, rate_hz=100.0))
    for m in mods:
        sched.add(m)
    return bus, sched


@pytest.mark.parametrize("cls", [VirtualSbusInput, VirtualCrsfInput])
def test_sticks_then_loss_after_com_rc_loss_t(cls) -> None:
    rx = cls(channels_us=[1750, 1500, 1500, 1250])
    bus, sched = build(rx, COM_RC_LOSS_T=0.5)
    sub = bus.subscribe(manual_control_setpoint)
    sched.run_for(1_000_000)
    sp = sub.get()
    assert sp.valid and sp.data_source == SOURCE_RC
    assert sp.roll == pytest.approx(240 / 490) and sp.yaw == pytest.approx(-240 / 490) and sp.throttle == 0.0
    rx.stop()
    t_stop = sched.clock.now_us()
    lost_at = None
    while lost_at is None and sched.clock.now_us() < t_stop + 2_000_000:
        t = sched.run_tick()
        m = sub.update()
        if m is not None and not m.valid:
            lost_at = t
    # the last sample can be up to 300 ms old (rc_update republish), then 0.5 s, then <= 200 ms scheduling
    assert lost_at is not None
    assert t_stop + 500_000 - 300_000 <= lost_at <= t_stop + 500_000 + 200_000 + 10_000
    assert bus.latest(rc_channels) is not None


def test_stick_motion_sets_sticks_moving() -> None:
    rx = VirtualSbusInput()
    bus, sched = build(rx)
    sub = bus.subscribe(manual_control_setpoint)
    sched.run_for(1_000_000)
    assert not sub.get().sticks_moving
    moving = False
    for k in range(50):  # roll swept 1500 -> 2000 µs in 0.5 s: 2/s on the normalised stick
        rx.set_channels([1500 + 10 * k])
        sched.run_for(10_000)
        m = sub.get()
        moving = moving or m.sticks_moving
    assert moving
