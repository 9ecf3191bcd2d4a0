"""The runner keeps parameters in ``--param-file`` and the CLI converts it to QGC files."""

from __future__ import annotations

import struct
import subprocess
import sys

from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario


def param_value(s: Scenario, name: str):
    before = len(s.client.of_type("PARAM_VALUE"))
    s.send(s.client.mav.param_request_read_encode(1, 1, name.encode(), -1))
    s.run(0.1)
    return [m for m in s.client.of_type("PARAM_VALUE")[before:] if m.param_id == name][-1]


def test_param_set_survives_a_restart_from_the_param_file(tmp_path):
    path = tmp_path / "parameters.bson"
    s = Scenario(VehicleConfig(param_file=path))
    try:
        s.send(s.client.mav.param_set_encode(1, 1, b"COM_OF_LOSS_T", 2.5, 9))
        raw = struct.unpack("<f", struct.pack("<i", 30))[0]
        s.send(s.client.mav.param_set_encode(1, 1, b"COM_DL_LOSS_T", raw, 6))
        s.run(1.0)
    finally:
        s.close()
    assert path.exists()
    s = Scenario(VehicleConfig(param_file=path))
    try:
        assert s.vehicle.params["COM_OF_LOSS_T"] == 2.5
        assert s.vehicle.params["COM_DL_LOSS_T"] == 30
        pv = param_value(s, "COM_OF_LOSS_T")
        assert pv.param_value == 2.5 and pv.param_type == 9
    finally:
        s.close()


def test_cli_exports_the_stored_file_as_qgc_params(tmp_path):
    path = tmp_path / "parameters.bson"
    s = Scenario(VehicleConfig(param_file=path, params={"MPC_XY_VEL_MAX": 7.5}))
    s.run(1.0)
    s.close()
    out = tmp_path / "vehicle.params"
    done = subprocess.run([sys.executable, "-m", "hil", "params", "export", str(out), "--from", str(path)],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    rows = [ln.split("\t") for ln in out.read_text().splitlines() if not ln.startswith("#")]
    lines = {row[2]: row for row in rows}
    assert float(lines["MPC_XY_VEL_MAX"][3]) == 7.5 and lines["MPC_XY_VEL_MAX"][4] == "9"
    assert lines["SYS_AUTOSTART"][3] == "4001" and lines["SYS_AUTOSTART"][4] == "6"
