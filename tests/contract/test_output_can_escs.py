"""A second process on the same CAN bus (slcan over a socat pty pair) acts as 4 DroneCAN ESCs:
it decodes our RawCommand with dronecan and answers esc.Status, which we publish as esc_status."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from drivers.output import open_output
from fcu.bus import Bus
from fcu.msg.actuators import ActuatorMotors
from fcu.msg.outputs import ActuatorArmed
from fcu.msg.topics import actuator_armed, actuator_motors, esc_status
from fcu.output import OutputModule
from fcu.output.params import PARAMS
from fcu.params.store import Parameters

ROOT = Path(__file__).resolve().parents[2]
NAN = float("nan")


@pytest.fixture
def pty_pair(tmp_path):
    if shutil.which("socat") is None:
        pytest.skip("socat not installed (apt-get install socat)")
    a, b = tmp_path / "canA", tmp_path / "canB"
    proc = subprocess.Popen(["socat", f"pty,raw,echo=0,link={a}", f"pty,raw,echo=0,link={b}"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 5.0
    while not (a.exists() and b.exists()):
        if time.monotonic() > deadline or proc.poll() is not None:
            proc.kill()
            pytest.skip("socat did not create the pty pair")
        time.sleep(0.01)
    yield str(a), str(b)
    proc.terminate()
    proc.wait(timeout=5)


def test_four_escs_in_another_process(pty_pair, tmp_path):
    ours, theirs = pty_pair
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    esc = subprocess.Popen([sys.executable, str(ROOT / "tests/contract/fake_escs.py"), "slcan", theirs, "90"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT)
    try:
        assert esc.stdout is not None
        assert esc.stdout.readline().strip() == "READY", esc.stderr.read() if esc.stderr else ""
        p = Parameters(PARAMS)
        for i in range(1, 5):
            p.set(f"UAVCAN_EC_FUNC{i}", 100 + i)
        bus = Bus()
        drv = open_output(f"dronecan+slcan://{ours}?arm=1&sleep_after_open=0", params=p)
        now = 0
        # the loop's time is this test's ``now``: a loaded machine slowing the loop is not a stall,
        # so the watchdog does not stream zeros (whose replies a starved reader would never catch up)
        drv.use_clock(lambda: now * 1e-6)
        mod = OutputModule(bus, p, [drv])
        motors = (0.1, 0.2, 0.3, 0.4) + (NAN,) * 8
        want_cmd = [820, 1639, 2458, 3277]  # round(1 + 8190·u)
        st = None
        deadline = time.monotonic() + 60.0  # a hang guard only: idle it takes about 1 s
        while time.monotonic() < deadline:
            bus.publish(actuator_motors, ActuatorMotors(now, control=motors))
            bus.publish(actuator_armed, ActuatorArmed(now, armed=True))
            mod.update(now)
            st = bus.latest(esc_status)
            if st is not None and st.esc_online_flags == 0xF and all(
                    st.esc[i].esc_rpm == 2 * want_cmd[i] for i in range(4)):
                break
            now += 2500
            time.sleep(0.002)
        drv.close()
        assert st is not None, "no esc_status"
        assert st.esc_online_flags == 0xF and st.esc_count == 4 and st.esc_armed_flags == 0xF
        for i in range(4):
            r = st.esc[i]
            assert r.esc_rpm == 2 * want_cmd[i]
            assert r.esc_address == 20 + i
            assert r.actuator_function == 101 + i
            assert r.esc_voltage == pytest.approx(16.0 - 0.5 * i, abs=0.01)
            assert r.esc_temperature == pytest.approx(300.0 + i - 273.15, abs=0.2)
            assert r.esc_errorcount == i
        # ... and reported over MAVLink as PX4 does (decoded with a mavgen-generated dialect)
        from fcu.mavlink.dialect import generate_dialect
        from fcu.mavlink.streams import SPECS, StreamEncoder

        dialect = generate_dialect(tmp_path / "dialect")
        enc = StreamEncoder(bus, p)
        mav = dialect.MAVLink(None, srcSystem=1, srcComponent=1)
        msg = mav.parse_char(SPECS["ESC_STATUS"].frame(mav, enc.encode("ESC_STATUS", now)))
        assert msg.get_type() == "ESC_STATUS" and list(msg.rpm) == [2 * c for c in want_cmd]
        assert [round(v, 1) for v in msg.voltage] == [16.0, 15.5, 15.0, 14.5]
        info = mav.parse_char(SPECS["ESC_INFO"].frame(mav, enc.encode("ESC_INFO", now)))
        assert info.info == 0xF and info.count == 4 and list(info.error_count) == [0, 1, 2, 3]
    finally:
        esc.terminate()
        out, err = esc.communicate(timeout=10)
    raws = [json.loads(line[4:]) for line in out.splitlines() if line.startswith("RAW ")]
    assert raws, f"ESC process decoded no RawCommand; stderr: {err[-2000:]}"
    assert raws[0] == [0, 0, 0, 0]  # disarmed (output INIT state) first: zeros
    assert want_cmd in raws


def test_lockstep_raw_command_matches_px4_scaling():
    """400 Hz lockstep: every RawCommand on the bus is round(1 + 8190·u) of that tick's
    actuator_motors (a sweep with NaN gaps → 0), and arming starts with zeros."""
    import math

    import can

    from drivers.can.codec import RAW_COMMAND_DTID, TransferDecoder
    from fcu.scheduler import Scheduler
    from hil.clock import LockstepClock

    p = Parameters(PARAMS)
    for i in range(1, 5):
        p.set(f"UAVCAN_EC_FUNC{i}", 100 + i)
    bus = Bus()
    obs = can.Bus("lockstep", interface="virtual")
    drv = open_output("dronecan+virtual://lockstep?arm=1", params=p)
    sent: dict[int, tuple[float, ...]] = {}

    class Sweep:  # stands in for the control allocator
        name, rate_hz = "control_allocator", 400.0

        def update(self, now_us: int) -> None:
            x = (now_us % 1_000_000) / 1_000_000
            u = tuple(math.nan if (k == 3 and x > 0.5) else (x + 0.2 * k) % 1.0 for k in range(4))
            sent[now_us] = u
            bus.publish(actuator_motors, ActuatorMotors(now_us, control=u + (NAN,) * 8))
            bus.publish(actuator_armed, ActuatorArmed(now_us, armed=now_us >= 100_000))

    clock = LockstepClock()
    drv.use_clock(lambda: clock.now_us() * 1e-6)  # lockstep: a slow machine is not a stall (hil/runner.py)
    sched = Scheduler(clock, 400.0)
    sched.add(Sweep())
    sched.add(OutputModule(bus, p, [drv]))
    dec = TransferDecoder()
    got = []
    for _ in range(800):
        t = sched.run_tick()
        while (m := obs.recv(0.0)) is not None:
            r = dec.feed(m.arbitration_id, bytes(m.data))
            if r is not None and r[1] == RAW_COMMAND_DTID:
                got.append((t, list(r[2].cmd)))
    drv.close()
    obs.shutdown()
    assert len(got) == 800
    checked = 0
    for t, cmd in got:
        if t <= 100_000 + 50_000:  # disarmed, then the output INIT wait (INIT → OFF → ON)
            assert cmd == [0, 0, 0, 0]
            continue
        want = [0 if math.isnan(u) else int(1 + 8190 * u + 0.5) for u in sent[t]]
        assert cmd == want, (t, cmd, want)
        checked += 1
    assert checked > 700
