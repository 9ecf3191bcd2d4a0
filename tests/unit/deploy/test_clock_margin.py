"""The real-time clock's adaptive spin margin follows how late sleeps return (no timing here:
the recorded lateness is fed in): 99 % of ticks within ``late_us``, at most ``spin_budget_us``
of spinning per tick, none when the p99 would still be over ``limit_us``."""

from __future__ import annotations

from hil.clock import RealTimeClock, adaptive_margin_ns


def test_accurate_sleeps_need_no_spinning():
    c = RealTimeClock()
    assert c.adaptive and c.spin_ns == RealTimeClock.SPIN_MAX_US * 1000
    for _ in range(256):
        c._record(20_000)                                # every sleep within late_us (20 µs)
    assert c.spin_ns == 0


def test_margin_brings_99_percent_within_the_allowed_lateness():
    c = RealTimeClock(late_us=30, spin_budget_us=40)
    for i in range(256):
        c._record(130_000 if i % 50 == 0 else 80_000)   # 99th percentile 130 µs
    assert c.spin_ns == 100_000                         # 130 - 30: those wake 30 µs late
    c = RealTimeClock(late_us=20, spin_budget_us=40)
    for i in range(256):
        c._record(130_000 if i % 50 == 0 else 80_000)
    assert c.spin_ns == 110_000
    c = RealTimeClock(late_us=20)                       # 30 µs on 250 of 256 ticks: over 25 µs
    for i in range(256):
        c._record(130_000 if i % 50 == 0 else 80_000)
    assert c.spin_ns == 80_000 + 25_000 * 256 // 250


def test_a_reachable_target_gets_at_most_the_spin_budget():
    c = RealTimeClock(late_us=50, spin_budget_us=25)
    for i in range(256):
        c._record(140_000 if i % 50 == 0 else 60_000)   # 6 of 256 at 140 µs: p99 140 µs
    # 90 µs would spin 30 µs on 250 ticks (29.3 µs/tick, over budget): the 250 get 25 * 256 / 250
    assert c.spin_ns == (25_000 * 256 + 250 * 60_000) // 250
    spin = sum(max(0, c.spin_ns - x) for x in c._late) / len(c._late)
    assert 24_000 < spin <= 25_000
    assert 140_000 - c.spin_ns <= 100_000              # p99 within the 100 µs target: worth it


def test_a_preempted_tail_out_of_reach_gets_no_spinning():
    c = RealTimeClock(spin_budget_us=30)
    for i in range(256):
        c._record(500_000 if i % 10 == 0 else 40_000)   # 10 % preempted 500 µs
    # the budget would buy a margin of 40 + 30 * 256 / 230 µs: p99 still ~430 µs late, over the
    # 100 µs limit, so spinning would only move the median
    assert c.spin_ns == 0
    unlimited = adaptive_margin_ns(c._late, 50_000, 30_000, 0, 200_000, None)
    assert unlimited == (30_000 * 256 + 230 * 40_000) // 230


def test_a_tail_the_largest_margin_cannot_cover_gets_no_spinning():
    late = [350_000 if i % 20 == 0 else 90_000 for i in range(256)]  # idle VM: p99 350 µs
    assert adaptive_margin_ns(late, 50_000, 1_000_000, 0, 200_000, 100_000) == 0   # 350 - 200 > 100
    assert adaptive_margin_ns(late, 50_000, 1_000_000, 0, 260_000, 100_000) == 260_000  # 90 µs left


def test_margin_bounds():
    assert adaptive_margin_ns([], 50_000, 30_000, 0, 200_000) == 200_000
    assert adaptive_margin_ns([1_000_000] * 256, 50_000, 30_000, 0, 200_000) == 200_000
    assert adaptive_margin_ns([0] * 256, 50_000, 30_000, 10_000, 200_000) == 10_000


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
