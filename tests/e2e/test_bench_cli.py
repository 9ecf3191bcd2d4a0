"""``fcu-emu bench`` as a real process driving a sysfs-PWM output (a temp dir shaped like
/sys/class/pwm): without ``arm=1`` the output never leaves disarmed (motor tests and every signal
during one: tests/e2e/test_cli_safety.py, on the Pi rig file). And a
DroneCAN bench rig: ``fcu-emu bench --output dronecan+slcan://PTY`` with a second process on the
other end of a socat pty pair acting as 4 ESCs (tests/contract/fake_escs.py): the motor test
reaches the ESCs as RawCommand, and their esc.Status comes back as MAVLink ESC_STATUS/ESC_INFO.

Uses its own MAVLink port (no SITL links), so it can run beside the SITL-port e2e tests.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from tests.contract.fakes import make_sysfs_pwm
from tests.processes import popen

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
NAN = float("nan")
DISARMED_NS = 1_000_000  # PWM_MAIN_DIS 1000 µs
MOTOR_PARAMS = [a for i in range(1, 5) for a in ("--param", f"PWM_MAIN_FUNC{i}={100 + i}")]


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Gcs:
    """A pymavlink GCS on its own UDP port."""

    def __init__(self) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.05)
        self.port = self.sock.getsockname()[1]
        self.mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
        self.mav.robust_parsing = True
        self.target: tuple[str, int] | None = None
        self.inbox: list = []

    def send(self, msg) -> None:
        assert self.target is not None
        self.sock.sendto(msg.pack(self.mav), self.target)
        self.mav.seq = (self.mav.seq + 1) & 0xFF

    def poll(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                data = self.sock.recv(65535)
            except TimeoutError:
                continue
            self.inbox.extend(m for m in (self.mav.parse_buffer(data) or []) if m.get_type() != "BAD_DATA")

    def command(self, command: int, *params: float, wait_s: float = 3.0) -> int | None:
        p = list(params) + [NAN] * (7 - len(params))
        end = time.monotonic() + wait_s
        while time.monotonic() < end:
            self.send(self.mav.command_long_encode(1, 1, command, 0, *p))
            self.poll(0.3)
            acks = [m for m in self.inbox if m.get_type() == "COMMAND_ACK" and m.command == command]
            if acks:
                return acks[-1].result
        return None

    def close(self) -> None:
        self.sock.close()


def duty_ns(root: Path, ch: int) -> int:
    text = (root / "pwmchip0" / f"pwm{ch}" / "duty_cycle").read_text().strip()
    return int(text) if text else 0


def start_bench(root: Path, gcs: Gcs, arm: bool, url: str | None = None,
                extra: tuple[str, ...] = tuple(MOTOR_PARAMS)) -> tuple[subprocess.Popen, list[str]]:
    port = free_udp_port()
    gcs.target = ("127.0.0.1", port)
    if url is None:
        url = f"pwm+sysfs://pwmchip0?channels=0,1,2,3&root={root}" + ("&arm=1" if arm else "")
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = popen(
        [sys.executable, "-m", "hil", "bench", "--no-sitl-links",
         "--mavlink", f"udp://127.0.0.1:{port}?remote=127.0.0.1:{gcs.port}", "--output", url, *extra],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines: list[str] = []
    assert proc.stdout is not None
    deadline = time.monotonic() + 20.0
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line.rstrip())
        if line.lstrip().startswith("output"):
            return proc, lines
    proc.kill()
    pytest.fail("fcu-emu bench did not start:\n" + "\n".join(lines))


def wait_for(pred, seconds: float) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(0.01)
    return pred()


def test_bench_output_without_arm_option_stays_disarmed(tmp_path):
    make_sysfs_pwm(tmp_path)
    gcs = Gcs()
    proc, lines = start_bench(tmp_path, gcs, arm=False)
    try:
        assert "stays disarmed (no arm=1)" in lines[-1], lines
        gcs.send(gcs.mav.heartbeat_encode(6, 8, 0, 0, 0, 4))
        assert gcs.command(310, 0.5, 3.0, NAN, NAN, 1101.0) == 0
        time.sleep(0.5)
        assert [duty_ns(tmp_path, c) for c in range(4)] == [DISARMED_NS] * 4
        proc.send_signal(signal.SIGTERM)
        proc.communicate(timeout=15)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        gcs.close()
    assert proc.returncode == 128 + signal.SIGTERM


@pytest.fixture
def pty_pair(tmp_path):
    if shutil.which("socat") is None:
        pytest.skip("socat not installed (apt-get install socat)")
    a, b = tmp_path / "canA", tmp_path / "canB"
    proc = subprocess.Popen(["socat", f"pty,raw,echo=0,link={a}", f"pty,raw,echo=0,link={b}"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if not wait_for(lambda: a.exists() and b.exists(), 5.0):
        proc.kill()
        pytest.skip("socat did not create the pty pair")
    yield str(a), str(b)
    proc.terminate()
    proc.wait(timeout=5)


def test_dronecan_bench_rig_motor_test_and_esc_telemetry(tmp_path, pty_pair):
    from fcu.mavlink.dialect import generate_dialect

    ours, theirs = pty_pair
    env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONUNBUFFERED="1")
    fake = str(ROOT / "tests/contract/fake_escs.py")
    escs = subprocess.Popen([sys.executable, fake, "slcan", theirs, "30"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT)
    gcs = Gcs()
    gcs.mav = generate_dialect(tmp_path / "dialect").MAVLink(None, srcSystem=255, srcComponent=190)
    gcs.mav.robust_parsing = True
    proc = None
    try:
        assert escs.stdout is not None and escs.stdout.readline().strip() == "READY"
        proc, lines = start_bench(tmp_path, gcs, True, f"dronecan+slcan://{ours}?arm=1&sleep_after_open=0",
                                  ("--params-file", str(ROOT / "config/rigs/dronecan_4esc.params")))
        assert "may arm" in lines[-1], lines
        gcs.send(gcs.mav.heartbeat_encode(6, 8, 0, 0, 0, 4))
        assert gcs.command(511, 291, 100_000) == 0  # ESC_STATUS at 10 Hz on this link
        assert gcs.command(310, 0.25, 2.0, NAN, NAN, 1103.0) == 0  # Motor 3 at 25 % for 2 s
        want = [0, 0, int(1 + 8190 * 0.25 + 0.5), 0]  # lroundf(2048.5) = 2049
        raws: list[str] = []
        assert wait_for(lambda: (raws.append(escs.stdout.readline().strip()) or
                                 raws[-1] == "RAW " + json.dumps(want)), 5.0), raws
        gcs.poll(1.0)
        status = [m for m in gcs.inbox if m.get_type() == "ESC_STATUS"]
        assert status and list(status[-1].rpm) == [2 * c for c in want]
        info = [m for m in gcs.inbox if m.get_type() == "ESC_INFO"]
        assert info and info[-1].info == 0xF and info[-1].count == 4
        sor = [m for m in gcs.inbox if m.get_type() == "SERVO_OUTPUT_RAW"]
        assert sor and sor[-1].servo3_raw == want[2]
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=15)
        assert proc.returncode == 128 + signal.SIGTERM and "outputs disarmed" in out
    finally:
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.wait()
        escs.terminate()
        rest, _ = escs.communicate(timeout=10)
        gcs.close()
    assert "RAW [0, 0, 0, 0]" in rest  # back to zeros: timeout / SIGTERM
