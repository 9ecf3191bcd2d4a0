"""MAVSDK-Python's own example ``offboard_velocity_body.py`` (mavsdk 3.15.3, the classic
``System()`` API), unmodified, flies ``fcu-emu sim`` (airframe 4001, PX4 SITL's x500) as it flies
PX4 SITL: its 5 m/s forward circle (and its 5 m/s sideways circle) at 30 °/s are flown with a mean
body velocity within 15 % of 5 m/s (the sideways one: flown left, at least 75 % of it).

Where the example comes from: no PyPI artifact of mavsdk 3.15.3 contains ``examples/`` (the
project publishes wheels only; the wheel holds the ``mavsdk`` package and ``mavsdk_server``), and
MAVSDK's code is not copied into this repository. Point ``MAVSDK_PYTHON_EXAMPLES`` at the
``examples`` directory of a MAVSDK-Python checkout at tag 3.15.3
(``git clone -b 3.15.3 https://github.com/mavlink/MAVSDK-Python``); without it the test skips.

mavsdk 3.15.3 cannot share the test venv with mavsdk 4.1.0 (same package name), so the test keeps
its own venv under ``$FCU_EMU_TEST_CACHE`` (default ``~/.cache/fcu-emu``), created once with
``python -m venv`` and ``pip install mavsdk==3.15.3``; it skips if PyPI cannot be reached.

The example connects with ``udpin://0.0.0.0:14540`` (PX4 SITL's offboard port, which ``fcu-emu
sim`` sends to); the flight is measured from ODOMETRY (NED velocity and attitude, 30 Hz) on an
extra MAVLink link of the emulator to this test, timed against the example's own printed phase
lines. Real time: about 70 s.

Known result (2026-12-20, idle 2-vCPU VM, 0.02–0.05 % of the real-time ticks overrun): passes,
forward circle 4.49–4.50 m/s mean forward body velocity (3 runs), sideways circle 4.42–4.46 m/s to
the left. How it flies: the example's first phase climbs at 1 m/s for only 5 s from arming;
PX4's spool-up (1 s) and takeoff ramp (3 s) with the x500's hover command 0.73 against 4001's
MPC_THR_HOVER 0.60 lift it off ≈ 3.7 s after arming, so it peaks at ≈ 0.5 m, then sinks back while
the velocity integrator takes over the hover-thrust error (the estimator starts only 1 m above
ground) and settles on its skids with the rotors near hover thrust, not landed (with vz = 0
setpoints PX4's land detector sees no descent). The circles' tilt then pivots it on a skid and it
flies them skimming the ground, as gz's contact physics lets the x500 do
(:class:`hil.dynamics.gz_multicopter.GzGroundContact`; before it, a grounded x500 was pinned level
and the example's circles read 0 m/s). In lockstep (``test_offboard_velocity_body_profile.py``)
the same setpoints keep it a few centimetres above ground.
"""

from __future__ import annotations

import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from tests.e2e.conftest import start_sim, stop_sim
from tests.processes import popen

pytestmark = [pytest.mark.e2e, pytest.mark.sitl_ports]

MAVSDK_CLASSIC = "3.15.3"
EXAMPLE = "offboard_velocity_body.py"
SPEED = 5.0
TOLERANCE = 0.15


def examples_dir(name: str) -> Path:
    """MAVSDK-Python's ``examples/`` (``MAVSDK_PYTHON_EXAMPLES``), skipping the test when it is not
    set or lacks ``name``."""
    base = os.environ.get("MAVSDK_PYTHON_EXAMPLES")
    if not base:
        pytest.skip("MAVSDK_PYTHON_EXAMPLES is not set: no PyPI artifact of mavsdk 3.15.3 contains "
                    "examples/ (wheel only); clone MAVSDK-Python at tag 3.15.3 and point it at examples/")
    if not (Path(base) / name).is_file():
        pytest.skip(f"{Path(base) / name} does not exist (MAVSDK_PYTHON_EXAMPLES must be MAVSDK-Python's "
                    "examples/)")
    return Path(base)


def example_path() -> Path:
    return examples_dir(EXAMPLE) / EXAMPLE


def classic_mavsdk_python() -> Path:
    """The python of a venv with mavsdk 3.15.3 (created on first use)."""
    cache = Path(os.environ.get("FCU_EMU_TEST_CACHE", Path.home() / ".cache" / "fcu-emu"))
    venv = cache / f"mavsdk-{MAVSDK_CLASSIC}"
    python = venv / "bin" / "python"
    probe = [str(python), "-c", "import importlib.metadata as m, mavsdk; print(m.version('mavsdk'))"]
    found = subprocess.run(probe, capture_output=True, text=True).stdout.strip() if python.exists() else ""
    if found == MAVSDK_CLASSIC:
        return python
    subprocess.run([sys.executable, "-m", "venv", "--clear", str(venv)], check=True)
    pip = subprocess.run([str(python), "-m", "pip", "install", "-q", f"mavsdk=={MAVSDK_CLASSIC}"],
                         capture_output=True, text=True, timeout=600)
    if pip.returncode != 0:
        pytest.skip(f"cannot install mavsdk=={MAVSDK_CLASSIC} (PyPI unreachable?): {pip.stderr[-400:]}")
    return python


