"""The vehicle-model contract (hil.vehicles.contract) on every registered model, and the
built-in registrations in pyproject.toml being the installed ones."""

import importlib.metadata as metadata
import tomllib
from pathlib import Path

from hil.vehicles import ENTRY_POINT_GROUP, find_vehicle, vehicle_names
from hil.vehicles.contract import TestRegisteredVehicles  # noqa: F401 - collected here

PYPROJECT = Path(__file__).resolve().parents[2] / "pyproject.toml"


def test_pyproject_vehicle_entry_points_are_installed():
    declared = tomllib.loads(PYPROJECT.read_text())["project"]["entry-points"][ENTRY_POINT_GROUP]
    installed = {ep.name: ep.value for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)}
    stale = {n: v for n, v in declared.items() if installed.get(n) != v}
    assert not stale, (f"pyproject.toml registers {stale} but the installed metadata has "
                       f"{installed}: reinstall (pip install -e .)")
    assert {"sihsim_quadx", "bench"} <= set(vehicle_names())


def test_builtin_entries():
    quad = find_vehicle("sihsim_quadx")
    bench = find_vehicle("bench")
    assert (quad.vehicle_type, quad.stationary) == ("multicopter", False)
    assert (bench.vehicle_type, bench.stationary) == ("multicopter", True)
    assert "entry point sihsim_quadx = hil.vehicles.builtin:SIHSIM_QUADX from fcu-emu" in quad.source
