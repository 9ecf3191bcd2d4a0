"""The vehicle-model protocol: what the simulator modules need from any dynamics.

Frames: the local frame is NED with its origin on the ground at the home position (the ground is
the plane z_ned = 0, z grows downwards); the body frame is FRD (x forward, y right, z down).
Positive roll is right wing down, positive pitch nose up, positive yaw nose right (clockwise
seen from above).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

from fcu.msg._types import ZERO3, Quat, Vec3

VEHICLE_TYPES: tuple[str, ...] = ("multicopter", "fixedwing", "rover")
"""The values of :attr:`VehicleModel.vehicle_type` (VTOLs are "fixedwing" models with motors)."""


@runtime_checkable
class VehicleModel(Protocol):
    """A rigid body driven by normalised actuator commands.

    The state attributes are immutable tuples replaced on every ``step``, so readers may keep
    them (e.g. put them straight into messages).

    Attributes:
        position_ned: m, local NED.
        velocity_ned: m/s, NED.
        accel_ned: m/s², NED kinematic acceleration of the last step (0 while resting on the
            ground; gravity included, so free fall reads (0, 0, +g)).
        q: attitude, rotation body FRD → NED, Hamilton (w, x, y, z), unit norm.
        rates_frd: rad/s, body angular velocity about FRD x, y, z.
        on_ground: True while the ground carries the vehicle.
        time_s: simulated time integrated so far, s.
    """

    position_ned: Vec3
    velocity_ned: Vec3
    accel_ned: Vec3
    q: Quat
    rates_frd: Vec3
    on_ground: bool
    time_s: float

    def step(self, actuator_commands: Sequence[float], dt_s: float) -> None:
        """Advance the state by ``dt_s`` seconds (> 0) with the given commands held.

        ``actuator_commands[i]`` drives actuator i: a float, NaN = stopped; missing entries are
        stopped too, extra entries are ignored.
        """
        ...

    def reset(self, position_ned: Vec3 = ZERO3, yaw: float = 0.0) -> None:
        """Put the vehicle at rest at ``position_ned`` (m), level, heading ``yaw`` (rad)."""
        ...