class OdometryListener(threading.Thread):
    """Receives the emulator's extra onboard link and keeps (monotonic s, vn, ve, yaw rad)."""

    def __init__(self) -> None:
        super().__init__(daemon=True)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.2)
        self.port = self.sock.getsockname()[1]
        self.samples: list[tuple[float, float, float, float]] = []
        self.running = True

    def run(self) -> None:
        mav = mavlink2.MAVLink(None)
        mav.robust_parsing = True
        while self.running:
            try:
                data = self.sock.recv(65535)
            except TimeoutError:
                continue
            now = time.monotonic()
            for m in mav.parse_buffer(data) or []:
                if m.get_type() == "ODOMETRY":
                    w, x, y, z = m.q
                    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
                    self.samples.append((now, m.vx, m.vy, yaw))

    def stop(self) -> None:
        self.running = False
        self.join(2.0)
        self.sock.close()


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def run_example(python: Path, example: Path, cwd: Path) -> tuple[int, list[tuple[float, str]]]:
    """Run the example as it is; returns its exit code and its output lines with their times."""
    proc = popen([str(python), "-u", str(example)], cwd=cwd, stdout=subprocess.PIPE,
                 stderr=subprocess.STDOUT, text=True, start_new_session=True)
    lines: list[tuple[float, str]] = []

    def read() -> None:
        for ln in proc.stdout:
            lines.append((time.monotonic(), ln.rstrip()))
            if "Bind error" in ln:  # mavsdk_server could not take udpin 0.0.0.0:14540
                _kill_group(proc)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        code = proc.wait(timeout=240)
    except subprocess.TimeoutExpired:
        code = -1
    _kill_group(proc)  # the example's mavsdk_server child too, whatever happened
    proc.wait()
    reader.join(5)
    return code, lines


def phase(lines: list[tuple[float, str]], start: str) -> tuple[float, float]:
    """(start, end) monotonic times of the phase that begins with the line ``start`` and ends
    with the next phase line."""
    times = [t for t, ln in lines if ln == start]
    assert times, f"the example never printed {start!r}: {[ln for _, ln in lines]}"
    t0 = times[0]
    t1 = min((t for t, ln in lines if t > t0 and ln.startswith("-- ")), default=math.inf)
    return t0, t1


def mean_body_velocity(samples, t0: float, t1: float) -> tuple[float, float, int]:
    """Mean (forward, right) body velocity, m/s, over the samples received in [t0, t1]."""
    fwd = right = 0.0
    n = 0
    for t, vn, ve, yaw in samples:
        if t0 <= t <= t1:
            c, s = math.cos(yaw), math.sin(yaw)
            fwd += vn * c + ve * s
            right += -vn * s + ve * c
            n += 1
    assert n > 100, f"only {n} ODOMETRY samples in the phase"
    return fwd / n, right / n, n


def test_offboard_velocity_body_example_flies_its_5_m_s_circles(tmp_path):
    example = example_path()
    python = classic_mavsdk_python()
    listener = OdometryListener()
    listener.start()
    sim = start_sim("--mavlink", f"udp://127.0.0.1:0?remote=127.0.0.1:{listener.port}")
    try:
        time.sleep(1.0)
        assert sim.poll() is None, f"fcu-emu sim exited:\n{sim.output()}"
        code, lines = run_example(python, example, tmp_path)
    finally:
        out = stop_sim(sim)
        listener.stop()
    print("---- example ----\n" + "\n".join(ln for _, ln in lines))
    print("---- fcu-emu sim ----\n" + out)
    if any("Bind error" in ln for _, ln in lines):
        pytest.fail("the example could not bind udpin://0.0.0.0:14540: another process holds the port")
    assert code == 0
    fwd, right, n = mean_body_velocity(listener.samples, *phase(lines, "-- Fly a circle"))
    print(f"forward circle: mean body velocity forward {fwd:.2f} m/s, right {right:.2f} m/s ({n} samples)")
    # the velocity loop lags the turning setpoint, so part of the speed shows up sideways (PX4 too)
    assert abs(fwd - SPEED) <= TOLERANCE * SPEED
    fwd2, right2, n2 = mean_body_velocity(listener.samples, *phase(lines, "-- Fly a circle sideways"))
    print(f"sideways circle: mean body velocity forward {fwd2:.2f} m/s, right {right2:.2f} m/s "
          f"({n2} samples)")
    assert -right2 >= 0.75 * SPEED  # lockstep: ≈ 4.2 m/s (test_offboard_velocity_body_profile.py)
