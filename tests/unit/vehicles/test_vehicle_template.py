"""The from-scratch template model (hil/vehicles/_template.py) passes the contract, built as a
plugin author would: by ``module:Attr`` path and from the parameter store."""

from hil.vehicles import find_vehicle, vehicle_parameters
from hil.vehicles._template import VerticalLift
from hil.vehicles.contract import VehicleModelContract


class TestTemplateByPath(VehicleModelContract):
    vehicle = "hil.vehicles._template:TEMPLATE_ENTRY"


class TestTemplateHexa(VehicleModelContract):
    def make_model(self):
        return VerticalLift(rotors=6, mass_kg=2.0)


def test_template_reads_its_parameters():
    entry = find_vehicle("hil.vehicles._template:TEMPLATE_ENTRY")
    params = vehicle_parameters(entry, {"TPL_MASS": 2.0})
    model = entry.create(params)
    assert model.mass_kg == 2.0 and model.rotors == 4
    params.set("TPL_T_MAX", 8.0)
    model.apply_params(params)
    assert model.hover_thrust == 2.0 * 9.80665 / 32.0
