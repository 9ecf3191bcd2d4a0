"""The real-time clock's adaptive spin margin follows how late sleeps return (no timing here:
the recorded lateness is fed in)."""

from __future__ import annotations

from hil.clock import RealTimeClock


def test_margin_follows_the_90th_percentile_within_bounds():
    c = RealTimeClock()
    assert c.adaptive and c.spin_ns == RealTimeClock.SPIN_MAX_US * 1000
    for i in range(256):
        c._record(40_000 if i % 10 else 500_000)      # 40 µs typical, 10 % at 500 µs
    assert c.spin_ns == 1000 * RealTimeClock.SPIN_MAX_US
    for _ in range(256):
        c._record(30_000)
    assert c.spin_ns == 45_000                          # 30 µs + 15 µs
    for _ in range(256):
        c._record(1_000)
    assert c.spin_ns == 1000 * RealTimeClock.SPIN_MIN_US


def test_a_fixed_margin_stays_fixed():
    c = RealTimeClock(spin_us=200)
    assert not c.adaptive and c.spin_ns == 200_000


def test_a_sleep_never_gets_a_negative_length(monkeypatch):
    """Preempted between reading the clock and sleeping: the sleep must still be >= 0."""
    import time

    c = RealTimeClock(spin_us=100)
    real = time.monotonic_ns
    calls = {"n": 0}

    def jumpy() -> int:
        calls["n"] += 1
        return real() + (10_000_000 if calls["n"] == 2 else 0)  # 10 ms pass after the first read

    slept = []
    deadline = c.now_us() + 5000
    monkeypatch.setattr(time, "monotonic_ns", jumpy)
    monkeypatch.setattr(time, "sleep", lambda s: slept.append(s))
    c.sleep_until_us(deadline)
    assert slept and all(s >= 0 for s in slept)
