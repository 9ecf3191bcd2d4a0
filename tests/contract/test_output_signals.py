"""SIGTERM / SIGINT on a process driving real outputs leaves them at their disarmed values."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from tests.contract.fakes import make_sysfs_pwm
from tests.processes import popen

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = textwrap.dedent("""
    import sys, time
    from drivers.output import install_signal_handlers, open_output
    from fcu.output import OutputCommand
    from fcu.output.mixer import default_config
    from dataclasses import replace
    d = open_output(f"pwm+sysfs://pwmchip0?channels=0,1&root={sys.argv[1]}&arm=1")
    cfg = default_config("PWM_MAIN")
    d.configure("PWM_MAIN", replace(cfg, functions=(101, 102) + cfg.functions[2:]))
    install_signal_handlers()
    t = 0
    while True:
        d.write(OutputCommand(t, {"PWM_MAIN": (1700.0, 1800.0) + (float("nan"),) * 6}, False, True))
        if t == 0:
            print("RUNNING", flush=True)
        t += 2500
        time.sleep(0.0025)
""")


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_signal_disarms_outputs(tmp_path, sig):
    chip = make_sysfs_pwm(tmp_path / "sys", precreate=2)
    proc = popen([sys.executable, "-c", SCRIPT, str(tmp_path / "sys")], cwd=ROOT,
                            env=dict(os.environ, PYTHONPATH=str(ROOT)), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "RUNNING", proc.stderr.read()
        assert (chip / "pwm0" / "duty_cycle").read_text() == "1700000"
        proc.send_signal(sig)
        rc = proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert rc != 0
    assert (chip / "pwm0" / "duty_cycle").read_text() == "1000000"
    assert (chip / "pwm1" / "duty_cycle").read_text() == "1000000"
