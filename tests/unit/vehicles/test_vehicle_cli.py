"""fcu-emu sim --vehicle: list, unknown name, broken plugin, refused vehicle types (in-process,
no SITL links)."""

import pytest

from hil.cli import main

FIXED_WING = '''
from hil.dynamics.bench import BenchVehicle


class Glider(BenchVehicle):
    """A glider on the ground."""

    vehicle_type = "fixedwing"
'''


def sim(*args: str) -> list[str]:
    return ["sim", "--lockstep", "--duration", "0.05", "--no-sitl-links", *args]


def test_vehicle_list(capsys):
    assert main(["sim", "--vehicle", "list"]) == 0
    out = capsys.readouterr().out
    assert any(line.split()[:2] == ["sihsim_quadx", "multicopter"] for line in out.splitlines())


def test_unknown_and_broken_vehicles_are_distinct_errors(capsys, tmp_path, monkeypatch):
    (tmp_path / "tst_cli_broken.py").write_text("import does_not_exist\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert main(sim("--vehicle", "nosuch")) == 2
    err = capsys.readouterr().err
    assert "unknown vehicle 'nosuch'" in err and "sihsim_quadx" in err
    assert main(sim("--vehicle", "tst_cli_broken:Model")) == 2
    err = capsys.readouterr().err
    assert "failed to import: ModuleNotFoundError: No module named 'does_not_exist'" in err


def test_type_without_controllers_is_refused_at_start(capsys, tmp_path, monkeypatch):
    from hil.startup import AUTOPILOT_APPS

    monkeypatch.setitem(AUTOPILOT_APPS, "fixedwing", None)
    (tmp_path / "tst_cli_glider.py").write_text(FIXED_WING)
    monkeypatch.syspath_prepend(str(tmp_path))
    assert main(sim("--vehicle", "tst_cli_glider:Glider")) == 2
    captured = capsys.readouterr()
    assert "is a fixedwing model" in captured.err and "rc.fw_apps" in captured.err
    assert "fcu-emu sim: PX4 airframe" not in captured.out  # never started


def test_no_sim_and_vehicle_exclude_each_other(capsys):
    assert main(sim("--no-sim", "--vehicle", "sihsim_quadx")) == 2
    assert "--no-sim" in capsys.readouterr().err


@pytest.mark.parametrize("args, name", [((), None), (("--vehicle", "sihsim_quadx"), "sihsim_quadx"),
                                        (("--no-sim",), "bench")])
def test_banner_names_the_vehicle(capsys, args, name):
    assert main(sim(*args)) == 0
    banner = capsys.readouterr().out.splitlines()[0]
    assert banner.startswith("fcu-emu sim: PX4 airframe ")
    assert ", vehicle " in banner and (name is None or f", vehicle {name}, " in banner)
