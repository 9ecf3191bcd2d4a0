"""Clocks: the only source of time for a run (trio's ``Clock``, PX4's lockstep scheduler).

Everything the scheduler needs is on the :class:`Clock` protocol: ``now_us()`` and
``sleep_until_us(deadline_us)``. Nothing in ``fcu/`` reads time itself; the scheduler passes
``now_us`` to every module.

* :class:`RealTimeClock` follows the wall clock (``time.monotonic_ns``), optionally scaled by a
  speed factor; it waits for a deadline by sleeping until shortly before it and then spinning
  for a margin chosen from how late this machine's sleeps return (99 % of ticks within
  ``late_us`` of their deadline, at most ``spin_budget_us`` of spinning per tick on average).
* :class:`LockstepClock` jumps straight to each deadline: simulated time advances as fast as the
  loop can compute.
* :class:`ManualClock` moves only when a test calls ``advance_us``/``set_time_us``; sleeping
  to a future deadline jumps to it, sleeping into the past is a no-op.
* :class:`SimulatorClock` is an external simulator's lockstep time: each HIL_SENSOR's
  ``time_usec`` moves it (PX4's ``set_absolute_time`` from ``SimulatorMavlink``); while the
  simulator is silent it falls back to wall-clock time, so timeouts and failsafes still happen.
"""

from __future__ import annotations

import time
from typing import Protocol, runtime_checkable


@runtime_checkable
class Clock(Protocol):
    """What the scheduler uses. Times are integer µs since the run started (PX4 hrt time)."""

    def now_us(self) -> int:
        """Current time of the run in µs, monotonic, starting near 0."""
        ...

    def sleep_until_us(self, deadline_us: int) -> None:
        """Return at (or as soon as possible after) ``deadline_us``; immediately if past."""
        ...

    @property
    def is_lockstep(self) -> bool:
        """True if time moves only as the loop advances it (no wall-clock pacing)."""
        ...


class RealTimeClock:
    """Wall-clock time, scaled by ``speed`` (2.0 = simulated time runs twice as fast).

    A wait for a deadline sleeps until ``spin_ns`` before it (``time.sleep``, which CPython
    turns into ``clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)`` at once; 1 ns timer slack via
    ``PR_SET_TIMERSLACK`` for the calling thread), then spins on ``time.monotonic_ns`` for the
    rest; a deadline closer than the margin is only spun for. The margin buys lateness with
    CPU: every µs of it is spun on every tick whose sleep returned early enough. (A ctypes
    ``clock_nanosleep`` call costs more CPU per tick than ``time.sleep`` here: measured 37-51
    vs 28-39 µs per 400 Hz sleep and wake-up on the development VM.)

    Args:
        speed: simulated seconds per wall second, > 0.
        spin_us: a fixed spin margin (wall µs); None (default) = adaptive: every 64 sleeps the
            margin is set from how late the last 256 sleeps returned (``L``, wall µs after the
            time asked), by :func:`adaptive_margin_ns`: the smallest margin that brings 99 % of
            ticks within ``late_us`` of their deadline, lowered so that the mean spin per tick
            stays within ``spin_budget_us``, and 0 when even that margin leaves the 99th
            percentile more than ``limit_us`` late (a preempted tail that no affordable spin
            covers: spinning would only move the median). An accurate sleep (a free core,
            SCHED_FIFO) then needs little or no spinning; a loaded machine spins not at all.
        late_us: the lateness (wall µs) the adaptive margin aims at for 99 % of ticks.
        spin_budget_us: the most spinning (wall µs per tick, on average) the adaptive margin
            spends: 25 µs at 400 Hz is 1 % of a core.
        limit_us: the p99 lateness (wall µs) worth spinning for: the project's real-time
            target (p99 <= 100 µs).
    """

    is_lockstep = False
    SPIN_MIN_US = 0
    SPIN_MAX_US = 200
    WINDOW = 256
    EVERY = 64

    def __init__(self, speed: float = 1.0, spin_us: int | None = None, late_us: int = 20,
                 spin_budget_us: int = 25, limit_us: int = 100) -> None:
        if not speed > 0:
            raise ValueError(f"speed must be > 0, not {speed}")
        self.speed = speed
        self.adaptive = spin_us is None
        self.spin_ns = (self.SPIN_MAX_US if spin_us is None else spin_us) * 1000
        self.late_ns = late_us * 1000
        self.spin_budget_ns = spin_budget_us * 1000
        self.limit_ns = limit_us * 1000
        self._late: list[int] = []
        self._n = 0
        _set_timer_slack_ns(1)
        self._t0_ns = time.monotonic_ns()

    def now_us(self) -> int:
        return int((time.monotonic_ns() - self._t0_ns) * self.speed) // 1000

    def wall_ns_of(self, t_us: int) -> int:
        """The monotonic_ns wall time at which the run reaches ``t_us``."""
        return self._t0_ns + int(t_us * 1000 / self.speed)

    def sleep_until_us(self, deadline_us: int) -> None:
        target = self._t0_ns + int(deadline_us * 1000 / self.speed)
        mono = time.monotonic_ns
        wake = target - self.spin_ns
        left = wake - mono()
        if left > 0:
            time.sleep(left / 1e9)
            if self.adaptive:
                self._record(mono() - wake)
        while mono() < target:
            pass

    def _record(self, late_ns: int) -> None:
        late = self._late
        if len(late) < self.WINDOW:
            late.append(late_ns)
        else:
            late[self._n % self.WINDOW] = late_ns
        self._n += 1
        if self._n % self.EVERY == 0:
            self.spin_ns = adaptive_margin_ns(late, self.late_ns, self.spin_budget_ns,
                                              self.SPIN_MIN_US * 1000, self.SPIN_MAX_US * 1000,
                                              self.limit_ns)


