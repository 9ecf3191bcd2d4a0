"""Vehicle models as plugins: a registry by name (entry points ``fcu_emu.vehicles`` or
``module:Class`` paths), the entries' parameters, and the contract suite every model passes.

See :mod:`hil.vehicles.registry` for how a model is found and registered,
:mod:`hil.vehicles.contract` for the tests a plugin author runs on theirs.
"""

from hil.vehicles.entry import VehicleEntry, VehiclePluginError, entry_from_object
from hil.vehicles.params import vehicle_parameters
from hil.vehicles.registry import (
    BENCH_VEHICLE,
    DEFAULT_VEHICLE,
    ENTRY_POINT_GROUP,
    UnknownVehicle,
    VehicleListing,
    find_vehicle,
    format_vehicle_list,
    list_vehicles,
    vehicle_names,
)

__all__ = [
    "BENCH_VEHICLE", "DEFAULT_VEHICLE", "ENTRY_POINT_GROUP", "UnknownVehicle", "VehicleEntry",
    "VehicleListing", "VehiclePluginError", "entry_from_object", "find_vehicle",
    "format_vehicle_list", "list_vehicles", "vehicle_names", "vehicle_parameters",
]
