"""Helpers for RC tests: a parameter store with rc params plus test definitions of the
commander's COM_RC_IN_MODE / COM_RC_LOSS_T / COM_RC_STICK_OV (declared in fcu/commander)."""

from __future__ import annotations

from fcu.params import Parameters, param_float, param_int
from fcu.rc.params import PARAMS

COMMANDER_TEST_DEFS = (
    param_int("COM_RC_IN_MODE", 3, 0, 8, "", "Manual control input source"),
    param_float("COM_RC_LOSS_T", 0.5, 0.0, 35.0, "s", "Manual control loss timeout"),
    param_float("COM_RC_STICK_OV", 30.0, 5.0, 80.0, "%", "Stick override threshold"),
)

CALIBRATED = {"RC_CHAN_CNT": 8, "RC_MAP_ROLL": 1, "RC_MAP_PITCH": 2, "RC_MAP_THROTTLE": 3, "RC_MAP_YAW": 4}


def make_params(**values) -> Parameters:
    p = Parameters(PARAMS + COMMANDER_TEST_DEFS)
    for k, v in values.items():
        p.set(k, v)
    return p
