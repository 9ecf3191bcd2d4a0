"""Seeded noise and failure switches shared by the sensor models.

Every model draws from the run's one ``random.Random`` (so a run is reproducible from its seed)
through :class:`Gauss`, which makes standard normal samples two at a time with the Box–Muller
transform from ``rng.random()`` (≈4× cheaper than ``rng.gauss``). The 400 Hz IMU uses
:class:`GaussTable` instead: 4096 normal samples drawn once from the rng, then picked by 12-bit
indices cut from one ``rng.getrandbits`` call per tick (≈10× cheaper; the values are a fixed
set of 4096 quantiles-like draws, |x| ≲ 3.7, which is irrelevant for sensor noise).

:class:`GaussMarkov` is a first-order Gauss–Markov process (a random walk pulled back to 0 with
correlation time τ), the slowly varying bias / correlated error model of PX4's simulators.

Failure modes (PX4 ``vehicle_command`` FAILURE_TYPE_*; ``failure_injection`` in PX4's sensor
simulators): :data:`FAILURE_OK`, :data:`FAILURE_OFF` (nothing published) and
:data:`FAILURE_STUCK` (the last sample is published again, with new timestamps).
"""

from __future__ import annotations

import math
import random

FAILURE_OK = "ok"
FAILURE_OFF = "off"
FAILURE_STUCK = "stuck"
FAILURE_MODES = (FAILURE_OK, FAILURE_OFF, FAILURE_STUCK)

_TWO_PI = 2.0 * math.pi


class Gauss:
    """Standard normal samples from ``rng`` (pairs by Box–Muller; one is kept for the next call)."""

    __slots__ = ("_random", "_spare")

    def __init__(self, rng: random.Random) -> None:
        self._random = rng.random
        self._spare: float | None = None

    def pair(self) -> tuple[float, float]:
        """Two independent N(0, 1) samples."""
        u = self._random()
        r = math.sqrt(-2.0 * math.log(1.0 - u))
        a = _TWO_PI * self._random()
        return r * math.cos(a), r * math.sin(a)

    def __call__(self) -> float:
        """One N(0, 1) sample."""
        s = self._spare
        if s is not None:
            self._spare = None
            return s
        a, b = self.pair()
        self._spare = b
        return a


class GaussTable:
    """``table``: :data:`TABLE_SIZE` N(0, 1) samples drawn from ``rng``; ``bits`` is
    ``rng.getrandbits`` (take 12 bits per sample: ``table[r & 4095]``, ``table[(r >> 12) & 4095]``)."""

    __slots__ = ("table", "bits")

    def __init__(self, rng: random.Random) -> None:
        g = Gauss(rng)
        self.table = tuple(g() for _ in range(TABLE_SIZE))
        self.bits = rng.getrandbits


TABLE_SIZE = 4096


class GaussMarkov:
    """x ← φ·x + σ·√(1−φ²)·N(0,1) with φ = e^(−dt/τ): stationary standard deviation ``sigma``,
    correlation time ``tau_s``; ``x0`` the start value (e.g. a turn-on bias)."""

    __slots__ = ("phi", "drive", "x")

    def __init__(self, sigma: float, tau_s: float, dt_s: float, x0: float = 0.0) -> None:
        self.phi = math.exp(-dt_s / tau_s) if tau_s > 0.0 else 0.0
        self.drive = sigma * math.sqrt(max(0.0, 1.0 - self.phi * self.phi))
        self.x = x0

    def step(self, n: float) -> float:
        """Advance one step with the standard normal sample ``n``; returns the new value."""
        self.x = self.phi * self.x + self.drive * n
        return self.x


def check_failure_mode(mode: str) -> str:
    """``mode`` if it is one of :data:`FAILURE_MODES`, else ValueError."""
    if mode not in FAILURE_MODES:
        raise ValueError(f"unknown sensor failure {mode!r}; known: {', '.join(FAILURE_MODES)}")
    return mode
