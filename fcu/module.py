"""The module protocol: a thin, scheduled wrapper that moves topics to and from an algorithm."""

from __future__ import annotations

from typing import Protocol


class Module(Protocol):
    """Something the scheduler runs.

    Attributes:
        name: PX4's module name where there is one (``mc_rate_control``).
        rate_hz: how often ``update`` runs, Hz.
    """

    name: str
    rate_hz: float

    def update(self, now_us: int) -> None:
        """Read inputs from the bus, compute, publish. Must not block or read the wall clock."""
        ...
