"""Must-show: a log survives kill -9 up to the last block the writer thread wrote, and is readable.

A child process flies a lockstep vehicle with SDLOG_MODE 2 (log from boot), reporting the log's
size; the test SIGKILLs it at seeded random moments once data is on disk, then reads the file
with pyulog: no exception, all topics' timestamps monotonic, at least what was on disk before
the kill, and the last message cut at most partially (pyulog drops a truncated one).
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pyulog = pytest.importorskip("pyulog")
ROOT = Path(__file__).resolve().parents[3]

CHILD = """
import sys
from pathlib import Path
from hil.clock import LockstepClock
from hil.runner import SimulatedVehicle, VehicleConfig
v = SimulatedVehicle(LockstepClock(), VehicleConfig(log_dir=Path(sys.argv[1]), params={"SDLOG_MODE": 2}))
while True:
    v.run_for(0.5)
    w = v.logger.writer
    print(w.bytes_written, flush=True)
"""


def test_kill9_leaves_a_readable_log(tmp_path):
    rng = random.Random(20261219)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    for i in range(3):
        run = tmp_path / f"run{i}"
        child = subprocess.Popen([sys.executable, "-c", CHILD, str(run)], stdout=subprocess.PIPE, env=env,
                                 text=True)
        on_disk = 0
        deadline = time.monotonic() + 60
        while on_disk < 50_000 and time.monotonic() < deadline:
            line = child.stdout.readline()
            if not line:
                break
            on_disk = int(line)
        time.sleep(rng.uniform(0.0, 0.3))
        os.kill(child.pid, signal.SIGKILL)
        child.communicate(timeout=30)
        assert child.returncode == -signal.SIGKILL
        (path,) = list(run.glob("log/*/*.ulg"))
        assert path.stat().st_size >= on_disk > 0
        log = pyulog.ULog(str(path))
        assert log.msg_info_dict["sys_name"] == "PX4"
        names = {d.name for d in log.data_list}
        assert {"vehicle_attitude", "vehicle_local_position", "sensor_combined"} <= names
        for d in log.data_list:
            assert np.all(np.diff(d.data["timestamp"].astype(np.int64)) >= 0), d.name
