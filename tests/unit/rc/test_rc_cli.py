"""``fcu-emu sim/bench --rc URL``: receivers opened by URL, bad URLs exit 2 with a clear error."""

from __future__ import annotations

import pytest

from hil.cli import main

BASE = ["--no-sitl-links", "--lockstep", "--duration", "0.2"]


@pytest.mark.parametrize("url,expect", [
    ("bogus://", "unknown rc input scheme 'bogus'"),
    ("sbus:///dev/nonexistent-rc-port", "cannot open RC port"),
    ("virtual+sbus://?period_ms=x", "period_ms"),
    ("virtual+crsf://?wrong=1", "wrong"),
])
def test_bad_rc_url_exits_2(capsys, url, expect):
    assert main(["sim", "--rc", url, *BASE]) == 2
    err = capsys.readouterr().err
    assert f"cannot open RC input {url}" in err and expect in err


@pytest.mark.parametrize("command", ["sim", "bench"])
def test_virtual_receivers_run(capsys, command):
    assert main([command, "--rc", "virtual+sbus://", "--rc", "virtual+crsf://?period_ms=4", *BASE]) == 0
    out = capsys.readouterr().out
    assert "RC      rc_input virtual+sbus://" in out and "RC      crsf_rc virtual+crsf://?period_ms=4" in out
