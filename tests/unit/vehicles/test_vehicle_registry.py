"""hil.vehicles registry: names from entry points, module:Class paths, distinct errors; the
vehicle's parameters and defaults in build_parameters; PX4_SIM_MODEL in airframe files."""

import importlib.metadata as metadata
import textwrap

import pytest

from fcu.params.airframe import ParamFileError, airframe_sim_model, apply_param_file, parse_file_lines
from hil.clock import LockstepClock
from hil.runner import SimulatedVehicle, VehicleConfig, build_parameters, vehicle_name
from hil.vehicles import (
    ENTRY_POINT_GROUP,
    UnknownVehicle,
    VehicleEntry,
    VehiclePluginError,
    find_vehicle,
    format_vehicle_list,
    list_vehicles,
    vehicle_names,
    vehicle_parameters,
)
from hil.vehicles import registry as registry_mod

PLUGIN = '''
from fcu.params import param_float
from hil.dynamics.multicopter import Multicopter, multicopter_config_from_params
from hil.vehicles import VehicleEntry


class Heavy(Multicopter):
    """A quad made heavier by its own parameter.

    More text.
    """

    PARAMS = (param_float("TST_EXTRA_KG", 0.5, 0.0, 5.0, "kg", "Extra mass"),)
    PARAM_DEFAULTS = {"MPC_THR_HOVER": 0.6}

    @classmethod
    def from_params(cls, params):
        return cls(cls.config_from(params))

    @staticmethod
    def config_from(params):
        from dataclasses import replace
        c = multicopter_config_from_params(params)
        return replace(c, mass_kg=c.mass_kg + params["TST_EXTRA_KG"])

    def apply_params(self, params):
        self.set_config(self.config_from(params))


class NoType:
    pass


def not_a_model(params):
    return object()


BAD_FACTORY = VehicleEntry("bad", "multicopter", "returns no model", not_a_model)
NOT_AN_ENTRY = 42
'''


