"""config/airframes: every file applies to the full parameter set; X500 V2 has PX4's values."""

from __future__ import annotations

import pytest

from fcu.params.airframe import AIRFRAMES_DIR, airframe_path, apply_param_file
from hil.runner import VehicleConfig, build_parameters


@pytest.mark.parametrize("path", sorted(AIRFRAMES_DIR.glob("*.params")), ids=lambda p: p.stem)
def test_every_airframe_file_applies(path):
    number = int(path.stem.split("_", 1)[0])
    assert airframe_path(number) == path
    params, _ = build_parameters(VehicleConfig(airframe=number))
    assert params["SYS_AUTOSTART"] == number
    assert apply_param_file(params, path)


def test_x500_v2_values_are_px4s():
    p, _ = build_parameters(VehicleConfig(airframe=4019))
    assert (p["MC_ROLLRATE_P"], p["MC_ROLLRATE_I"], p["MC_ROLLRATE_D"]) == (0.14, 0.3, 0.004)
    assert (p["CA_ROTOR0_PX"], p["CA_ROTOR0_PY"], p["CA_ROTOR3_KM"]) == (0.25, 0.25, -0.05)
    assert p["CA_ROTOR1_KM"] == 0.05, "rc.mc_defaults / declared default kept"
