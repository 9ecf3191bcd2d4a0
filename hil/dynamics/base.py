"""The vehicle-model protocol: what the simulator modules need from any dynamics.

Frames: the local frame is NED with its origin on the ground at the home position (the ground is
the plane z_ned = 0, z grows downwards); the body frame is FRD (x forward, y right, z down).
Positive roll is right wing down, positive pitch nose up, positive yaw nose right (clockwise
seen from above).

Inputs are PX4's two actuator topics as the control allocator publishes them, so a multicopter,
a fixed-wing, a VTOL or a rover model is written against the same call:

* ``motors`` = ``actuator_motors.control``: one entry per motor in CA_ROTORn / motor order,
  normalised thrust command in [0, 1] (reversible motors: [-1, 1]); NaN = stopped (disarmed).
* ``servos`` = ``actuator_servos.control``: one entry per servo in CA_SV_* order, normalised
  deflection in [-1, 1]; NaN = disarmed (the servo rests at its centre).

PX4 sends 12 motor and 8 servo slots with the unused ones NaN; a model uses the first entries it
has actuators for and ignores the rest. Any float may arrive (NaN, ±inf, out of range): a model
clamps to its range and never produces a non-finite state from a finite dt.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol, runtime_checkable

from fcu.msg._types import IDENTITY_Q, ZERO3, Quat, Vec3

VEHICLE_TYPES: tuple[str, ...] = ("multicopter", "fixedwing", "rover")
"""The values of :attr:`VehicleModel.vehicle_type` (VTOLs are "fixedwing" models with motors)."""


@runtime_checkable
class VehicleModel(Protocol):
    """A rigid body driven by PX4's normalised actuator commands; its true state for ground
    truth and sensor models.

    The state attributes are immutable tuples replaced on every ``step``, so readers may keep
    them (e.g. put them straight into messages).

    Attributes:
        vehicle_type: "multicopter" | "fixedwing" | "rover" (see :data:`VEHICLE_TYPES`): the
            autopilot apps the runner starts for it (PX4's rc.mc_apps / rc.fw_apps /
            rc.rover_apps).
        hover_thrust: the normalised motor command (same for every motor) that holds altitude
            at rest in still air; None for a vehicle that does not hover (fixed wing, rover, a
            test stand). The contract suite checks it.
        position_ned: m, local NED.
        velocity_ned: m/s, NED.
        accel_ned: m/s², NED kinematic acceleration of the last step (0 while resting on the
            ground; gravity included, so free fall reads (0, 0, +g)).
        q: attitude, rotation body FRD → NED, Hamilton (w, x, y, z), unit norm.
        rates_frd: rad/s, body angular velocity about FRD x, y, z.
        on_ground: True while the ground carries the vehicle.
        time_s: simulated time integrated so far, s (``reset`` does not rewind it).

    Optional (looked up with ``getattr``, not part of the protocol check):
        ``apply_params(params)``: called by :class:`hil.dynamics.DynamicsModule` when the
            parameter store changes; rebuild the model's constants, keep the state; raise
            ValueError to reject the new values (the old constants stay).
        ``motor_outputs``: per-motor output after the motor dynamics (normalised), for the
            ESC log.
    """

    vehicle_type: str
    hover_thrust: float | None
    position_ned: Vec3
    velocity_ned: Vec3
    accel_ned: Vec3
    q: Quat
    rates_frd: Vec3
    on_ground: bool
    time_s: float

    def step(self, motors: Sequence[float], dt_s: float, servos: Sequence[float] = ()) -> None:
        """Advance the state by ``dt_s`` seconds with the given commands held.

        Args:
            motors: ``actuator_motors.control`` (see the module docstring); missing entries
                are stopped, extra entries are ignored.
            dt_s: step, s; 0 is a no-op, negative or NaN raises ValueError. The simulator
                module calls it with at most 2.5 ms (400 Hz), every tick: keep it lean.
            servos: ``actuator_servos.control``; missing entries are centred.
        """
        ...

    def specific_force_frd(self) -> Vec3:
        """What an ideal accelerometer at the centre of mass reads, m/s², body FRD:
        Rᵀ(q)·(accel_ned − g_ned). At rest and level: (0, 0, −g); in free fall: 0."""
        ...

    def reset(self, position_ned: Vec3 = ZERO3, yaw: float = 0.0) -> None:
        """Put the vehicle at rest at ``position_ned`` (m; z ≥ 0 = on the ground at z = 0),
        level, heading ``yaw`` (rad), actuators stopped. A fresh model after the same reset and
        the same inputs must give the same state."""
        ...


def finite_pose(position_ned: Vec3, yaw: float) -> Vec3:
    """``position_ned`` (m NED) as a float tuple; ValueError if it or ``yaw`` (rad) is not finite
    (the check every model's ``reset`` makes)."""
    x, y, z = (float(v) for v in position_ned)
    if not all(math.isfinite(v) for v in (x, y, z, yaw)):
        raise ValueError(f"reset to a non-finite state {position_ned!r}, yaw {yaw!r}")
    return (x, y, z)


def yaw_quat(yaw: float) -> Quat:
    """The level attitude with heading ``yaw`` rad (w, x, y, z; NED → FRD)."""
    return (math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw))


def rest_pose(position_ned: Vec3, yaw: float) -> tuple[Vec3, Quat, bool]:
    """The pose of a model reset at rest: ``(position_ned, q, on_ground)`` with the position
    lifted to the ground (z ≤ 0; z ≥ 0 means standing on the ground at z = 0), level, heading
    ``yaw`` rad. ValueError for non-finite values (:func:`finite_pose`)."""
    x, y, z = finite_pose(position_ned, yaw)
    return (x, y, min(z, 0.0)), yaw_quat(yaw), z >= 0.0


def lag_alpha(dt_s: float, tau_s: float) -> float:
    """The gain of a discrete first-order lag (actuator response) for a step of ``dt_s`` s with
    time constant ``tau_s`` s: ``u += alpha·(command − u)``; ``tau_s`` ≤ 0 means no lag (1)."""
    return 1.0 - math.exp(-dt_s / tau_s) if tau_s > 0.0 else 1.0


class RigidBodyState:
    """Base of the models: the :class:`VehicleModel` state attributes at their start values (at
    the origin, level, at rest on the ground, ``time_s`` 0) and :meth:`_rest`, the common part
    of ``reset``."""

    def __init__(self) -> None:
        self.position_ned: Vec3 = ZERO3
        self.velocity_ned: Vec3 = ZERO3
        self.accel_ned: Vec3 = ZERO3
        self.q: Quat = IDENTITY_Q
        self.rates_frd: Vec3 = ZERO3
        self.on_ground = True
        self.time_s = 0.0

    def _rest(self, position_ned: Vec3, yaw: float) -> None:
        """At rest at :func:`rest_pose` (ValueError for non-finite values), all rates zero."""
        self.position_ned, self.q, self.on_ground = rest_pose(position_ned, yaw)
        self.velocity_ned = self.accel_ned = self.rates_frd = ZERO3
