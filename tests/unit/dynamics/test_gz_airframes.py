"""Airframes 4001 (PX4's gz x500) and 10040 (SIH quad), and ``fcu-emu sim --airframe`` listing."""

import pytest

from hil.cli import main
from hil.dynamics.gz_multicopter import GzMulticopter
from hil.dynamics.multicopter import Multicopter
from hil.runner import VehicleConfig, build_parameters, resolve_vehicle


def test_4001_is_the_gz_x500_with_px4s_airframe_values():
    config = VehicleConfig(airframe=4001)
    entry = resolve_vehicle(config)
    params, _ = build_parameters(config)
    assert entry.name == "x500"
    model = entry.create(params)
    assert isinstance(model, GzMulticopter)
    assert params["MPC_THR_HOVER"] == pytest.approx(0.60) and params["SIM_GZ_EN"] == 1
    assert [params[f"CA_ROTOR{i}_PY"] for i in range(4)] == pytest.approx([0.22, -0.20, -0.22, 0.20])
    assert [params[f"SIM_GZ_EC_FUNC{n}"] for n in range(1, 5)] == [101, 102, 103, 104]
    esc = model.config.esc
    assert esc.minimum[:4] == (150.0,) * 4 and esc.maximum[:4] == (1000.0,) * 4


def test_10040_is_sihs_quad():
    config = VehicleConfig(airframe=10040)
    params, _ = build_parameters(config)
    entry = resolve_vehicle(config)
    assert entry.name == "sihsim_quadx"
    model = entry.create(params)
    assert isinstance(model, Multicopter)
    assert model.hover_thrust == pytest.approx(0.49, abs=0.005) and params["MPC_THR_HOVER"] == 0.5
    assert params["CA_ROTOR0_PX"] == 1.0 and params["CA_ROTOR2_KM"] == -0.05


def test_airframe_option_without_a_number_lists_the_airframes(capsys):
    assert main(["sim", "--airframe"]) == 0
    out = capsys.readouterr().out
    lines = {line.split()[0]: line.split()[1:] for line in out.splitlines()[2:]}
    assert lines["4001"][:2] == ["4001_gz_x500", "x500"]
    assert lines["10040"][:2] == ["10040_sihsim_quadx", "sihsim_quadx"]
