"""Template of a vehicle model written from scratch: copy it into your package and grow it.

A deliberately small but complete model that passes :mod:`hil.vehicles.contract`: a
multicopter that only moves vertically (its attitude stays level, all rotors push straight up),
with a first-order motor lag and linear drag. It shows what every model must do:

* take ``motors`` / ``servos`` as PX4 sends them (any float: clamp, NaN = stopped; any length);
* keep its state as tuples in the frames its names say (NED, FRD), replaced on every step;
* stand on the ground plane z = 0 (no sinking) and report ``on_ground``;
* give the accelerometer reading (``specific_force_frd``) and its ``hover_thrust``;
* read its constants from the parameter store (``from_params`` / ``apply_params``), with its
  own parameters declared in ``PARAMS``;
* be registered: ``TEMPLATE_ENTRY`` is what an entry point of group ``fcu_emu.vehicles`` names,
  e.g. ``my_lift = "my_pkg.lift:TEMPLATE_ENTRY"`` in your ``pyproject.toml``.

Test it by subclassing :class:`hil.vehicles.contract.VehicleModelContract` (fcu-emu's own suite
does, in ``tests/unit/vehicles/test_vehicle_template.py``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from fcu.msg._types import IDENTITY_Q, ZERO3, Quat, Vec3
from fcu.params import Parameters, param_float
from hil.vehicles.entry import VehicleEntry

GRAVITY = 9.80665

PARAMS = (
    param_float("TPL_MASS", 1.2, 0.05, 50.0, "kg", "Template vehicle mass"),
    param_float("TPL_T_MAX", 4.0, 0.1, 200.0, "N", "Template thrust of one rotor at full command"),
    param_float("TPL_T_TAU", 0.05, 0.0, 1.0, "s", "Template motor time constant"),
    param_float("TPL_KDV", 0.5, 0.0, 20.0, "N/(m/s)", "Template linear drag"),
)


class VerticalLift:
    """A level multicopter that moves only along z (all rotors push along −z body = up).

    Args:
        rotors: number of motors it reads from ``motors``.
        mass_kg, thrust_max_n, motor_tau_s, drag_n_per_mps: its constants.
    """

    vehicle_type = "multicopter"
    PARAMS = PARAMS

    def __init__(self, rotors: int = 4, mass_kg: float = 1.2, thrust_max_n: float = 4.0,
                 motor_tau_s: float = 0.05, drag_n_per_mps: float = 0.5) -> None:
        self.rotors = rotors
        self._set(mass_kg, thrust_max_n, motor_tau_s, drag_n_per_mps)
        self.time_s = 0.0
        self.reset()

    @classmethod
    def from_params(cls, params: Parameters) -> VerticalLift:
        return cls(int(params["CA_ROTOR_COUNT"]), params["TPL_MASS"], params["TPL_T_MAX"],
                   params["TPL_T_TAU"], params["TPL_KDV"])

    def apply_params(self, params: Parameters) -> None:
        self._set(params["TPL_MASS"], params["TPL_T_MAX"], params["TPL_T_TAU"], params["TPL_KDV"])

    def _set(self, mass_kg: float, thrust_max_n: float, motor_tau_s: float, drag_n_per_mps: float) -> None:
        if not (mass_kg > 0.0 and thrust_max_n > 0.0 and self.rotors >= 1):
            raise ValueError("mass, thrust and rotor count must be > 0")
        self.mass_kg, self.thrust_max_n = float(mass_kg), float(thrust_max_n)
        self.motor_tau_s, self.drag_n_per_mps = float(motor_tau_s), float(drag_n_per_mps)
        h = self.mass_kg * GRAVITY / (self.thrust_max_n * self.rotors)
        self.hover_thrust: float | None = h if h <= 1.0 else None

    def reset(self, position_ned: Vec3 = ZERO3, yaw: float = 0.0) -> None:
        x, y, z = (float(v) for v in position_ned)
        if not all(math.isfinite(v) for v in (x, y, z, yaw)):
            raise ValueError(f"reset to a non-finite state {position_ned!r}, yaw {yaw!r}")
        self.position_ned: Vec3 = (x, y, min(z, 0.0))
        self.velocity_ned: Vec3 = ZERO3
        self.accel_ned: Vec3 = ZERO3
        self.q: Quat = (math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw)) if yaw else IDENTITY_Q
        self.rates_frd: Vec3 = ZERO3
        self.on_ground = z >= 0.0
        self._u = [0.0] * self.rotors

    def step(self, motors: Sequence[float], dt_s: float, servos: Sequence[float] = ()) -> None:
        if not dt_s > 0.0:
            if dt_s == 0.0:
                return
            raise ValueError(f"dt_s must be >= 0, not {dt_s!r}")
        alpha = 1.0 - math.exp(-dt_s / self.motor_tau_s) if self.motor_tau_s > 0.0 else 1.0
        thrust = 0.0
        for i in range(self.rotors):
            c = motors[i] if i < len(motors) else 0.0
            c = 0.0 if not c > 0.0 else min(c, 1.0)  # NaN, negative, -inf -> 0; +inf -> 1
            self._u[i] += alpha * (c - self._u[i])
            thrust += self.thrust_max_n * self._u[i]
        x, y, z = self.position_ned
        vz = self.velocity_ned[2]
        az = GRAVITY + (-thrust - self.drag_n_per_mps * vz) / self.mass_kg
        self.time_s += dt_s
        if z >= 0.0 and az >= 0.0:
            self.position_ned, self.velocity_ned, self.accel_ned = (x, y, 0.0), ZERO3, ZERO3
            self.on_ground = True
            return
        vz += az * dt_s
        z += vz * dt_s
        if z >= 0.0:
            z, vz = 0.0, min(vz, 0.0)
        self.on_ground = z >= 0.0
        self.position_ned, self.velocity_ned, self.accel_ned = (x, y, z), (0.0, 0.0, vz), (0.0, 0.0, az)

    def specific_force_frd(self) -> Vec3:
        return (0.0, 0.0, self.accel_ned[2] - GRAVITY)  # level: body z = NED z


TEMPLATE_ENTRY = VehicleEntry(
    name="vertical_lift",
    vehicle_type="multicopter",
    description="template: a level multicopter that only moves vertically",
    factory=VerticalLift.from_params,
    params=PARAMS,
)
