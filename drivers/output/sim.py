"""``sim://``: hands the normalised motor/servo commands to the built-in dynamics."""

from __future__ import annotations

from drivers.output.base import OutputCommand, OutputDriver
from drivers.url import DriverURL

_NAN = float("nan")


class SimOutput(OutputDriver):
    """Stores the latest gated, normalised commands for the simulator to read.

    ``motors``: per motor, [-1, 1] (non-reversible motors [0, 1]); NaN = stopped (disarmed,
    kill, lockdown, negative on a non-reversible motor). ``motor_thrust()`` gives them with NaN
    as 0.0, which is what a dynamics model wants. ``servos``: [-1, 1], NaN = disarmed.
    No watchdog (the dynamics run in the same loop); never refuses to arm.
    """

    scheme = "sim"
    real = False
    wants_normalized = True
    default_groups = ()

    def __init__(self, *, name: str = "sim://") -> None:
        super().__init__(name=name, groups=(), allow_arm=True, watchdog_s=None)
        self.motors: tuple[float, ...] = ()
        self.servos: tuple[float, ...] = ()
        self.timestamp_us = 0
        self.updates = 0

    @classmethod
    def from_url(cls, url: DriverURL, params=None, **_inject) -> SimOutput:
        url.take({})
        drv = cls(name=url.raw or "sim://")
        drv.start()
        return drv

    def _write(self, values, cmd: OutputCommand) -> None:
        self.motors = cmd.motors
        self.servos = cmd.servos
        self.timestamp_us = cmd.timestamp_us
        self.updates += 1

    def motor_thrust(self) -> tuple[float, ...]:
        """Motor commands with NaN (stopped) as 0.0, clamped to [-1, 1]."""
        return tuple(0.0 if m != m else (-1.0 if m < -1.0 else 1.0 if m > 1.0 else m) for m in self.motors)
