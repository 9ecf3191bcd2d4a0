"""PX4 BSON parameter file: layout, round trip, atomic replace, bad files, autosave."""

from __future__ import annotations

import os
import struct

import pytest

from fcu.params import Parameters, param_bool, param_float, param_int
from fcu.params.storage import (
    LoadReport,
    ParamAutosave,
    ParamStorageError,
    decode_bson,
    encode_bson,
    load_params,
    read_param_file,
    save_params,
    snapshot_baseline,
    write_atomic,
)


def make_params() -> Parameters:
    return Parameters([
        param_int("MAV_SYS_ID", 1, 1, 250),
        param_int("SYS_AUTOSTART", 4001, 0, 9999999),
        param_float("MPC_XY_VEL_MAX", 12.0, 0.0, 20.0),
        param_float("COM_RC_LOSS_T", 0.5, 0.0, 35.0),
        param_int("BIG_INT", 0),
        param_bool("COM_ARM_SWISBTN", False),
    ])


def test_bson_layout_is_px4s():
    data = encode_bson({"MAV_SYS_ID": 1, "MPC_XY_VEL_MAX": 12.0},
                       {"MAV_SYS_ID": make_params().type_of("MAV_SYS_ID"),
                        "MPC_XY_VEL_MAX": make_params().type_of("MPC_XY_VEL_MAX")})
    assert struct.unpack_from("<i", data)[0] == len(data) and data[-1] == 0
    assert data[4:20] == b"\x10MAV_SYS_ID\x00\x01\x00\x00\x00"
    assert data[20:] == b"\x01MPC_XY_VEL_MAX\x00" + struct.pack("<d", 12.0) + b"\x00"


def test_round_trip_only_non_defaults_exact(tmp_path):
    p = make_params()
    p.set("MPC_XY_VEL_MAX", 0.1)
    p.set("BIG_INT", 2139095041)          # sNaN bit pattern as float: must stay exact
    p.set("SYS_AUTOSTART", 4014)
    path = tmp_path / "parameters.bson"
    assert save_params(p, path) == 3
    assert set(read_param_file(path)) == {"MPC_XY_VEL_MAX", "BIG_INT", "SYS_AUTOSTART"}
    q = make_params()
    report = load_params(q, path)
    assert sorted(report.applied) == ["BIG_INT", "MPC_XY_VEL_MAX", "SYS_AUTOSTART"]
    assert q["BIG_INT"] == 2139095041 and q["SYS_AUTOSTART"] == 4014
    assert struct.pack("<f", q["MPC_XY_VEL_MAX"]) == struct.pack("<f", 0.1)


def test_save_all_writes_everything(tmp_path):
    p = make_params()
    assert save_params(p, tmp_path / "a.bson", save_all=True) == len(p)


def test_baseline_keeps_airframe_values_out_and_a_reset_to_default_in(tmp_path):
    p = make_params()
    p.set_default("COM_RC_LOSS_T", 1.0)            # airframe value
    base = snapshot_baseline(p)
    p.set("COM_RC_LOSS_T", 0.5)                   # user sets it back to the declared default
    path = tmp_path / "p.bson"
    save_params(p, path, base)
    assert read_param_file(path) == {"COM_RC_LOSS_T": 0.5}
    q = make_params()
    q.set_default("COM_RC_LOSS_T", 1.0)
    load_params(q, path)
    assert q["COM_RC_LOSS_T"] == 0.5


def test_unknown_names_skipped_bad_values_rejected(tmp_path):
    from fcu.params.schema import ParamType
    types = {"MAV_SYS_ID": ParamType.INT32, "NOT_A_PARAM": ParamType.INT32, "COM_RC_LOSS_T": ParamType.FLOAT,
             "SYS_AUTOSTART": ParamType.FLOAT, "COM_ARM_SWISBTN": ParamType.INT32}
    data = encode_bson({"MAV_SYS_ID": 251, "NOT_A_PARAM": 3, "COM_RC_LOSS_T": 2.0, "SYS_AUTOSTART": 4001.0,
                        "COM_ARM_SWISBTN": 1}, types)
    path = tmp_path / "p.bson"
    path.write_bytes(data)
    p = make_params()
    report = load_params(p, path)
    assert report.applied == ["COM_RC_LOSS_T", "COM_ARM_SWISBTN"]
    assert report.unknown == ["NOT_A_PARAM"]
    assert [n for n, _ in report.rejected] == ["MAV_SYS_ID", "SYS_AUTOSTART"]
    assert "above the maximum" in report.rejected[0][1] and "INT32" in report.rejected[1][1]
    assert "ignoring unrecognised parameter NOT_A_PARAM" in report.warnings
    assert p["MAV_SYS_ID"] == 1


