"""The Pi deployment end to end: ``fcu-emu bench --config`` with the example file (devices
replaced by what this machine has), run under a NOTIFY_SOCKET as systemd would (READY=1,
watchdog pings from the loop, STOPPING=1), and ``fcu-emu service install`` into a temp root."""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

from tests.processes import popen

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "config/pi/bench.toml"


def local_copy(tmp_path: Path) -> tuple[Path, list[int]]:
    """config/pi/bench.toml with the Pi's devices replaced: the UARTs by ptys, can0 by
    python-can's virtual bus; parameter files made absolute, state kept in tmp_path."""
    table = tomllib.loads(BENCH.read_text())
    fds: list[int] = []

    def pty() -> str:
        m, s = os.openpty()
        fds.extend((m, s))
        return os.ttyname(s)

    text = BENCH.read_text()
    text = re.sub(r"serial:///dev/serial0", f"serial://{pty()}", text)
    text = re.sub(r"sbus:///dev/ttyAMA1", f"sbus://{pty()}", text)
    text = text.replace("dronecan+socketcan://can0", "dronecan+virtual://pi_can0")
    for name in table["params-file"]:
        text = text.replace(f'"{name}"', f'"{(BENCH.parent / name).resolve()}"')
    cfg = tmp_path / "bench.toml"
    cfg.write_text(text)
    return cfg, fds


def test_bench_config_runs_under_systemd_notify(tmp_path):
    cfg, fds = local_copy(tmp_path)
    sock_path = tmp_path / "notify"
    srv = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    srv.bind(str(sock_path))
    srv.settimeout(30.0)
    env = dict(os.environ, NOTIFY_SOCKET=str(sock_path), WATCHDOG_USEC="1000000", PYTHONUNBUFFERED="1")
    proc = popen([sys.executable, "-m", "hil", "bench", "--config", str(cfg)], cwd=ROOT, env=env,
                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        got = [srv.recv(256).decode()]
        assert got[0].startswith("READY=1"), got
        deadline = time.monotonic() + 30
        while got.count("WATCHDOG=1") < 3 and time.monotonic() < deadline:
            got.append(srv.recv(256).decode())
        assert got.count("WATCHDOG=1") >= 3
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=60)
        while "STOPPING=1" not in got:
            got.append(srv.recv(256).decode())
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
        srv.close()
        for fd in fds:
            os.close(fd)
    assert proc.returncode == 128 + signal.SIGTERM, out
    assert "fcu-emu bench: PX4 airframe" in out, out
    assert "output  dronecan+virtual://pi_can0?arm=1 (may arm)" in out, out
    assert "MAVLink normal" in out and "RC      rc_input sbus://" in out, out
    assert re.search(r"\d+ overruns \([\d.]+ % of \d+ ticks\)", out), out
    assert (tmp_path / "state").is_dir()


def test_service_install_into_a_temp_root(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "hil", "service", "install", "--config", str(BENCH),
                           "--root", str(tmp_path), "--rt-priority", "50"], cwd=ROOT,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    unit = tmp_path / "etc/systemd/system/fcu-emu.service"
    assert unit.exists() and "CPUSchedulingPolicy=fifo" in unit.read_text()
    assert "ip link set can0 up type can bitrate 1000000" in proc.stdout
