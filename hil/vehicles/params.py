"""The parameter store a vehicle model is built from: every fcu/hil parameter plus the model's
own, with the model's airframe defaults."""

from __future__ import annotations

from collections.abc import Mapping

from fcu.params import Parameters
from fcu.params.registry import fcu_definitions
from fcu.params.store import UnknownParameter
from hil.params import hil_definitions
from hil.vehicles.entry import VehicleEntry, VehiclePluginError


def declare_parameters(entry: VehicleEntry) -> Parameters:
    """A store of every fcu and hil parameter and ``entry.params``, at their defaults.
    VehiclePluginError if the model re-declares a parameter differently."""
    base = [*fcu_definitions(), *hil_definitions()]
    if entry.params:
        known = {d.name: d for d in base}
        for d in entry.params:
            if d.name in known and known[d.name] != d:
                raise VehiclePluginError(f"vehicle {entry.name!r} declares parameter {d.name}, which "
                                         f"fcu-emu already declares differently")
    return Parameters([*base, *entry.params])


def apply_vehicle_defaults(params: Parameters, entry: VehicleEntry) -> None:
    """``param set-default`` each of ``entry.param_defaults``; VehiclePluginError for an
    unknown name or a value out of range."""
    for name, value in entry.param_defaults.items():
        try:
            params.set_default(name, value)
        except UnknownParameter:
            raise VehiclePluginError(f"vehicle {entry.name!r} sets a default for unknown parameter "
                                     f"{name}") from None
        except ValueError as exc:
            raise VehiclePluginError(f"vehicle {entry.name!r}: default {name} = {value!r}: {exc}") from None


def vehicle_parameters(entry: VehicleEntry, values: Mapping[str, float | int] | None = None) -> Parameters:
    """The store a model is built from outside a run (tests, the contract suite): declared
    defaults, ``entry.param_defaults``, then ``values`` (set, as ``--param`` would)."""
    params = declare_parameters(entry)
    apply_vehicle_defaults(params, entry)
    for name, value in (values or {}).items():
        params.set(name, value)
    params.take_changed()
    return params