@pytest.mark.parametrize("damage", ["truncate", "size", "type", "terminator", "empty", "name"])
def test_corrupted_file_is_a_clear_error_and_nothing_applied(tmp_path, damage):
    p = make_params()
    p.set("MPC_XY_VEL_MAX", 3.0)
    p.set("MAV_SYS_ID", 7)
    path = tmp_path / "p.bson"
    save_params(p, path)
    data = bytearray(path.read_bytes())
    if damage == "truncate":
        data = data[:-7]
    elif damage == "size":
        data[0] += 1
    elif damage == "type":
        data[4] = 0x07
    elif damage == "terminator":
        data[-1] = 1
    elif damage == "empty":
        data = bytearray()
    else:
        data[5:8] = b"\xff\xfe\xfd"
    path.write_bytes(bytes(data))
    q = make_params()
    with pytest.raises(ParamStorageError) as exc:
        load_params(q, path)
    assert str(path) in str(exc.value)
    assert q["MAV_SYS_ID"] == 1 and q["MPC_XY_VEL_MAX"] == 12.0
    assert path.read_bytes() == bytes(data), "loading never modifies the file"


def test_decode_rejects_duplicate_and_overrun():
    good = encode_bson({"A": 1}, {"A": make_params().type_of("MAV_SYS_ID")})
    body = good[4:-1] * 2
    with pytest.raises(ParamStorageError, match="twice"):
        decode_bson(struct.pack("<i", len(body) + 5) + body + b"\x00")
    with pytest.raises(ParamStorageError):
        decode_bson(struct.pack("<i", 12) + b"\x10AB\x00\x01\x00\x00")


def test_atomic_write_failure_leaves_old_file(tmp_path, monkeypatch):
    path = tmp_path / "p.bson"
    write_atomic(path, b"old")

    def boom(*_a):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        write_atomic(path, b"new")
    assert path.read_bytes() == b"old"


def test_stale_temp_file_is_ignored_and_overwritten(tmp_path):
    path = tmp_path / "p.bson"
    (tmp_path / "p.bson.tmp").write_bytes(b"garbage from a killed writer")
    p = make_params()
    p.set("MAV_SYS_ID", 3)
    save_params(p, path)
    assert not (tmp_path / "p.bson.tmp").exists()
    assert read_param_file(path) == {"MAV_SYS_ID": 3}


def test_autosave_debounces_in_simulated_time(tmp_path):
    p = make_params()
    path = tmp_path / "parameters.bson"
    auto = ParamAutosave(p, path)
    assert auto.load() == LoadReport()
    auto.update(0)
    assert not path.exists()
    p.set("MPC_XY_VEL_MAX", 5.0)
    auto.update(100_000)
    p.set("COM_RC_LOSS_T", 2.0)
    auto.update(300_000)
    assert not path.exists()
    auto.update(400_000)
    assert read_param_file(path) == {"MPC_XY_VEL_MAX": 5.0, "COM_RC_LOSS_T": 2.0} and auto.saves == 1
    auto.update(2_000_000)
    assert auto.saves == 1
    p.set("MAV_SYS_ID", 9)
    auto.close()
    assert read_param_file(path)["MAV_SYS_ID"] == 9


def test_autosave_restart_from_file(tmp_path):
    path = tmp_path / "parameters.bson"
    p = make_params()
    auto = ParamAutosave(p, path)
    p.set("BIG_INT", -5)
    auto.close()
    q = make_params()
    auto2 = ParamAutosave(q, path)
    report = auto2.load()
    assert report.applied == ["BIG_INT"] and q["BIG_INT"] == -5 and not auto2.dirty


def test_autosave_write_error_is_logged_and_retried(tmp_path):
    p = make_params()
    auto = ParamAutosave(p, tmp_path / "missing_dir" / "p.bson")
    p.set("MAV_SYS_ID", 2)
    auto.update(0)
    auto.update(400_000)
    assert auto.last_error and auto.saves == 0
    (tmp_path / "missing_dir").mkdir()
    auto.update(900_000)
    assert auto.saves == 0
    auto.update(1_500_000)
    assert auto.saves == 1 and auto.last_error is None


def test_preflight_storage_command(tmp_path):
    p = make_params()
    p.set_default("COM_RC_LOSS_T", 1.0)
    path = tmp_path / "p.bson"
    auto = ParamAutosave(p, path)
    p.set("MPC_XY_VEL_MAX", 3.0)
    assert auto.preflight_storage(1, armed=True) == 1 and not path.exists()
    assert auto.preflight_storage(1, armed=False) == 0
    assert read_param_file(path) == {"MPC_XY_VEL_MAX": 3.0}
    p.set("MPC_XY_VEL_MAX", 4.0)
    assert auto.preflight_storage(0, armed=False) == 0 and p["MPC_XY_VEL_MAX"] == 3.0
    p.set("COM_RC_LOSS_T", 9.0)
    assert auto.preflight_storage(2, armed=False) == 0
    assert p["MPC_XY_VEL_MAX"] == 12.0 and p["COM_RC_LOSS_T"] == 1.0, "reset to the airframe's value"
    auto.update(0)
    auto.update(400_000)
    assert read_param_file(path) == {}
    assert auto.preflight_storage(7, armed=False) == 3
