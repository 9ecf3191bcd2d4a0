"""The real-time loop keeps PX4's 400 Hz on the wall clock (statistical, loose bounds).

The figures that matter (p99 lateness, CPU) are printed by benchmarks/bench_realtime_loop.py;
this only guards against a loop that drifts or falls far behind, with bounds a loaded CI
machine still meets.
"""

from __future__ import annotations

import statistics
import time

import pytest

from hil.clock import RealTimeClock
from hil.runner import SimulatedVehicle
from tests.slow.cpuwatch import CpuWatch

pytestmark = pytest.mark.slow


def test_400_hz_on_the_wall_clock():
    vehicle = SimulatedVehicle(RealTimeClock())
    vehicle.scheduler.record_lateness = True
    stats = vehicle.scheduler.stats
    # the first run_for freezes the heap (a full gc.collect, up to ~150 ms on a busy machine)
    # before its first tick: that start-up is not the loop's rate, so it stays out of the window
    vehicle.run_for(0.1)
    ticks0, overruns0, late0 = stats.ticks, stats.overruns, len(stats.lateness_us)
    with CpuWatch() as cpu:
        t0 = time.monotonic()
        vehicle.run_for(3.0)
        wall = time.monotonic() - t0
    vehicle.close()
    cpu.skip_if_starved()
    ticks, overruns = stats.ticks - ticks0, stats.overruns - overruns0
    late = stats.lateness_us[late0 + 40:]
    assert abs(ticks / wall - 400.0) < 8.0, f"{ticks / wall:.1f} Hz"
    assert statistics.median(late) < 500, f"median lateness {statistics.median(late)} us"
    assert overruns < 0.02 * ticks
