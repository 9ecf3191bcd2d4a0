"""SIGKILL (which no handler sees) still leaves a sysfs PWM output disarmed: the driver's
guardian process (drivers/output/guardian.py) puts the disarmed pulse back when the controller
dies, and does nothing after a clean close."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from drivers.output.guardian import carry_out, guard
from tests.contract.fakes import make_sysfs_pwm
from tests.processes import popen

ROOT = Path(__file__).resolve().parents[2]

CHILD = textwrap.dedent("""
    import sys, time
    from dataclasses import replace
    from drivers.output import open_output
    from fcu.output import OutputCommand
    from fcu.output.mixer import default_config
    d = open_output(f"pwm+sysfs://pwmchip0?channels=0,1&root={sys.argv[1]}&arm=1")
    cfg = default_config("PWM_MAIN")
    d.configure("PWM_MAIN", replace(cfg, functions=(101, 102) + cfg.functions[2:],
                                    disarmed=(950.0, 960.0) + cfg.disarmed[2:]))
    print("GUARDIAN", d._guardian.pid, flush=True)
    t = 0
    while True:
        d.write(OutputCommand(t, {"PWM_MAIN": (1700.0, 1800.0) + (float("nan"),) * 6}, False, True))
        if t == 0:
            print("RUNNING", flush=True)
            if sys.argv[2] == "close":
                d.close()
                print("CLOSED", flush=True)
                time.sleep(30)
        t += 2500
        time.sleep(0.0025)
""")


def _duty(chip: Path, ch: int) -> str:
    return (chip / f"pwm{ch}" / "duty_cycle").read_text().strip()


def _wait_gone(pid: int, seconds: float) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.01)
    return False


def _start(tmp_path: Path, mode: str) -> tuple[subprocess.Popen, int, Path]:
    chip = make_sysfs_pwm(tmp_path / "sys", precreate=2)
    proc = popen([sys.executable, "-c", CHILD, str(tmp_path / "sys"), mode], cwd=ROOT,
                 env=dict(os.environ, PYTHONPATH=str(ROOT)), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                 text=True)
    first = proc.stdout.readline().split()
    assert first[:1] == ["GUARDIAN"], proc.stderr.read()
    assert proc.stdout.readline().strip() == "RUNNING"
    return proc, int(first[1]), chip


def test_sigkill_of_the_controller_disarms_through_the_guardian(tmp_path):
    proc, guardian_pid, chip = _start(tmp_path, "run")
    try:
        assert _duty(chip, 0) == "1700000" and _duty(chip, 1) == "1800000"
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
        assert _wait_gone(guardian_pid, 10.0), "the guardian did not finish"
    finally:
        if proc.poll() is None:
            proc.kill()
    assert (_duty(chip, 0), _duty(chip, 1)) == ("950000", "960000")  # the configured disarmed pulses
    assert "died; outputs put at their disarmed values" in proc.stderr.read()


def test_a_clean_close_releases_the_guardian_without_acting(tmp_path):
    proc, guardian_pid, chip = _start(tmp_path, "close")
    try:
        assert proc.stdout.readline().strip() == "CLOSED"
        assert _wait_gone(guardian_pid, 10.0)
        (chip / "pwm0" / "duty_cycle").write_text("1234")  # someone else's value, later
        proc.kill()
        proc.wait(timeout=10)
        time.sleep(0.2)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert _duty(chip, 0) == "1234"


def test_plan_steps_fail_independently(tmp_path):
    ok = tmp_path / "duty"
    ok.write_text("0")
    errors = carry_out([{"write": str(tmp_path / "missing" / "duty"), "text": "1"},
                        {"write": str(ok), "text": "1000000"}, {"bogus": 1}])
    assert ok.read_text() == "1000000"
    assert len(errors) == 2


@pytest.mark.parametrize("lines,acts", [(['{"plan": []}\n', '{"release": true}\n'], False),
                                        (['not json\n', '{"plan": "x"}\n'], True)])
def test_guard_loop_release_and_bad_lines(tmp_path, lines, acts, capsys):
    assert guard(iter(lines)) == 0
    assert ("died" in capsys.readouterr().err) is acts
