"""Vehicle models by name: Python entry points of group ``fcu_emu.vehicles``, or a path.

How a model is found (``fcu-emu sim --vehicle NAME``, an airframe's ``set PX4_SIM_MODEL NAME``,
:func:`find_vehicle`):

* ``NAME`` without a colon is looked up among the installed entry points of group
  :data:`ENTRY_POINT_GROUP`. The built-in models are registered exactly like a third-party one,
  in fcu-emu's own ``pyproject.toml``::

      [project.entry-points."fcu_emu.vehicles"]
      sihsim_quadx = "hil.vehicles.builtin:SIHSIM_QUADX"
      bench = "hil.vehicles.builtin:BENCH"

  A plugin package adds its own table the same way (its names must not clash with another
  installed one: a name two distributions register differently is an error). Entry points are
  package metadata: after adding or renaming one, reinstall the package
  (``pip install -e .`` for a checkout) or it is not found.
* ``module.path:Attr`` (with a colon) imports ``module.path`` and takes ``Attr`` — an explicit,
  user-given path, as with ``python -m``; nothing else is ever imported by name.

An entry point (or path) points at a :class:`hil.vehicles.entry.VehicleEntry` (factory from the
parameter store, vehicle type, one-line description, the model's own parameters and the
airframe defaults it needs), or at a model class, read as an entry (see
:func:`hil.vehicles.entry.entry_from_object`). The target module is imported only when that
name is asked for, or listed.

Errors are distinct: :class:`UnknownVehicle` (no such name; lists the registered ones) and
:class:`hil.vehicles.entry.VehiclePluginError` (the name exists but its module fails to import,
the object is not an entry or model class, or building the model fails).
"""

from __future__ import annotations

import importlib
import importlib.metadata as metadata
from dataclasses import dataclass

from hil.vehicles.entry import VehicleEntry, VehiclePluginError, entry_from_object

ENTRY_POINT_GROUP = "fcu_emu.vehicles"
DEFAULT_VEHICLE = "sihsim_quadx"
"""The model when neither ``--vehicle`` nor the airframe's ``PX4_SIM_MODEL`` names one."""
BENCH_VEHICLE = "bench"
"""The model of ``fcu-emu bench`` and ``fcu-emu sim --no-sim``."""


class UnknownVehicle(ValueError):
    """No registered vehicle has that name."""


def _entry_points() -> dict[str, list[metadata.EntryPoint]]:
    """Name -> its entry points with distinct values (more than one = a clash)."""
    found: dict[str, list[metadata.EntryPoint]] = {}
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        same = found.setdefault(ep.name, [])
        if all(other.value != ep.value for other in same):
            same.append(ep)
    return found


def _describe(ep: metadata.EntryPoint) -> str:
    dist = getattr(ep, "dist", None)
    owner = f" from {dist.name} {dist.version}" if dist is not None else ""
    return f"entry point {ep.name} = {ep.value}{owner}"


def vehicle_names() -> list[str]:
    """The registered names, sorted (nothing is imported)."""
    return sorted(_entry_points())


def find_vehicle(name: str) -> VehicleEntry:
    """The entry for a registered name or a ``module:Attr`` path.

    Raises:
        UnknownVehicle: no entry point has that name (the message lists the registered names).
        VehiclePluginError: the module fails to import, the attribute is missing, or the object
            is not a VehicleEntry or a model class.
    """
    name = name.strip()
    if ":" in name:
        module_name, _, attr = name.partition(":")
        return _load(name, module_name, attr, f"path {name}")
    eps = _entry_points()
    candidates = eps.get(name)
    if candidates and len(candidates) > 1:
        raise VehiclePluginError(f"vehicle {name!r} is registered more than once: "
                                 + "; ".join(_describe(ep) for ep in candidates))
    if not candidates:
        known = ", ".join(sorted(eps)) or "none"
        raise UnknownVehicle(
            f"unknown vehicle {name!r}; registered (entry point group {ENTRY_POINT_GROUP}): {known}. "
            f"A plugin is found once its package is installed; a model class can also be given as "
            f"module.path:Class")
    ep = candidates[0]
    module_name, _, attr = ep.value.partition(":")
    return _load(name, module_name.strip(), attr.strip(), _describe(ep))


def _load(name: str, module_name: str, attr: str, source: str) -> VehicleEntry:
    if not module_name or not attr:
        raise VehiclePluginError(f"vehicle {name!r} ({source}): expected module.path:Attr")
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:  # noqa: BLE001 - any import-time failure of a plugin
        raise VehiclePluginError(f"vehicle {name!r} ({source}) failed to import: "
                                 f"{type(exc).__name__}: {exc}") from exc
    obj = module
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise VehiclePluginError(f"vehicle {name!r} ({source}): module {module_name} has no "
                                     f"attribute {attr}") from None
    return entry_from_object(obj, name, source)


@dataclass(frozen=True, slots=True)
class VehicleListing:
    """One line of :func:`list_vehicles`: the entry, or why it could not be loaded."""

    name: str
    entry: VehicleEntry | None
    error: str | None = None


def list_vehicles() -> list[VehicleListing]:
    """Every registered vehicle, loaded (a broken plugin is listed with its error)."""
    out = []
    for name in vehicle_names():
        try:
            out.append(VehicleListing(name, find_vehicle(name)))
        except VehiclePluginError as exc:
            out.append(VehicleListing(name, None, str(exc)))
    return out


def format_vehicle_list(listings: list[VehicleListing]) -> str:
    """The text of ``fcu-emu sim --vehicle list``: name, type, description (or the error)."""
    width = max((len(v.name) for v in listings), default=4)
    lines = []
    for v in listings:
        if v.entry is None:
            lines.append(f"{v.name:{width}s}  BROKEN       {v.error}")
        else:
            lines.append(f"{v.name:{width}s}  {v.entry.vehicle_type:11s}  {v.entry.description}")
    return "\n".join(lines)
