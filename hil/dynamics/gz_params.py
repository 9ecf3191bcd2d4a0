"""Parameters of PX4's Gazebo bridge output group, read by the gz vehicle models
(``src/modules/simulation/gz_bridge/module.yaml`` and ``parameters.yaml``; per-channel parameters
generated as ``Tools/module_config/generate_params.py`` does: FUNC, DIS, MIN, MAX, FAIL).

SIM_GZ_EC_* values are rotor speeds in rad/s (the gz motor model's velocity reference);
MIN > MAX reverses a channel's range, as in PX4's mixer module.
"""

from __future__ import annotations

from fcu.output.params import FUNCTION_VALUES
from fcu.params import ParamDef, param_bool, param_int

NUM_CHANNELS = 8
"""SIM_GZ_EC channels (PX4 gz_bridge module.yaml ``num_channels``)."""


def _esc_group() -> list[ParamDef]:
    out: list[ParamDef] = []
    for n in range(1, NUM_CHANNELS + 1):
        out += [
            param_int(f"SIM_GZ_EC_FUNC{n}", 0, description=f"ESC {n} Output Function",
                      values=FUNCTION_VALUES),
            param_int(f"SIM_GZ_EC_DIS{n}", 0, 0, 1000, "", f"ESC {n} Disarmed Value"),
            param_int(f"SIM_GZ_EC_MIN{n}", 0, 0, 1000, "", f"ESC {n} Minimum Value"),
            param_int(f"SIM_GZ_EC_MAX{n}", 1000, 0, 1000, "", f"ESC {n} Maximum Value"),
            param_int(f"SIM_GZ_EC_FAIL{n}", -1, -1, 1000, "", f"ESC {n} Failsafe Value"),
        ]
    return out


PARAMS: tuple[ParamDef, ...] = (
    param_bool("SIM_GZ_EN", False, "Simulator Gazebo bridge enable", reboot_required=True),
    *_esc_group(),
)
