"""Clocks: the only source of time for a run (trio's ``Clock``, PX4's lockstep scheduler).

Everything the scheduler needs is on the :class:`Clock` protocol: ``now_us()`` and
``sleep_until_us(deadline_us)``. Nothing in ``fcu/`` reads time itself; the scheduler passes
``now_us`` to every module.

* :class:`RealTimeClock` follows the wall clock (``time.monotonic_ns``), optionally scaled by a
  speed factor; it waits for a deadline by sleeping until shortly before it and then spinning,
  which keeps lateness in the tens of µs at a few % of a core.
* :class:`LockstepClock` jumps straight to each deadline: simulated time advances as fast as the
  loop can compute.
* :class:`ManualClock` moves only when a test calls ``advance_us``/``set_time_us``; sleeping
  to a future deadline jumps to it, sleeping into the past is a no-op.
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

    Args:
        speed: simulated seconds per wall second, > 0.
        spin_us: how long before a deadline to stop sleeping and spin (wall µs).
    """

    is_lockstep = False

    def __init__(self, speed: float = 1.0, spin_us: int = 200) -> None:
        if not speed > 0:
            raise ValueError(f"speed must be > 0, not {speed}")
        self.speed = speed
        self.spin_ns = spin_us * 1000
        self._t0_ns = time.monotonic_ns()

    def now_us(self) -> int:
        return int((time.monotonic_ns() - self._t0_ns) * self.speed) // 1000

    def wall_ns_of(self, t_us: int) -> int:
        """The monotonic_ns wall time at which the run reaches ``t_us``."""
        return self._t0_ns + int(t_us * 1000 / self.speed)

    def sleep_until_us(self, deadline_us: int) -> None:
        target = self.wall_ns_of(deadline_us)
        remaining = target - time.monotonic_ns()
        if remaining > self.spin_ns:
            time.sleep((remaining - self.spin_ns) / 1e9)
        while time.monotonic_ns() < target:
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
