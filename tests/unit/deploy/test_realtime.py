"""--rt-priority / --cpu / mlockall: applied where permitted, a clear note where not; the
overrun monitor's STATUSTEXT above 1 %."""

from __future__ import annotations

import errno
import os

import pytest

from fcu.bus import Bus
from fcu.msg.topics import mavlink_log
from fcu.scheduler import SchedulerStats
from hil import realtime
from hil.realtime import OverrunMonitor, apply_realtime, overrun_summary, parse_cpus


class FakeLibc:
    def __init__(self, rc: int, err: int = 0) -> None:
        self.rc, self.err, self.flags = rc, err, None

    def mlockall(self, flags: int) -> int:
        self.flags = flags
        if self.rc:
            import ctypes
            ctypes.set_errno(self.err)
        return self.rc


def test_parse_cpus():
    assert parse_cpus("1") == {1}
    assert parse_cpus("0,2-3") == {0, 2, 3}
    for bad in ("", "x", "3-1", "-1"):
        with pytest.raises(ValueError):
            parse_cpus(bad)


def test_mlockall_refused_is_a_note_with_the_fix():
    res = apply_realtime(mlock=True, libc=FakeLibc(-1, errno.EPERM))
    assert res.done == []
    assert "mlockall" in res.notes[0] and "CAP_IPC_LOCK" in res.notes[0] and "LimitMEMLOCK" in res.notes[0]


def test_mlockall_asks_for_current_and_future_pages():
    libc = FakeLibc(0)
    res = apply_realtime(mlock=True, libc=libc)
    assert libc.flags == realtime.MCL_CURRENT | realtime.MCL_FUTURE
    assert res.done == ["memory locked (mlockall)"]


def test_fifo_refused_is_a_note(monkeypatch):
    def refuse(*_a):
        raise PermissionError(errno.EPERM, "Operation not permitted")

    monkeypatch.setattr(os, "sched_setscheduler", refuse)
    res = apply_realtime(priority=50)
    assert res.done == [] and "CAP_SYS_NICE" in res.notes[0] and "SCHED_OTHER" in res.notes[0]


def test_bad_values_are_errors():
    with pytest.raises(ValueError, match="1..99"):
        apply_realtime(priority=150)
    with pytest.raises(ValueError, match="this machine has CPUs"):
        apply_realtime(cpus={4096})


def test_affinity_is_applied_and_restored():
    before = os.sched_getaffinity(0)
    try:
        cpu = min(before)
        res = apply_realtime(cpus={cpu})
        assert os.sched_getaffinity(0) == {cpu} and res.done
    finally:
        os.sched_setaffinity(0, before)


def test_overrun_monitor_reports_above_one_percent_once_per_window():
    bus, stats = Bus(), SchedulerStats()
    logs = bus.subscribe(mavlink_log)
    mon = OverrunMonitor(bus, stats)
    t = 0
    for _ in range(20):                    # 0.5 % overruns: quiet
        stats.ticks += 400
        stats.overruns += 2
        t += 1_000_000
        mon.update(t)
    assert logs.update() is None
    for _ in range(20):                    # 2 %: reported, at most every 10 s
        stats.ticks += 400
        stats.overruns += 8
        t += 1_000_000
        mon.update(t)
    texts = [e.text for e in iter(logs.update, None)]
    assert 1 <= len(texts) <= 2 and texts[0].startswith("Real-time loop overruns:"), texts
    assert overrun_summary(1000, 12) == "12 overruns (1.20 % of 1000 ticks)"
