"""The fcu-emu vehicle contract on this plugin, plus what is particular to it."""

import pytest

from hil.vehicles import find_vehicle, vehicle_parameters
from hil.vehicles.contract import VehicleModelContract


class TestHexaX(VehicleModelContract):
    vehicle = "hexa_x"


class TestHexaXHeavier(VehicleModelContract):
    vehicle = "hexa_x"
    param_values = {"HX_MASS": 2.5}


def test_registered_with_the_hex_x_geometry():
    entry = find_vehicle("hexa_x")
    model = entry.create(vehicle_parameters(entry))
    assert model.num_rotors == 6
    assert model.hover_thrust == pytest.approx(1.5 * 9.80665 / 36.0)
    assert entry.param_defaults["MPC_THR_HOVER"] == pytest.approx(model.hover_thrust, abs=1e-3)
    positions = [r.position_frd[:2] for r in model.config.rotors]
    assert positions[0] == (0.0, 0.275) and positions[2] == (0.2382, -0.1375)
    assert sum(r.km for r in model.config.rotors) == 0.0
