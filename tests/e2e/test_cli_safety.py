"""Every way to stop leaves outputs disarmed, and the CLI refuses what it cannot do safely
(issue 8), over real processes: ``fcu-emu bench``/``sim`` with sysfs PWM in a temp dir, a
MAVLink GCS on UDP loopback, pty pairs, two processes on the same ports."""

from __future__ import annotations

import os
import signal
import socket
import sys
import time
from pathlib import Path

import pytest
from pymavlink import mavutil

from tests.contract.fakes import make_sysfs_pwm
from tests.e2e.test_bench_cli import DISARMED_NS, NAN, Gcs, duty_ns, free_udp_port, wait_for
from tests.processes import popen
from tests.scenario.harness import join_statustexts

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
RIG = ROOT / "config/rigs/pi_sysfs_pwm_2esc.params"
ACTUATOR_TEST = 310
MOTOR1 = 1101.0


def run_cli(*args: str, timeout: float = 60.0) -> tuple[int, str]:
    proc = popen([sys.executable, "-m", "hil", *args], cwd=ROOT, env=dict(os.environ, PYTHONUNBUFFERED="1"),
                 stdout=__import__("subprocess").PIPE, stderr=__import__("subprocess").STDOUT, text=True)
    out, _ = proc.communicate(timeout=timeout)
    return proc.returncode, out


def start(args: list[str], ready: str = "output") -> tuple[object, list[str]]:
    import subprocess

    proc = popen([sys.executable, "-m", "hil", *args], cwd=ROOT, env=dict(os.environ, PYTHONUNBUFFERED="1"),
                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines: list[str] = []
    deadline = time.monotonic() + 30.0
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line.rstrip())
        if line.lstrip().startswith(ready):
            return proc, lines
    proc.kill()
    pytest.fail("fcu-emu did not start:\n" + "\n".join(lines))


def bench_with_rig(root: Path, gcs: Gcs, chips: tuple[str, ...] = ("pwmchip0",)) -> tuple[object, list[str]]:
    """``fcu-emu bench`` on the Pi sysfs rig file, one sysfs output per chip, armable."""
    port = free_udp_port()
    gcs.target = ("127.0.0.1", port)
    outputs = [a for chip in chips for a in ("--output", f"pwm+sysfs://{chip}?channels=0,1&root={root}&arm=1")]
    proc, lines = start(["bench", "--no-sitl-links", "--params-file", str(RIG),
                         "--mavlink", f"udp://127.0.0.1:{port}?remote=127.0.0.1:{gcs.port}", *outputs])
    while sum("output " in ln for ln in lines) < len(chips):
        lines.append(proc.stdout.readline().rstrip())
    return proc, lines


def duty(root: Path, chip: str, ch: int) -> int:
    text = (root / chip / f"pwm{ch}" / "duty_cycle").read_text().strip()
    return int(text) if text else 0


@pytest.mark.parametrize("sig", [signal.SIGHUP, signal.SIGQUIT, signal.SIGTERM, signal.SIGINT],
                         ids=["SIGHUP", "SIGQUIT", "SIGTERM", "SIGINT"])
def test_signal_during_a_motor_test_disarms(tmp_path, sig):
    make_sysfs_pwm(tmp_path)
    gcs = Gcs()
    proc, lines = bench_with_rig(tmp_path, gcs)
    try:
        assert "may arm" in lines[-1], lines
        assert wait_for(lambda: duty_ns(tmp_path, 0) == DISARMED_NS, 5.0)
        gcs.send(gcs.mav.heartbeat_encode(6, 8, 0, 0, 0, 4))
        assert gcs.command(ACTUATOR_TEST, 0.5, 5.0, NAN, NAN, MOTOR1, wait_s=10.0) == 0
        assert wait_for(lambda: duty_ns(tmp_path, 0) == 1_500_000, 3.0), duty_ns(tmp_path, 0)
        proc.send_signal(sig)
        out, _ = proc.communicate(timeout=15)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        gcs.close()
    assert proc.returncode == 128 + sig, out
    assert "outputs disarmed" in out
    assert [duty_ns(tmp_path, c) for c in (0, 1)] == [DISARMED_NS] * 2


