"""A registry entry: how to build one vehicle model and what it needs from the parameters."""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType

from fcu.params import Parameters
from fcu.params.schema import ParamDef
from hil.dynamics.base import VEHICLE_TYPES, VehicleModel

MODEL_MEMBERS: tuple[str, ...] = (
    "vehicle_type", "hover_thrust", "position_ned", "velocity_ned", "accel_ned", "q", "rates_frd",
    "on_ground", "time_s", "step", "specific_force_frd", "reset")
"""What :class:`hil.dynamics.base.VehicleModel` requires."""


class VehiclePluginError(ValueError):
    """A vehicle was found by name but could not be loaded or built (import error, wrong
    object, bad entry, a factory that failed or returned no VehicleModel)."""


@dataclass(frozen=True, slots=True)
class VehicleEntry:
    """One vehicle model in the registry.

    Attributes:
        name: the registry name (``--vehicle NAME``, ``set PX4_SIM_MODEL NAME``); set from the
            entry-point name or the ``module:Class`` path it was found by.
        vehicle_type: "multicopter" | "fixedwing" | "rover".
        description: one line for ``fcu-emu sim --vehicle list``.
        factory: ``factory(params) -> VehicleModel``: a model at rest at the origin, its
            constants read from the parameter store (which holds every fcu/hil parameter plus
            ``params``, with the airframe and ``param_defaults`` applied).
        params: the model's own parameters (PX4-style schema: ``fcu.params.param_float`` /
            ``param_int``), declared in the store before the airframe is applied, so airframes,
            ``--param`` and MAVLink PARAM_SET reach them.
        param_defaults: ``param set-default`` values the model needs from the autopilot side,
            like the lines of a PX4 airframe: the rotor geometry the allocator mixes for
            (CA_ROTOR_COUNT, CA_ROTORn_*), MAV_TYPE, MPC_THR_HOVER. Applied before the airframe
            when the airframe names this model (``set PX4_SIM_MODEL``), after it when
            ``--vehicle`` picks the model against the airframe; ``--param`` always wins.
        stationary: True for a vehicle that never leaves its stand (the bench): the contract
            suite then checks it stays put instead of falling and hovering.
        source: where it came from (entry point and distribution, or the path), for messages.
    """

    name: str
    vehicle_type: str
    description: str
    factory: Callable[[Parameters], VehicleModel]
    params: tuple[ParamDef, ...] = ()
    param_defaults: Mapping[str, float | int] = field(default_factory=lambda: MappingProxyType({}))
    stationary: bool = False
    source: str = ""

    def __post_init__(self) -> None:
        if self.vehicle_type not in VEHICLE_TYPES:
            raise VehiclePluginError(f"vehicle {self.name!r}: vehicle_type {self.vehicle_type!r} is not one "
                                     f"of {', '.join(VEHICLE_TYPES)}")
        if not callable(self.factory):
            raise VehiclePluginError(f"vehicle {self.name!r}: factory {self.factory!r} is not callable")
        if "\n" in self.description.strip():
            raise VehiclePluginError(f"vehicle {self.name!r}: the description must be one line")
        object.__setattr__(self, "params", tuple(self.params))
        object.__setattr__(self, "param_defaults", MappingProxyType(dict(self.param_defaults)))

    def create(self, params: Parameters) -> VehicleModel:
        """Build the model; VehiclePluginError if the factory fails or returns something that
        is not a :class:`hil.dynamics.base.VehicleModel` of ``vehicle_type``."""
        try:
            model = self.factory(params)
        except Exception as exc:  # noqa: BLE001 - any plugin failure becomes one clear error
            raise VehiclePluginError(f"vehicle {self.name!r}{self._from()}: building the model failed: "
                                     f"{type(exc).__name__}: {exc}") from exc
        if not isinstance(model, VehicleModel):
            missing = [a for a in MODEL_MEMBERS if not hasattr(model, a)]
            raise VehiclePluginError(f"vehicle {self.name!r}{self._from()}: {type(model).__name__} is not a "
                                     f"VehicleModel (missing {', '.join(missing) or '?'})")
        if model.vehicle_type != self.vehicle_type:
            raise VehiclePluginError(f"vehicle {self.name!r}{self._from()}: the entry says "
                                     f"{self.vehicle_type}, the model says {model.vehicle_type}")
        return model

    def _from(self) -> str:
        return f" ({self.source})" if self.source else ""


def entry_from_object(obj: object, name: str, source: str) -> VehicleEntry:
    """The entry an entry point or ``module:Class`` path points at: a :class:`VehicleEntry`
    (renamed to ``name``), or a model class read as one: ``vehicle_type`` (class attribute),
    the first docstring line as description, ``PARAMS`` / ``PARAM_DEFAULTS`` class attributes
    if present, and ``cls.from_params(params)`` as factory if defined, else ``cls()``."""
    if isinstance(obj, VehicleEntry):
        return replace(obj, name=name, source=source)
    if inspect.isclass(obj):
        vehicle_type = getattr(obj, "vehicle_type", None)
        if not isinstance(vehicle_type, str):
            raise VehiclePluginError(f"vehicle {name!r} ({source}): class {obj.__qualname__} has no "
                                     f"vehicle_type class attribute")
        doc = (inspect.getdoc(obj) or obj.__qualname__).strip().splitlines()[0]
        from_params = getattr(obj, "from_params", None)
        factory = from_params if callable(from_params) else (lambda _params, cls=obj: cls())
        return VehicleEntry(name, vehicle_type, doc, factory, tuple(getattr(obj, "PARAMS", ())),
                            dict(getattr(obj, "PARAM_DEFAULTS", {})), source=source)
    raise VehiclePluginError(f"vehicle {name!r} ({source}) is a {type(obj).__name__}, not a VehicleEntry "
                             f"or a vehicle model class")
