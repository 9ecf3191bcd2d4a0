"""Fixtures that start ``fcu-emu sim`` as a real process on PX4 SITL's UDP ports."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.processes import popen

ROOT = Path(__file__).resolve().parents[2]


SITL_PORTS_GROUP = "sitl_ports"


def pytest_collection_modifyitems(items) -> None:
    """Tests on PX4 SITL's fixed ports (the ``sim_process`` fixture, or marked ``sitl_ports``:
    MAVSDK examples, MAVProxy on 14550) share one xdist group, so ``pytest -n N --dist
    loadgroup`` runs them one after another on one worker instead of on colliding ports."""
    for item in items:
        if "sim_process" in getattr(item, "fixturenames", ()) or item.get_closest_marker(SITL_PORTS_GROUP):
            item.add_marker(pytest.mark.xdist_group(SITL_PORTS_GROUP))


def start_sim(*extra: str) -> subprocess.Popen:
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return popen(
        [sys.executable, "-m", "hil", "sim", *extra],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )


def stop_sim(proc: subprocess.Popen) -> str:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return proc.stdout.read() if proc.stdout else ""


@pytest.fixture
def sim_process() -> Iterator[subprocess.Popen]:
    """``fcu-emu sim`` in real time; its output is printed if the test fails."""
    proc = start_sim()
    time.sleep(0.2)
    if proc.poll() is not None:
        pytest.fail(f"fcu-emu sim exited at once:\n{proc.stdout.read()}")
    yield proc
    out = stop_sim(proc)
    print("---- fcu-emu sim output ----\n" + out)
    assert proc.returncode == 128 + signal.SIGINT, f"fcu-emu sim exit code {proc.returncode}"