@pytest.fixture
def plugin(tmp_path, monkeypatch):
    (tmp_path / "tst_vehicle_plugin.py").write_text(PLUGIN)
    (tmp_path / "tst_broken_plugin.py").write_text("raise RuntimeError('boom at import')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    return tmp_path


def fake_entry_points(monkeypatch, *eps: tuple[str, str]):
    """The registry sees the installed entry points plus ``eps`` (name, value)."""
    real = metadata.entry_points(group=ENTRY_POINT_GROUP)
    made = metadata.EntryPoints([*real, *(metadata.EntryPoint(n, v, ENTRY_POINT_GROUP) for n, v in eps)])

    class FakeMetadata:
        EntryPoint = metadata.EntryPoint

        @staticmethod
        def entry_points(group=None):
            assert group == ENTRY_POINT_GROUP
            return made

    monkeypatch.setattr(registry_mod, "metadata", FakeMetadata)


def test_unknown_name_lists_the_registered_ones():
    with pytest.raises(UnknownVehicle, match="unknown vehicle 'hexa_nope'.*bench.*sihsim_quadx") as exc:
        find_vehicle("hexa_nope")
    assert not isinstance(exc.value, VehiclePluginError)


def test_a_path_whose_module_is_missing_or_broken_is_a_plugin_error(plugin):
    with pytest.raises(VehiclePluginError, match="failed to import: ModuleNotFoundError"):
        find_vehicle("no_such_pkg.models:Hexa")
    with pytest.raises(VehiclePluginError, match="failed to import: RuntimeError: boom at import"):
        find_vehicle("tst_broken_plugin:Anything")
    with pytest.raises(VehiclePluginError, match="has no attribute Missing"):
        find_vehicle("tst_vehicle_plugin:Missing")
    with pytest.raises(VehiclePluginError, match="no vehicle_type"):
        find_vehicle("tst_vehicle_plugin:NoType")
    with pytest.raises(VehiclePluginError, match="is a int, not a VehicleEntry"):
        find_vehicle("tst_vehicle_plugin:NOT_AN_ENTRY")


def test_entry_point_that_fails_to_import_is_a_plugin_error_not_unknown(plugin, monkeypatch):
    fake_entry_points(monkeypatch, ("broken", "tst_broken_plugin:X"), ("heavy", "tst_vehicle_plugin:Heavy"))
    assert {"broken", "heavy", "sihsim_quadx"} <= set(vehicle_names())
    with pytest.raises(VehiclePluginError, match=r"'broken' \(entry point broken = tst_broken_plugin:X"):
        find_vehicle("broken")
    listing = {v.name: v for v in list_vehicles()}
    assert listing["broken"].entry is None and "boom at import" in listing["broken"].error
    assert listing["heavy"].entry.description == "A quad made heavier by its own parameter."
    text = format_vehicle_list(list_vehicles())
    assert "broken" in text and "BROKEN" in text and "heavy" in text


def test_a_name_registered_twice_differently_is_an_error_for_that_name_only(monkeypatch):
    fake_entry_points(monkeypatch, ("twin", "a.b:C"), ("twin", "d.e:F"))
    with pytest.raises(VehiclePluginError, match="registered more than once"):
        find_vehicle("twin")
    assert find_vehicle("sihsim_quadx").name == "sihsim_quadx"


def test_class_path_is_read_as_an_entry(plugin):
    entry = find_vehicle("tst_vehicle_plugin:Heavy")
    assert entry.name == "tst_vehicle_plugin:Heavy" and entry.vehicle_type == "multicopter"
    assert [d.name for d in entry.params] == ["TST_EXTRA_KG"]
    params = vehicle_parameters(entry, {"TST_EXTRA_KG": 1.0})
    assert params["MPC_THR_HOVER"] == 0.6
    assert entry.create(params).config.mass_kg == 2.0


def test_bad_entries_and_factories():
    with pytest.raises(VehiclePluginError, match="vehicle_type 'boat'"):
        VehicleEntry("x", "boat", "d", lambda p: None)
    with pytest.raises(VehiclePluginError, match="one line"):
        VehicleEntry("x", "rover", "two\nlines", lambda p: None)
    entry = VehicleEntry("x", "multicopter", "d", lambda p: 1 / 0)
    with pytest.raises(VehiclePluginError, match="building the model failed: ZeroDivisionError"):
        entry.create(vehicle_parameters(find_vehicle("sihsim_quadx")))


def test_factory_returning_no_model_or_wrong_type(plugin):
    entry = find_vehicle("tst_vehicle_plugin:BAD_FACTORY")
    with pytest.raises(VehiclePluginError, match="is not a VehicleModel"):
        entry.create(vehicle_parameters(entry))
    quad = find_vehicle("sihsim_quadx")
    rover = VehicleEntry("r", "rover", "d", quad.factory)
    with pytest.raises(VehiclePluginError, match="the entry says rover, the model says multicopter"):
        rover.create(vehicle_parameters(quad))


def test_plugin_redeclaring_a_parameter_differently_is_refused():
    from fcu.params import param_float
    entry = VehicleEntry("x", "multicopter", "d", lambda p: None,
                         params=(param_float("SIH_MASS", 2.0, 0.0, None, "kg", "other"),))
    with pytest.raises(VehiclePluginError, match="declares parameter SIH_MASS, which fcu-emu already"):
        vehicle_parameters(entry)
    entry = VehicleEntry("x", "multicopter", "d", lambda p: None, param_defaults={"NOPE_PARAM": 1})
    with pytest.raises(VehiclePluginError, match="unknown parameter NOPE_PARAM"):
        vehicle_parameters(entry)


# --- airframe files and build_parameters -------------------------------------------------------

def test_airframe_set_px4_sim_model(tmp_path):
    f = tmp_path / "1234_test.params"
    f.write_text("# test\nset PX4_SIM_MODEL tst_vehicle_plugin:Heavy\nparam set-default MPC_THR_HOVER 0.42\n")
    assert airframe_sim_model(f) == "tst_vehicle_plugin:Heavy"
    params = vehicle_parameters(find_vehicle("sihsim_quadx"))
    assert apply_param_file(params, f) == ["MPC_THR_HOVER"]
    plain = tmp_path / "plain.params"
    plain.write_text("param set-default MPC_THR_HOVER 0.4\n")
    assert airframe_sim_model(plain) is None
    for bad, match in (("set PX4_SIMULATOR gz\n", "unknown start-script variable PX4_SIMULATOR"),
                       ("set PX4_SIM_MODEL\n", "expected 'set VARIABLE VALUE'"),
                       ("set PX4_SIM_MODEL a\nset PX4_SIM_MODEL b\n", "set twice")):
        with pytest.raises(ParamFileError, match=match):
            parse_file_lines(bad, "f")


def use_airframe(monkeypatch, tmp_path, text: str):
    f = tmp_path / "4999_test.params"
    f.write_text(textwrap.dedent(text))
    monkeypatch.setattr("hil.runner.airframe_path", lambda n: f)
    return f


def test_vehicle_choice_order(monkeypatch, tmp_path, plugin):
    use_airframe(monkeypatch, tmp_path, "param set-default MPC_THR_HOVER 0.5\n")
    assert vehicle_name(VehicleConfig(airframe=4999)) == "sihsim_quadx"
    use_airframe(monkeypatch, tmp_path, "set PX4_SIM_MODEL tst_vehicle_plugin:Heavy\n")
    assert vehicle_name(VehicleConfig(airframe=4999)) == "tst_vehicle_plugin:Heavy"
    assert vehicle_name(VehicleConfig(airframe=4999, vehicle="bench")) == "bench"


def test_airframe_naming_the_model_overrides_its_defaults(monkeypatch, tmp_path, plugin):
    use_airframe(monkeypatch, tmp_path, """\
        set PX4_SIM_MODEL tst_vehicle_plugin:Heavy
        param set-default MPC_THR_HOVER 0.7
        param set-default TST_EXTRA_KG 2.0
        """)
    params, _ = build_parameters(VehicleConfig(airframe=4999))
    assert params["MPC_THR_HOVER"] == 0.7 and params["TST_EXTRA_KG"] == 2.0


def test_vehicle_option_against_the_airframe_overrides_the_airframe(monkeypatch, tmp_path, plugin):
    use_airframe(monkeypatch, tmp_path, "param set-default MPC_THR_HOVER 0.7\n")
    config = VehicleConfig(airframe=4999, vehicle="tst_vehicle_plugin:Heavy", params={"TST_EXTRA_KG": 0.25})
    params, _ = build_parameters(config)
    assert params["MPC_THR_HOVER"] == 0.6 and params["TST_EXTRA_KG"] == 0.25
    config.params["MPC_THR_HOVER"] = 0.55
    params, _ = build_parameters(config)
    assert params["MPC_THR_HOVER"] == 0.55
    v = SimulatedVehicle(LockstepClock(), config, params=(params, None))
    assert v.vehicle_name == "tst_vehicle_plugin:Heavy" and v.model.config.mass_kg == 1.25
    assert v.world.name == "simulated dynamics (tst_vehicle_plugin:Heavy)"
    params.set("TST_EXTRA_KG", 1.0)  # the model rebuilds on a parameter change (apply_params)
    v.run_for(0.01)
    assert v.model.config.mass_kg == 2.0
    v.close()


def test_unknown_vehicle_in_airframe_fails_at_build(monkeypatch, tmp_path):
    use_airframe(monkeypatch, tmp_path, "set PX4_SIM_MODEL gz_nothing\n")
    with pytest.raises(UnknownVehicle, match="gz_nothing"):
        build_parameters(VehicleConfig(airframe=4999))
