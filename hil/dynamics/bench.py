"""A vehicle bolted to a bench: it never moves, whatever the motors do.

Used by ``fcu-emu bench`` and ``fcu-emu sim --no-sim``: the autopilot still gets a valid, steady
estimate (level, at home, on the ground) so it can arm and run its output logic while real ESCs
spin on a test stand.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from fcu.msg._types import ZERO3, Vec3
from hil.dynamics.base import RigidBodyState
from hil.dynamics.multicopter import GRAVITY


class BenchVehicle(RigidBodyState):
    """A :class:`hil.dynamics.base.VehicleModel` at rest on the ground, whatever it is told.

    ``last_motors`` / ``last_servos`` keep the latest commands (as tuples) for tests.
    """

    vehicle_type = "multicopter"
    hover_thrust: float | None = None

    def __init__(self) -> None:
        super().__init__()
        self.last_motors: tuple[float, ...] = ()
        self.last_servos: tuple[float, ...] = ()

    def step(self, motors: Sequence[float], dt_s: float, servos: Sequence[float] = ()) -> None:
        if not dt_s >= 0.0:
            raise ValueError(f"dt_s must be >= 0, not {dt_s!r}")
        self.last_motors = tuple(motors)
        self.last_servos = tuple(servos)
        self.time_s += dt_s

    def specific_force_frd(self) -> Vec3:
        return (0.0, 0.0, -GRAVITY)

    def reset(self, position_ned: Vec3 = ZERO3, yaw: float = 0.0) -> None:
        """On the bench at the horizontal position of ``position_ned`` (the bench stands on the
        ground: z is always 0), heading ``yaw``."""
        x, y, _ = (float(v) for v in position_ned)
        if not all(math.isfinite(v) for v in (x, y, yaw)):
            raise ValueError(f"reset to a non-finite state {position_ned!r}, yaw {yaw!r}")
        self.position_ned = (x, y, 0.0)
        self.q = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        self.last_motors = ()
        self.last_servos = ()
