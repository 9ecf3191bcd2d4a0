"""``fcu-emu service install|uninstall`` into a temp root: the unit's content, systemd's own
verifier where available, and the sd_notify protocol on a real unix datagram socket."""

from __future__ import annotations

import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from hil.cli import main
from hil.service import SystemdNotifier, can_interfaces, unit_path

ROOT = Path(__file__).resolve().parents[3]
BENCH = ROOT / "config/pi/bench.toml"


def install(tmp_path, *extra: str) -> str:
    assert main(["service", "install", "--config", str(BENCH), "--root", str(tmp_path), *extra]) == 0
    return unit_path(tmp_path, "fcu-emu").read_text()


def test_unit_content(tmp_path):
    text = install(tmp_path, "--rt-priority", "50", "--cpu", "3")
    lines = text.splitlines()
    assert "Type=notify" in lines and "Restart=on-failure" in lines
    assert "WatchdogSec=5" in lines
    assert "BindsTo=sys-subsystem-net-devices-can0.device" in lines
    after = next(line for line in lines if line.startswith("After="))
    assert "sys-subsystem-net-devices-can0.device" in after
    assert "CPUSchedulingPolicy=fifo" in lines and "CPUSchedulingPriority=50" in lines
    assert "CPUAffinity=3" in lines and "LimitMEMLOCK=infinity" in lines
    assert "StandardOutput=journal" in lines and "WantedBy=multi-user.target" in lines
    exec_line = next(line for line in lines if line.startswith("ExecStart="))
    assert f"{sys.executable} -m hil bench --config {BENCH}" in exec_line
    assert "--rt-priority 50" in exec_line and "--cpu 3" in exec_line
    assert f"WorkingDirectory={BENCH.parent}" in lines


def test_no_fifo_unless_asked_and_no_can_without_can_outputs(tmp_path):
    cfg = tmp_path / "sim.toml"
    cfg.write_text('mavlink = ["serial:///dev/serial0"]\n')
    root = tmp_path / "root"
    assert main(["service", "install", "--config", str(cfg), "--root", str(root), "--mode", "sim"]) == 0
    text = unit_path(root, "fcu-emu").read_text()
    assert "CPUSchedulingPolicy" not in text and "BindsTo" not in text
    assert " -m hil sim --config " in text


def test_uninstall(tmp_path, capsys):
    install(tmp_path)
    assert main(["service", "uninstall", "--root", str(tmp_path)]) == 0
    assert not unit_path(tmp_path, "fcu-emu").exists()
    assert main(["service", "uninstall", "--root", str(tmp_path)]) == 0
    assert "not installed" in capsys.readouterr().out


@pytest.mark.parametrize("extra, words", [
    (["--rt-priority", "0"], "1..99"),
    (["--name", "bad name"], "bad unit name"),
    (["--can", "can0;rm"], "bad interface name"),
    (["--watchdog-sec", "0"], ">= 1"),
])
def test_bad_options_are_answered(tmp_path, capsys, extra, words):
    assert main(["service", "install", "--config", str(BENCH), "--root", str(tmp_path), *extra]) == 2
    assert words in capsys.readouterr().err


def test_missing_config_is_answered(tmp_path, capsys):
    assert main(["service", "install", "--config", str(tmp_path / "no.toml"), "--root", str(tmp_path)]) == 2
    assert "cannot read" in capsys.readouterr().err


def test_can_interfaces_from_outputs():
    assert can_interfaces({"output": ["dronecan+socketcan://can0?arm=1", "dronecan+socketcan://can1",
                                      "pwm+sysfs://pwmchip0", "dronecan+virtual://x"]}) == ["can0", "can1"]
    assert can_interfaces({"output": "dronecan+socketcan://can0"}) == ["can0"]


def test_systemd_analyze_verify(tmp_path):
    exe = shutil.which("systemd-analyze")
    if exe is None:
        pytest.skip("systemd-analyze not installed")
    install(tmp_path, "--rt-priority", "50", "--cpu", "1")
    proc = subprocess.run([exe, "verify", str(unit_path(tmp_path, "fcu-emu"))], capture_output=True,
                          text=True, timeout=60)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert "Unknown key" not in out and "nvalid" not in out and "ignoring" not in out, out


def test_sd_notify_over_a_unix_datagram_socket(tmp_path):
    path = tmp_path / "notify.sock"
    srv = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    srv.bind(str(path))
    srv.settimeout(2.0)
    t = [0.0]
    try:
        n = SystemdNotifier({"NOTIFY_SOCKET": str(path), "WATCHDOG_USEC": "2000000"}, wall=lambda: t[0])
        assert n.enabled and n.watchdog_s == 2.0
        assert n.ready("bench")
        assert srv.recv(256) == b"READY=1\nSTATUS=bench"
        n.update(0)
        assert srv.recv(256) == b"WATCHDOG=1"
        t[0] = 0.5
        n.update(1)                      # too early for the next ping
        t[0] = 1.01
        n.update(2)
        assert srv.recv(256) == b"WATCHDOG=1"
        assert n.stopping() and srv.recv(256) == b"STOPPING=1"
        n.close()
    finally:
        srv.close()


def test_sd_notify_without_a_socket_is_a_no_op():
    n = SystemdNotifier({})
    assert not n.enabled and not n.ready() and not n.stopping()
    n.update(0)
    bad = SystemdNotifier({"NOTIFY_SOCKET": "/nonexistent/sock", "WATCHDOG_USEC": "x"})
    assert bad.watchdog_s == 0 and not bad.ready() and bad.errors == 1
