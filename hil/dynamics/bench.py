"""A vehicle bolted to a bench: it never moves, whatever the motors do.

Used by ``fcu-emu bench`` and ``fcu-emu sim --no-sim``: the autopilot still gets a valid, steady
estimate (level, at home, on the ground) so it can arm and run its output logic while real ESCs
spin on a test stand.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from fcu.msg._types import IDENTITY_Q, ZERO3, Quat, Vec3


class BenchVehicle:
    """A :class:`hil.dynamics.base.VehicleModel` at rest on the ground."""

    def __init__(self) -> None:
        self.position_ned: Vec3 = ZERO3
        self.velocity_ned: Vec3 = ZERO3
        self.accel_ned: Vec3 = ZERO3
        self.q: Quat = IDENTITY_Q
        self.rates_frd: Vec3 = ZERO3
        self.on_ground = True
        self.time_s = 0.0
        self.last_commands: tuple[float, ...] = ()

    def step(self, actuator_commands: Sequence[float], dt_s: float) -> None:
        self.last_commands = tuple(actuator_commands)
        self.time_s += dt_s

    def reset(self, position_ned: Vec3 = ZERO3, yaw: float = 0.0) -> None:
        self.position_ned = position_ned
        self.q = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
