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


def test_faster_than_tick_runs_every_tick():
    """IMU_GYRO_RATEMAX 250: the 400 Hz modules run on every 4 ms tick (PX4's gyro-driven work
    items run at most at the gyro rate)."""
    log = []
    s = Scheduler(LockstepClock(), tick_hz=250)
    s.add(Recorder("x", 400, log))
    s.run_for(20_000)
    assert [t for _, t in log] == [0, 4000, 8000, 12000, 16000]


def test_realtime_clock_is_monotonic_and_scaled():
    c = RealTimeClock(speed=10.0)
    a = c.now_us()
    c.sleep_until_us(a + 20_000)
    b = c.now_us()
    assert b >= a + 20_000
    with pytest.raises(ValueError):
        RealTimeClock(speed=0)


def _schedule_log(run) -> list:
    log = []
    s = Scheduler(LockstepClock(), tick_hz=400)
    for name, hz in (("a", 400), ("b", 250), ("c", 100), ("d", 150), ("e", 400)):
        s.add(Recorder(name, hz, log))
    run(s)
    return log + [("ticks", s.stats.ticks), ("next", s._next_tick_us)]


def test_lockstep_run_for_matches_tick_by_tick():
    """run_for's lockstep loop calls the modules exactly as repeated run_tick does (order,
    times, the irregular ticks of rates that do not divide the tick), across calls."""
    def ticks(s):
        for _ in range(1000):
            s.run_tick()

    def chunks(s):
        for d in (1_000_000, 1_497_499, 1):
            s.run_for(d)

    expected = _schedule_log(ticks)
    assert _schedule_log(chunks) == expected
    assert ("b", 5000) in expected and ("b", 4000) not in expected  # 250 Hz on a 400 Hz tick


def test_lockstep_run_for_honours_until_and_stop():
    log = []
    s = Scheduler(LockstepClock(), tick_hz=400)
    s.add(Recorder("a", 400, log))
    assert s.run_for(1_000_000, until=lambda: len(log) >= 7) == 7

    class Stopper:
        name, rate_hz = "stop", 400

        def update(self, now_us):
            if now_us >= 50_000:
                s.stop()

    s.add(Stopper())
    n = s.run_for(1_000_000)
    assert log[-1] == ("a", 50_000) and n == (50_000 - 17_500) // 2500 + 1


class SlowStartClock:
    """A real-time-like clock that is already 50 ms in when the run starts."""

    is_lockstep = False

    def __init__(self) -> None:
        self.t = 0

    def now_us(self) -> int:
        return self.t

    def sleep_until_us(self, deadline_us: int) -> None:
        self.t = max(self.t, deadline_us)


def test_start_up_time_is_not_an_overrun():
    clock = SlowStartClock()
    log = []
    s = Scheduler(clock, tick_hz=400)
    s.add(Recorder("x", 400, log))
    clock.t = 50_000                      # links and drivers took 50 ms to open
    s.run_for(10_000)
    assert s.stats.overruns == 0
    assert [t for _, t in log] == [50_000, 52_500, 55_000, 57_500]
