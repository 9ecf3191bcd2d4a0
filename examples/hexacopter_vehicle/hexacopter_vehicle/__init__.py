"""An fcu-emu vehicle plugin: a hexacopter in PX4's Hex X layout (airframe 6001).

``HEXA_X`` is the registry entry the ``fcu_emu.vehicles`` entry point ``hexa_x`` names.
"""

from hexacopter_vehicle.model import HEXA_X, HEXA_X_ROTORS, PARAMS, Hexacopter

__all__ = ["HEXA_X", "HEXA_X_ROTORS", "PARAMS", "Hexacopter"]
