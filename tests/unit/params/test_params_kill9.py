"""Must-show: a kill -9 during a parameter save leaves a loadable file, old or new, never partial.

A child process saves a large parameter set (4000 values, a new version each time) in a loop;
the test SIGKILLs it at seeded random moments and then loads the file: it must decode and every
value must belong to one single version, the last reported one or the one being written.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

from fcu.params.storage import read_param_file

N_PARAMS = 4000
ITERATIONS = 25
ROOT = Path(__file__).resolve().parents[3]

CHILD = f"""
import sys
from fcu.params import Parameters, param_float, param_int
from fcu.params.storage import save_params
n = {N_PARAMS}
defs = [param_int(f"P{{i:05d}}", 0) if i % 2 else param_float(f"P{{i:05d}}", 0.0) for i in range(n)]
p = Parameters(defs)
path = sys.argv[1]
k = int(sys.argv[2])
print("ready", flush=True)
while True:
    k += 1
    for i, name in enumerate(p.names()):
        p.set(name, k * 10000 + i if i % 2 else float(k) + i / 4096.0)
    save_params(p, path, save_all=True)
    print(k, flush=True)
"""


def version_of(values: dict) -> int:
    """The single version all values belong to (assert if mixed)."""
    assert len(values) == N_PARAMS, f"{len(values)} values instead of {N_PARAMS}"
    versions = set()
    for name, v in values.items():
        i = int(name[1:])
        if i % 2:
            assert isinstance(v, int)
            versions.add((v - i) // 10000)
            assert v == (v - i) // 10000 * 10000 + i
        else:
            k = round(v - i / 4096.0)
            assert v == float(k) + i / 4096.0
            versions.add(k)
    assert len(versions) == 1, f"mixed versions {sorted(versions)[:5]}"
    return versions.pop()


def test_kill9_during_save_leaves_old_or_new_file(tmp_path):
    rng = random.Random(20261212)
    path = tmp_path / "parameters.bson"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    last = 0
    once = CHILD.replace("while True:", "for _ in range(1):")
    subprocess.run([sys.executable, "-c", once, str(path), "-1"], check=True, env=env, capture_output=True,
                   timeout=60)
    assert version_of(read_param_file(path)) == 0
    for _ in range(ITERATIONS):
        child = subprocess.Popen([sys.executable, "-c", CHILD, str(path), str(last)], stdout=subprocess.PIPE,
                                 env=env, text=True)
        assert child.stdout.readline().strip() == "ready"
        time.sleep(rng.uniform(0.0, 0.08))
        os.kill(child.pid, signal.SIGKILL)
        out, _ = child.communicate(timeout=30)
        assert child.returncode == -signal.SIGKILL
        reported = [int(x) for x in out.split()]
        done = reported[-1] if reported else last
        got = version_of(read_param_file(path))
        assert got in (done, done + 1), f"file has version {got}, last completed save {done}"
        last = got
    assert last > 0, "the child never completed a save: kills came too early to test anything"
