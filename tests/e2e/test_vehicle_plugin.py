"""The example vehicle plugin (examples/hexacopter_vehicle) as a user installs it: pip into a
target directory (offline: no dependencies, no build isolation), found through its
``fcu_emu.vehicles`` entry point once that directory is on PYTHONPATH.

Then: ``fcu-emu sim --vehicle list`` lists it, the plugin's own contract tests pass,
``pytest --pyargs hil.vehicles.contract`` covers it, ``fcu-emu sim --vehicle hexa_x`` starts
with it, and it flies a takeoff / hover / land over MAVLink (UDP loopback, lockstep) with the
six motors the allocator mixes for.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from fcu.msg import NavState
from fcu.msg.topics import actuator_motors
from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "hexacopter_vehicle"
FCU_EMU = Path(sys.executable).with_name("fcu-emu")
ACCEPTED = 0
MAV_CMD_NAV_TAKEOFF = 22
MAV_CMD_NAV_LAND = 21
NAN = float("nan")


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """The example pip-installed into a fresh target directory; returns that directory."""
    src = tmp_path_factory.mktemp("src") / "hexacopter_vehicle"
    shutil.copytree(EXAMPLE, src, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    target = tmp_path_factory.mktemp("site")
    done = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "--no-build-isolation", "--no-index",
         "--quiet", "--target", str(target), str(src)],
        capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert list(target.glob("fcu_emu_hexacopter_example-*.dist-info"))
    return target


def run(args: list[str], target: Path, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    path = os.pathsep.join(p for p in (str(target), os.environ.get("PYTHONPATH", "")) if p)
    env = dict(os.environ, PYTHONPATH=path, PYTHONUNBUFFERED="1")
    return subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def test_vehicle_list_shows_the_plugin(installed, tmp_path):
    done = run([str(FCU_EMU), "sim", "--vehicle", "list"], installed, tmp_path)
    assert done.returncode == 0, done.stderr
    lines = {line.split()[0]: line for line in done.stdout.splitlines()}
    assert "example plugin: PX4 Hex X hexacopter" in lines["hexa_x"]
    assert "multicopter" in lines["hexa_x"] and "sihsim_quadx" in lines and "bench" in lines


def test_the_plugins_own_contract_tests_pass(installed, tmp_path):
    done = run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(EXAMPLE / "tests")],
               installed, tmp_path)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert " passed" in done.stdout and "failed" not in done.stdout


def test_pyargs_contract_runs_on_every_installed_vehicle(installed, tmp_path):
    assert ".venv/bin/python -m pytest --pyargs hil.vehicles.contract" in (ROOT / "README.md").read_text()
    done = run([sys.executable, "-m", "pytest", "-v", "-p", "no:cacheprovider", "--pyargs",
                "hil.vehicles.contract"], installed, tmp_path)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    for name in ("hexa_x", "sihsim_quadx", "bench"):
        assert f"test_free_fall_gains_no_energy[{name}] PASSED" in done.stdout


def readme_vehicle_commands() -> list[list[str]]:
    """The ``[PYTHONPATH=/tmp/hexa] fcu-emu ...`` lines of the README's "Vehicle models"
    section, as argv lists (the pip line is what the ``installed`` fixture does)."""
    text = (ROOT / "README.md").read_text()
    section = text.split("## Vehicle models", 1)[1].split("\n## ", 1)[0]
    pip = "pip install --no-deps --no-build-isolation --target /tmp/hexa examples/hexacopter_vehicle"
    assert pip in section
    lines = [ln.split("#", 1)[0].removeprefix("PYTHONPATH=/tmp/hexa ").split() for ln in section.splitlines()
             if ln.startswith(("fcu-emu ", "PYTHONPATH=/tmp/hexa fcu-emu "))]
    assert len(lines) >= 4
    return lines


def test_readme_vehicle_commands_run(installed, tmp_path):
    """Each README command as shown (/tmp/hexa is the fixture's install directory); the ones
    that would fly forever on the SITL ports get ``--lockstep --duration 1 --no-sitl-links`` so
    they end (and never clash with other tests)."""
    for argv in readme_vehicle_commands():
        picks = argv[-2:-1] == ["--vehicle"] and argv[-1] != "list"
        bounded = [*argv, "--lockstep", "--duration", "1", "--no-sitl-links"] if picks else argv
        done = run([str(FCU_EMU), *bounded[1:]], installed, tmp_path)
        assert done.returncode == 0, f"{argv}: {done.stdout}{done.stderr}"
        if picks:
            banner = done.stdout.splitlines()[0]
            assert banner.startswith("fcu-emu sim: PX4 airframe 4001, ")
            assert f", vehicle {argv[-1]}, simulated dynamics, lockstep" in banner


def test_class_path_form_gives_the_same_vehicle(installed, monkeypatch):
    monkeypatch.syspath_prepend(str(installed))
    from hil.vehicles import find_vehicle, vehicle_parameters

    entry = find_vehicle("hexacopter_vehicle.model:Hexacopter")
    model = entry.create(vehicle_parameters(entry))
    assert model.num_rotors == 6 and entry.param_defaults["MAV_TYPE"] == 13


def test_hexacopter_takes_off_hovers_and_lands_over_mavlink(installed, monkeypatch):
    monkeypatch.syspath_prepend(str(installed))
    s = Scenario(VehicleConfig(vehicle="hexa_x"))
    try:
        v = s.vehicle
        assert v.vehicle_name == "hexa_x" and type(v.model).__name__ == "Hexacopter"
        assert v.params["CA_ROTOR_COUNT"] == 6 and v.params["MAV_TYPE"] == 13
        assert s.heartbeats()[-1].type == 13  # MAV_TYPE_HEXAROTOR
        assert [a.result for a in s.arm()] == [ACCEPTED]
        assert [a.result for a in s.command(MAV_CMD_NAV_TAKEOFF, NAN, 0, 0, NAN, NAN, NAN, NAN)] == [ACCEPTED]
        assert s.run(20.0, until=lambda: s.status.nav_state == NavState.AUTO_LOITER and s.pos.z < -2.3)
        motors = v.bus.latest(actuator_motors).control
        assert all(0.2 < m < 0.7 for m in motors[:6]) and all(m != m for m in motors[6:])
        zs = []
        for _ in range(50):
            s.run(0.1)
            zs.append(v.model.position_ned[2])
        assert all(abs(z + 2.5) < 0.3 for z in zs), f"hover altitude {min(zs):.2f}..{max(zs):.2f} m"
        assert max(map(abs, v.model.position_ned[:2])) < 0.5
        assert [a.result for a in s.command(MAV_CMD_NAV_LAND)] == [ACCEPTED]
        assert s.run(30.0, until=lambda: not s.status.armed), "not disarmed after landing"
        assert v.model.on_ground and v.model.position_ned[2] == 0.0
        s.run(1.5)
        assert s.heartbeats()[-1].base_mode & 128 == 0  # MAV_MODE_FLAG_SAFETY_ARMED clear
    finally:
        s.close()