def test_ctrl_c_again_during_shutdown_still_disarms_every_output(tmp_path):
    for chip in ("pwmchip0", "pwmchip1"):
        make_sysfs_pwm(tmp_path, chip)
    gcs = Gcs()
    proc, lines = bench_with_rig(tmp_path, gcs, chips=("pwmchip0", "pwmchip1"))
    try:
        gcs.send(gcs.mav.heartbeat_encode(6, 8, 0, 0, 0, 4))
        assert gcs.command(ACTUATOR_TEST, 0.5, 5.0, NAN, NAN, MOTOR1, wait_s=10.0) == 0
        both = lambda: duty(tmp_path, "pwmchip0", 0) == duty(tmp_path, "pwmchip1", 0) == 1_500_000  # noqa: E731
        assert wait_for(both, 3.0)
        for _ in range(6):  # an impatient user: Ctrl-C, Ctrl-C, Ctrl-C ...
            try:
                proc.send_signal(signal.SIGINT)
            except ProcessLookupError:
                break
            time.sleep(0.002)
        out, _ = proc.communicate(timeout=15)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        gcs.close()
    assert proc.returncode == 128 + signal.SIGINT, out
    assert "Traceback" not in out, out
    assert [duty(tmp_path, chip, c) for chip in ("pwmchip0", "pwmchip1") for c in (0, 1)] == [DISARMED_NS] * 4


@pytest.mark.parametrize("pace", [["--lockstep"], ["--speed", "2"]], ids=["lockstep", "speed2"])
def test_real_outputs_are_refused_off_real_time(tmp_path, pace):
    make_sysfs_pwm(tmp_path)
    rc, out = run_cli("sim", "--no-sitl-links", *pace, "--duration", "0.5",
                      "--output", f"pwm+sysfs://pwmchip0?channels=0,1&root={tmp_path}&arm=1")
    assert rc == 2, out
    assert f"real outputs run in real time only: {' '.join(pace)}" in out
    assert duty_ns(tmp_path, 0) == 0  # never opened
    rc, out = run_cli("sim", "--no-sitl-links", *pace, "--duration", "0.5", "--output", "virtual://twin")
    assert rc == 0, out


def test_output_without_functions_is_reported_at_start_and_as_statustext(tmp_path):
    gcs = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    gcs.bind(("127.0.0.1", 0))
    port = free_udp_port()
    mav = mavutil.mavlink.MAVLink(None)
    mav.robust_parsing = True
    try:
        proc, lines = start(["sim", "--no-sitl-links", "--output", "dronecan+virtual://unmapped?arm=1",
                             "--mavlink", f"udp://127.0.0.1:{port}?remote=127.0.0.1:{gcs.getsockname()[1]}"],
                            ready="WARNING")
        msgs: list = []
        texts: list[str] = []
        gcs.settimeout(0.2)
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and not any("rigs/dronecan_4esc.params" in t for t in texts):
            try:
                data = gcs.recv(65535)
            except TimeoutError:
                continue
            msgs += [m for m in mav.parse_buffer(data) or [] if m.get_type() == "STATUSTEXT"]
            texts = [text for _, text in join_statustexts(msgs)]
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=15)
    finally:
        gcs.close()
    warning = lines[-1]
    assert ("dronecan+virtual://unmapped?arm=1: no output function mapped "
            "(UAVCAN_EC_FUNCn / UAVCAN_SV_FUNCn all 0)") in warning
    assert "--params-file config/rigs/dronecan_4esc.params" in warning
    assert warning.strip().removeprefix("WARNING ") in texts, texts
    assert proc.returncode == 128 + signal.SIGTERM, out


def test_second_instance_on_the_same_ports_is_refused_and_instance_sets_the_sysid():
    instance = 7  # ports 18577 / 14587 -> 14547: away from the default SITL ports other tests use
    api = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    api.bind(("127.0.0.1", 14540 + instance))
    api.settimeout(0.5)
    first, _ = start(["sim", "--instance", str(instance)], ready="MAVLink onboard")
    try:
        rc, out = run_cli("sim", "--instance", str(instance), "--duration", "1")
        assert rc == 2, out
        assert f"udp port {18570 + instance} in use (another fcu-emu? use --instance N)" in out
        mav = mavutil.mavlink.MAVLink(None)
        heartbeats = []
        deadline = time.monotonic() + 10.0
        while not heartbeats and time.monotonic() < deadline:
            try:
                data = api.recv(65535)
            except TimeoutError:
                continue
            heartbeats = [m for m in mav.parse_buffer(data) or [] if m.get_type() == "HEARTBEAT"]
        assert heartbeats and heartbeats[0].get_srcSystem() == instance + 1  # PX4 SITL: MAV_SYS_ID = N + 1
        assert first.poll() is None  # the first instance keeps running, undisturbed
    finally:
        first.send_signal(signal.SIGINT)
        first.communicate(timeout=15)
        api.close()
    assert first.returncode == 128 + signal.SIGINT
