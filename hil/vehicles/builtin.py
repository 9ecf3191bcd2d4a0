"""The built-in vehicle models, registered in fcu-emu's ``pyproject.toml`` as entry points of
group ``fcu_emu.vehicles`` (the same way a plugin registers its own)."""

from __future__ import annotations

from hil.dynamics.bench import BenchVehicle
from hil.dynamics.fixedwing import SIHSIM_AIRPLANE
from hil.dynamics.multicopter import multicopter_from_params
from hil.dynamics.rover.entries import ROVER_ACKERMANN, ROVER_DIFFERENTIAL, ROVER_MECANUM
from hil.vehicles.entry import VehicleEntry

__all__ = ["BENCH", "ROVER_ACKERMANN", "ROVER_DIFFERENTIAL", "ROVER_MECANUM", "SIHSIM_AIRPLANE",
           "SIHSIM_QUADX"]

SIHSIM_QUADX = VehicleEntry(
    name="sihsim_quadx",
    vehicle_type="multicopter",
    description="PX4 SIH's quadcopter: rigid body from SIH_* physics and the CA_ROTORn_* geometry",
    factory=multicopter_from_params,
)
"""PX4's ``sihsim_quadx`` (airframe 10040): :class:`hil.dynamics.multicopter.Multicopter` with
SIH's parameters (declared by :mod:`hil.dynamics.params`) and the allocator's rotor geometry."""

BENCH = VehicleEntry(
    name="bench",
    vehicle_type="multicopter",
    description="a vehicle bolted to a test stand: never moves (fcu-emu bench, sim --no-sim)",
    factory=lambda _params: BenchVehicle(),
    stationary=True,
)
""":class:`hil.dynamics.bench.BenchVehicle`: the multicopter apps run, real ESCs spin, nothing
moves."""
