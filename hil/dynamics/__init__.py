"""Vehicle dynamics: the :class:`VehicleModel` protocol and its models."""

from hil.dynamics.base import VehicleModel
from hil.dynamics.module import DynamicsModule
from hil.dynamics.multicopter import (
    GENERIC_QUAD_X,
    GRAVITY,
    Multicopter,
    MulticopterConfig,
    Rotor,
    multicopter_config_from_params,
    multicopter_from_params,
)

__all__ = [
    "GENERIC_QUAD_X", "GRAVITY", "DynamicsModule", "Multicopter", "MulticopterConfig", "Rotor",
    "VehicleModel", "multicopter_config_from_params", "multicopter_from_params",
]
