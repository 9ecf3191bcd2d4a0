"""QGroundControl .params export/import and the ``fcu-emu params`` command."""

from __future__ import annotations

import struct

import pytest

from fcu.params import Parameters, param_float, param_int
from fcu.params.qgc import QgcParamsError, export_qgc, import_qgc, parse_qgc
from fcu.params.storage import read_param_file, save_params
from hil.cli_params import main as params_main


def make_params() -> Parameters:
    return Parameters([
        param_int("MAV_SYS_ID", 1, 1, 250),
        param_int("MAV_COMP_ID", 1, 1, 250),
        param_int("SYS_AUTOSTART", 4001, 0, 9999999),
        param_float("MPC_XY_VEL_MAX", 12.0, 0.0, 20.0),
        param_float("MPC_THR_HOVER", 0.5, 0.1, 0.8),
        param_int("WEIRD_INT", 0),
        param_float("TINY", 0.0),
    ])


def test_export_format_is_qgcs():
    p = make_params()
    text = export_qgc(p)
    lines = text.splitlines()
    assert lines[0] == "# Onboard parameters for Vehicle 1"
    assert lines[2] == "# Stack: PX4 Pro" and lines[7] == "# Vehicle-Id Component-Id Name Value Type"
    assert "1\t1\tMPC_XY_VEL_MAX\t12.000000000000000000\t9" in lines
    assert "1\t1\tSYS_AUTOSTART\t4001\t6" in lines
    assert len([ln for ln in lines if not ln.startswith("#")]) == len(p)


def test_round_trip_is_bit_exact_for_int32_and_float32():
    p = make_params()
    p.set("WEIRD_INT", 2139095041)            # a signalling-NaN bit pattern
    p.set("MPC_THR_HOVER", struct.unpack("<f", struct.pack("<f", 0.1234567))[0])
    p.set("TINY", struct.unpack("<f", struct.pack("<f", 3.3e-6))[0])
    text = export_qgc(p)
    q = make_params()
    report = import_qgc(q, text)
    assert report.ok and len(report.applied) == len(p)
    for name in p.names():
        fmt = "<i" if isinstance(p[name], int) else "<f"
        assert struct.pack(fmt, q[name]) == struct.pack(fmt, p[name]), name


def test_sysid_mismatch_rejects_everything_with_qgcs_message():
    text = export_qgc(make_params(), sysid=3)
    q = make_params()
    q.set("MPC_XY_VEL_MAX", 5.0)
    with pytest.raises(QgcParamsError) as exc:
        import_qgc(q, text.replace("12.000000000000000000", "7.0"))
    assert str(exc.value) == ("The parameters in the stream have been saved from System Id 3, "
                              "but the current vehicle has the System Id 1.")
    assert q["MPC_XY_VEL_MAX"] == 5.0


def test_skips_comments_bad_lines_and_lists_missing_and_type_errors():
    text = "\n".join([
        "# comment\t1\t1\tX\t1",
        "1\t1\tMPC_XY_VEL_MAX\t3.5\t9",
        "1 1 SYS_AUTOSTART 4002 6",            # spaces, not tabs: skipped
        "1\t1\tNO_SUCH\t1\t6",
        "1\t1\tSYS_AUTOSTART\t4014\t9",         # type mismatch
        "1\t2\tMPC_THR_HOVER\t0.3\t9",          # another component
        "1\t1\tMPC_THR_HOVER\t0.95\t9",         # out of range
        "1\t1\tWEIRD_INT\t-1\t6",
        "1\t1\tTOO\tMANY\tCOLS\t6",
    ])
    assert len(parse_qgc(text)) == 6
    p = make_params()
    r = import_qgc(p, text)
    assert r.applied == ["MPC_XY_VEL_MAX", "WEIRD_INT"]
    assert r.missing == ["1:NO_SUCH", "2:MPC_THR_HOVER"] and r.type_errors == ["1:SYS_AUTOSTART"]
    assert len(r.value_errors) == 1 and "maximum" in r.value_errors[0]
    assert "not currently on the vehicle: 1:NO_SUCH 2:MPC_THR_HOVER" in r.summary()
    assert p["MPC_XY_VEL_MAX"] == 3.5 and p["WEIRD_INT"] == -1 and p["SYS_AUTOSTART"] == 4001


def test_cli_import_then_export(tmp_path, capsys):
    qgc = tmp_path / "in.params"
    qgc.write_text("1\t1\tMPC_THR_HOVER\t0.420000000000000000\t9\n1\t1\tMPC_XY_VEL_MAX\t10\t9\n")
    store = tmp_path / "parameters.bson"
    assert params_main(["import", str(qgc), "--to", str(store)]) == 0
    assert set(read_param_file(store)) == {"MPC_THR_HOVER", "MPC_XY_VEL_MAX"}
    out = tmp_path / "out.params"
    assert params_main(["export", str(out), "--from", str(store)]) == 0
    text = out.read_text()
    assert "1\t1\tMPC_THR_HOVER\t0.419999986886978149\t9" in text
    assert "1\t1\tMPC_XY_VEL_MAX\t10.000000000000000000\t9" in text
    assert "1\t1\tSYS_AUTOSTART\t4001\t6" in text


def test_cli_exit_codes(tmp_path, capsys):
    store = tmp_path / "parameters.bson"
    bad = tmp_path / "bad.params"
    bad.write_text("1\t1\tNO_SUCH\t1\t6\n1\t1\tMPC_THR_HOVER\t0.45\t9\n")
    assert params_main(["import", str(bad), "--to", str(store)]) == 1
    assert "NO_SUCH" in capsys.readouterr().err
    assert read_param_file(store) == {"MPC_THR_HOVER": pytest.approx(0.45)}
    other = tmp_path / "other.params"
    other.write_text("2\t1\tMPC_THR_HOVER\t0.3\t9\n")
    before = store.read_bytes()
    assert params_main(["import", str(other), "--to", str(store)]) == 2
    assert "System Id 2" in capsys.readouterr().err and store.read_bytes() == before
    store.write_bytes(before[:-3])
    assert params_main(["export", "-", "--from", str(store)]) == 2
    assert "truncated" in capsys.readouterr().err


def test_cli_export_uses_stored_airframe(tmp_path, capsys):
    p = make_params()
    p.set("SYS_AUTOSTART", 4001)
    store = tmp_path / "p.bson"
    save_params(p, store, save_all=True)
    assert params_main(["export", "-", "--from", str(store), "--airframe", "999"]) == 2
    assert "no airframe 999" in capsys.readouterr().err
