"""The logger over a real lockstep flight (issue 10 §3): one ULog per arm cycle under
``log/YYYY-MM-DD/HH_MM_SS.ulg``, read back by pyulog and its CLIs, with PX4's topic names,
monotonic timestamps, the parameters and their change, the STATUSTEXTs, and byte-identical
output for an identical run."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fcu.logger.files import list_logs
from tests.scenario.logflight import CHANGED_PARAM, fly_and_log

pyulog = pytest.importorskip("pyulog")

FLIGHT_REVIEW_TOPICS = (
    "vehicle_local_position", "vehicle_local_position_setpoint", "vehicle_attitude",
    "vehicle_attitude_setpoint", "vehicle_rates_setpoint", "vehicle_angular_velocity", "actuator_motors",
    "vehicle_status", "battery_status", "input_rc", "manual_control_setpoint", "vehicle_gps_position",
    "sensor_combined",
)
BIN = Path(sys.executable).parent


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("run")
    scenario, path = fly_and_log(run_dir)
    return run_dir, scenario, path


@pytest.fixture(scope="module")
def ulog(flight):
    return pyulog.ULog(str(flight[2]))


def test_one_log_per_arm_cycle_named_by_date_and_time(flight):
    run_dir, scenario, path = flight
    assert path.parent.parent == run_dir / "log"
    assert re.fullmatch(r"\d{4}-\d{2}-\d{2}", path.parent.name)
    assert re.fullmatch(r"\d{2}_\d{2}_\d{2}\.ulg", path.name)
    assert [entry.path for entry in list_logs(run_dir)] == [path]
    assert (6, f"[logger] file: {path}") in scenario.final_texts


def test_header_info_and_flags(flight, ulog):
    assert flight[2].read_bytes()[:8] == b"ULog\x01\x12\x35\x01"
    info = ulog.msg_info_dict
    assert info["sys_name"] == "PX4" and info["ver_hw"] == "PX4_SITL"
    assert info["ver_sw_release"] == 0x010F00FF
    for key in ("ver_sw", "sys_uuid", "sys_toolchain", "sys_toolchain_ver", "sys_os_name", "time_ref_utc"):
        assert key in info, key
    assert ulog.has_default_parameters


def test_flight_review_topics_are_there_with_monotonic_timestamps(ulog):
    by_name = {d.name: d for d in ulog.data_list}
    missing = [t for t in FLIGHT_REVIEW_TOPICS if t not in by_name]
    assert not missing, missing
    for d in ulog.data_list:
        ts = d.data["timestamp"]
        assert len(ts) > 0 and np.all(np.diff(ts.astype(np.int64)) >= 0), d.name
    lpos = by_name["vehicle_local_position"].data
    assert lpos["x"].max() > 3.0 and lpos["z"].min() < -3.5  # flew to (4, 2, -4)
    status = by_name["vehicle_status"].data
    assert 14 in set(status["nav_state"]) and 2 in set(status["arming_state"])
    sc = by_name["sensor_combined"].data
    assert abs(np.median(sc["accelerometer_m_s2[2]"]) + 9.8) < 0.5
    att = by_name["vehicle_attitude"].data
    assert np.median(np.diff(att["timestamp"])) == pytest.approx(50_000, abs=5_000)  # PX4's 50 ms


def test_parameters_and_their_change_are_logged(flight, ulog):
    scenario = flight[1]
    params = scenario.vehicle.params
    assert set(ulog.initial_parameters) == set(params.names())
    name, value = CHANGED_PARAM
    assert ulog.initial_parameters[name] != value
    assert [(n, v) for _, n, v in ulog.changed_parameters] == [(name, pytest.approx(value))]
    assert isinstance(ulog.initial_parameters["MAV_SYS_ID"], int)


def test_statustexts_are_logged_messages(ulog):
    texts = [(m.log_level_str(), m.message) for m in ulog.logged_messages]
    assert ("INFO", "Armed by external command") in texts
    assert any(t.startswith("[logger] file: ") for _, t in texts)
    assert ("INFO", "Disarmed by landing") in texts or any("Disarmed" in t for _, t in texts)


def _run(tool: str, *args: str) -> str:
    exe = shutil.which(tool, path=str(BIN)) or shutil.which(tool)
    assert exe, f"{tool} not installed (pyulog)"
    out = subprocess.run([exe, *args], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_pyulog_command_line_tools_read_the_log(flight, tmp_path):
    path = str(flight[2])
    info = _run("ulog_info", "-v", path)
    assert "vehicle_local_position" in info and "sys_name: PX4" in info
    params = _run("ulog_params", "-f", "qgc", path)
    assert re.search(r"^1\t1\tMAV_SYS_ID\t1\t6$", params, re.M)
    _run("ulog2csv", "-o", str(tmp_path), path)
    csvs = {p.name for p in tmp_path.glob("*.csv")}
    assert f"{flight[2].stem}_vehicle_local_position_0.csv" in csvs


def test_the_same_flight_logs_the_same_data(ulog, tmp_path):
    _, again = fly_and_log(tmp_path)
    other = pyulog.ULog(str(again))
    assert [(d.name, d.multi_id) for d in other.data_list] == [(d.name, d.multi_id) for d in ulog.data_list]
    for a, b in zip(ulog.data_list, other.data_list, strict=True):
        assert a.data.keys() == b.data.keys()
        for key in a.data:
            assert np.array_equal(a.data[key], b.data[key], equal_nan=a.data[key].dtype.kind == "f"), \
                (a.name, key)
    assert other.initial_parameters == ulog.initial_parameters
    assert other.changed_parameters == ulog.changed_parameters
