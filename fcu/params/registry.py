"""Every parameter the autopilot declares, collected from the modules that own them.

Each module keeps its parameters next to its code in a ``params.py`` with a ``PARAMS`` tuple.
This list is explicit on purpose: nothing is discovered by scanning or by user-given names.
"""

from __future__ import annotations

import importlib

from fcu.params.schema import ParamDef

PARAM_MODULES: tuple[str, ...] = (
    "fcu.system_params",
    "fcu.commander.params",
    "fcu.commander.failure_detector_params",
    "fcu.navigation.params",
    "fcu.control.mc.params",
    "fcu.control.mc.hover_thrust_estimator_params",
    "fcu.control.fw.params",
    "fcu.control.fw.position_params",
    "fcu.control.rover.params",
    "fcu.navigation.navigator_params",
    "fcu.allocation.params",
    "fcu.estimator.params",
    "fcu.land_detector.params",
    "fcu.airspeed_selector.params",
    "fcu.mavlink.params",
    "fcu.rc.params",
    "fcu.output.params",
    "fcu.dds.params",
    "fcu.logger.params",
)


def fcu_definitions() -> list[ParamDef]:
    """All autopilot parameter definitions (not yet sorted; the store sorts by name)."""
    defs: list[ParamDef] = []
    for mod in PARAM_MODULES:
        defs.extend(importlib.import_module(mod).PARAMS)
    return defs
