"""``fcu-emu plot`` on the log of a lockstep flight (issue 10 §3 "Must show"): a PNG of the
requested size (read from its IHDR header), an HTML page with it inline, and a clear error for
a missing or broken log."""

from __future__ import annotations

import base64
import re
import struct
import subprocess
import sys
from pathlib import Path

import pytest

from tests.scenario.logflight import fly_and_log

pytest.importorskip("matplotlib")
pytest.importorskip("pyulog")
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def log(tmp_path_factory) -> Path:
    return fly_and_log(tmp_path_factory.mktemp("run"))[1]


def plot(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "hil", "plot", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)


def png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def test_png_of_the_default_and_a_chosen_size(log, tmp_path):
    out = tmp_path / "flight.png"
    r = plot(str(log), "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert f"wrote {out}" in r.stdout
    data = out.read_bytes()
    assert len(data) > 50_000 and png_size(data) == (1400, 2000)
    small = tmp_path / "small.png"
    assert plot(str(log), "-o", str(small), "--size", "800x1200").returncode == 0
    assert png_size(small.read_bytes()) == (800, 1200)


def test_html_page_with_the_image_inline(log, tmp_path):
    out = tmp_path / "flight.html"
    assert plot(str(log), "-o", str(out)).returncode == 0
    html = out.read_text()
    m = re.search(r"src='data:image/png;base64,([A-Za-z0-9+/=]+)'", html)
    assert m and png_size(base64.b64decode(m.group(1))) == (1400, 2000)


def test_missing_broken_or_badly_named_input_is_an_error_not_a_traceback(tmp_path):
    broken = tmp_path / "broken.ulg"
    broken.write_bytes(b"not a ulog at all")
    for args, code in (([str(tmp_path / "none.ulg")], 2), ([str(broken), "-o", str(tmp_path / "x.png")], 1),
                       ([str(broken), "-o", str(tmp_path / "x.jpg")], 2)):
        r = plot(*args)
        assert r.returncode == code, (args, r.stderr)
        assert "Traceback" not in r.stderr and r.stderr.startswith("fcu-emu plot")
    assert not (tmp_path / "x.png").exists()