def adaptive_margin_ns(late_ns: list[int], allowed_ns: int, budget_ns: int, lo_ns: int, hi_ns: int,
                       limit_ns: int | None = None) -> int:
    """The spin margin (ns) for sleeps that returned ``late_ns`` after the time asked: the
    99th percentile minus ``allowed_ns``, lowered until the mean spin ``mean(max(0, m - L))``
    is at most ``budget_ns``; ``lo_ns`` if the 99th percentile then stays more than
    ``limit_ns`` late (None: no limit); clamped to ``lo_ns..hi_ns``."""
    s = sorted(late_ns)
    n = len(s)
    if not n:
        return hi_ns
    p99 = s[min(n - 1, (n * 99) // 100)]
    need = p99 - allowed_ns
    # mean spin at margin m with k sleeps below m: (k*m - sum of those k) / n, increasing in m
    total = budget_ns * n
    prefix = 0
    afford = need
    for k in range(1, n + 1):
        prefix += s[k - 1]
        if k == n or k * s[k] - prefix > total:
            afford = (total + prefix) // k
            break
    m = need if need < afford else afford
    if limit_ns is not None and p99 - (m if m < hi_ns else hi_ns) > limit_ns:
        return lo_ns
    return lo_ns if m < lo_ns else hi_ns if m > hi_ns else m


def _set_timer_slack_ns(ns: int) -> None:
    """``prctl(PR_SET_TIMERSLACK, ns)`` for the calling thread (Linux; silently skipped
    elsewhere): the kernel's default 50 µs slack makes every sleep return up to 50 µs late."""
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(29, ctypes.c_ulong(ns), 0, 0, 0)
    except (OSError, AttributeError):
        pass


class LockstepClock:
    """Simulated time that jumps to every deadline (as fast as possible)."""

    is_lockstep = True

    def __init__(self, start_us: int = 0) -> None:
        self._now = start_us

    def now_us(self) -> int:
        return self._now

    def sleep_until_us(self, deadline_us: int) -> None:
        if deadline_us > self._now:
            self._now = deadline_us

    def set_time_us(self, t_us: int) -> None:
        """Move time forward to ``t_us`` (PX4 ``set_absolute_time``); never backwards."""
        if t_us < self._now:
            raise ValueError(f"time cannot go back ({t_us} < {self._now})")
        self._now = t_us


class ManualClock(LockstepClock):
    """A clock for unit tests: moves on ``advance_us``/``set_time_us`` or a sleep."""

    def advance_us(self, dt_us: int) -> int:
        if dt_us < 0:
            raise ValueError("dt_us must be >= 0")
        self.set_time_us(self.now_us() + dt_us)
        return self.now_us()


class SimulatorTime(Protocol):
    """What :class:`SimulatorClock` needs from a simulator link (:class:`hil.bridge.link.SimulatorLink`)."""

    timeout_s: float
    started: bool

    def next_sensor(self, now_us: int, timeout_s: float) -> int | None:
        """Block at most ``timeout_s`` (wall) for the next time-setting sample; its time on
        this clock (>= ``now_us``), or None on timeout."""
        ...

    def send_replies(self) -> int:
        """Answer every sample not answered yet (the outputs of the ticks that ran)."""
        ...

    def mark_lost(self, why: str | None = None) -> None:
        """Record that the simulator stopped sending (``why`` None: the link knows why)."""
        ...


class SimulatorClock:
    """Lockstep time driven by an external simulator (no wall clock while it sends).

    ``sleep_until_us(deadline)``: while the simulator's time is before ``deadline``, answer the
    samples received so far (``source.send_replies()``: the due ticks have run, so the outputs
    are final) and wait for the next sample, which sets the time. So each HIL_SENSOR advances
    time, the ticks due by then run, then its reply goes out, exactly as PX4's lockstep loop.
    Ticks stay on the scheduler's grid: the tick at deadline d runs once a sample at t >= d has
    arrived and already sees that sample (the bridge stamps it min(t, d)), so every reply is
    computed from its own HIL_SENSOR (a 250 Hz simulator gets 1 or 2 ticks of 2.5 ms per step).

    Time starts at 0 with the first sample (the first tick waits for it, as PX4's startup waits
    for the first HIL_SENSOR), so a run is reproducible whatever the wall clock does. If no
    sample comes within ``source.timeout_s`` (wall), at start or later, the clock runs in real
    time from where the simulator left it (``fallback`` is True): modules keep running,
    estimates age and the commander's timeouts fire; a sample that arrives (a reconnected
    simulator) puts the clock back in lockstep at the current time.

    Args:
        source: the simulator link.
        wall: the wall clock (``time.monotonic``), injectable for tests.
    """

    is_lockstep = True

    def __init__(self, source: SimulatorTime, wall=time.monotonic) -> None:
        self.source = source
        self._wall = wall
        self._now = 0
        self._waiting_first = True
        self.fallback = False
        """True while the time follows the wall clock (no simulator in time, or lost)."""
        self._fb_wall0 = wall()
        self._fb_us0 = 0

    def now_us(self) -> int:
        if self.fallback:
            t = self._fb_us0 + int((self._wall() - self._fb_wall0) * 1e6)
            if t > self._now:
                self._now = t
        return self._now

    def _enter_fallback(self) -> None:
        self.fallback = True
        self._fb_wall0 = self._wall()
        self._fb_us0 = self._now

    def sleep_until_us(self, deadline_us: int) -> None:
        src = self.source
        if self._waiting_first:
            self._waiting_first = False
            t = src.next_sensor(self._now, src.timeout_s)
            if t is None:
                self._enter_fallback()
            else:
                self._now = max(self._now, t)
        while self.now_us() < deadline_us:
            src.send_replies()
            if self.fallback:
                wait = (deadline_us - self.now_us()) / 1e6
                t = src.next_sensor(self._now, max(0.0, wait))
                if t is not None:
                    self.fallback = False
                    self._now = max(self._now, t)
                continue
            t = src.next_sensor(self._now, src.timeout_s)
            if t is None:
                src.mark_lost()
                self._enter_fallback()
                continue
            if t > self._now:
                self._now = t
