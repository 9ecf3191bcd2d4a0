import pytest

from fcu.scheduler import Scheduler
from hil.clock import LockstepClock, ManualClock, RealTimeClock


class Recorder:
    def __init__(self, name, rate_hz, log):
        self.name, self.rate_hz, self.log = name, rate_hz, log

    def update(self, now_us):
        self.log.append((self.name, now_us))


def test_modules_run_at_their_rates_in_order():
    log = []
    s = Scheduler(LockstepClock(), tick_hz=400)
    s.add(Recorder("fast", 400, log))
    s.add(Recorder("slow", 100, log))
    s.run_for(1_000_000)
    fast = [t for n, t in log if n == "fast"]
    slow = [t for n, t in log if n == "slow"]
    assert len(fast) == 400 and len(slow) == 100
    assert slow[:3] == [0, 10_000, 20_000]
    assert log[0] == ("fast", 0) and log[1] == ("slow", 0)


def test_lockstep_clock_jumps_and_never_goes_back():
    c = LockstepClock()
    c.sleep_until_us(2500)
    assert c.now_us() == 2500
    c.sleep_until_us(100)
    assert c.now_us() == 2500
    with pytest.raises(ValueError):
        c.set_time_us(10)


def test_manual_clock_advances():
    c = ManualClock()
    assert c.advance_us(10) == 10
    with pytest.raises(ValueError):
        c.advance_us(-1)


def test_faster_than_tick_is_rejected():
    s = Scheduler(LockstepClock(), tick_hz=100)
    with pytest.raises(ValueError):
        s.add(Recorder("x", 400, []))


def test_realtime_clock_is_monotonic_and_scaled():
    c = RealTimeClock(speed=10.0)
    a = c.now_us()
    c.sleep_until_us(a + 20_000)
    b = c.now_us()
    assert b >= a + 20_000
    with pytest.raises(ValueError):
        RealTimeClock(speed=0)
