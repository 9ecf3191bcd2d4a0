"""SBUS and CRSF frames written by a second process into a pty pair reach manual_control_setpoint.

The child writes to the pty master; we read the slave with pyserial at the protocol's settings
(SBUS 100000 8E2: the pty accepts the custom baud but the kernel clears PARENB, so parity is
only nominal; CRSF 420000 8N1). A pty has no wire timing: framing is by start/sync bytes. Time
on our side is simulated (one frame period per frame), so results do not depend on wall time;
waiting for the child's bytes uses a generous deadline only.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from rc_helpers import CALIBRATED, make_params

from drivers.rc.registry import open_rc_input
from fcu.bus import Bus
from fcu.msg.manual import SOURCE_RC
from fcu.msg.topics import input_rc, manual_control_setpoint
from fcu.rc.modules import ManualControlModule, RcUpdateModule

WRITER = Path(__file__).with_name("rc_pty_writer.py")
ROOT = Path(__file__).resolve().parents[3]
RAW = "1811,172,992,1400"  # roll, pitch, throttle, yaw (AETR)


@pytest.mark.parametrize(("proto", "url", "period_us", "frames"), [
    ("sbus", "sbus://{path}", 7_000, 50),
    ("crsf", "crsf://{path}?baud=420000", 4_000, 90),
])
def test_frames_from_second_process_reach_manual_control_setpoint(proto: str, url: str, period_us: int,
                                                                  frames: int) -> None:
    """> 200 ms of frames: manual_control picks its first source on the 200 ms reschedule."""
    master, slave = os.openpty()
    rx = open_rc_input(url.format(path=os.ttyname(slave)))
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    child = subprocess.Popen([sys.executable, str(WRITER), proto, str(master), RAW], pass_fds=(master,),
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env)
    bus = Bus()
    params = make_params(**CALIBRATED)
    rc_update = RcUpdateModule(bus, params)
    manual = ManualControlModule(bus, params)
    sub = bus.subscribe(manual_control_setpoint)
    inputs = bus.subscribe(input_rc)
    last = None
    try:
        for k in range(frames):
            now = 1_000_000 + k * period_us
            child.stdin.write(f"{(k * 7) % 40}\n")
            child.stdin.flush()
            assert child.stdout.readline().strip() == "ok"
            deadline = time.monotonic() + 5.0
            while True:
                msg = rx.poll(now)
                if msg is not None and msg.timestamp_last_signal_us == now:
                    bus.publish(input_rc, msg)
                    break
                assert time.monotonic() < deadline, "frame did not arrive through the pty"
                time.sleep(0.001)
            rc_update.update(now)
            manual.update(now)
            last = sub.get() or last
        child.stdin.write("q\n")
        child.stdin.flush()
        assert child.wait(timeout=10) == 0
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
        rx.close()
        os.close(slave)
        os.close(master)
    raw_in = inputs.get()
    assert raw_in is not None and not raw_in.rc_lost
    expected_us = {"sbus": (2006, 982, 1494, 1749), "crsf": (2000, 1000, 1500, 1749)}[proto]
    assert raw_in.values[:4] == expected_us
    if proto == "crsf":
        assert raw_in.rssi_dbm == -70.0 and raw_in.link_quality == 90
    assert last is not None and last.valid and last.data_source == SOURCE_RC
    assert last.roll == 1.0 and last.pitch == -1.0 and last.throttle == 0.0
    assert last.yaw == pytest.approx((1749 - 1510) / 490)
