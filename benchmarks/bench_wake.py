"""What pacing costs: the same 400 Hz work hot (lockstep) and paced (real time), and the floor.

The real-time loop's CPU is not the lockstep per-tick cost times 400: whatever runs between two
ticks (the sleep, the idle vCPU, even other Python code) leaves the next tick with cold caches
and branch predictors, so every module costs more there. This script measures that on the
whole vehicle as ``fcu-emu sim`` runs it (PX4 SITL's two UDP links streaming to ports nobody
reads, no client; disarmed on the ground, so it is the fixed part of the loop) and prints, per
way of running it, the modules' µs per tick (``thread_time_ns`` around each module's update),
the process's µs per tick and its share of one core:

* ``floor: sleep only``: a loop that only sleeps to absolute deadlines at the tick rate (what
  waking up 400 times a second costs by itself here);
* ``floor: scheduler``: the scheduler with no module on the real-time clock;
* ``lockstep``: the vehicle back to back (hot: the reference);
* ``lockstep + gap``: the same, with ``--gap-us`` of wall-clock sleep between ticks (the cost of
  coming back from a sleep, without real-time deadlines);
* ``real time``: the paced loop (sleep, then the clock's adaptive spin);
* ``real time, spin``: the paced loop spinning instead of sleeping (a spin margin of a whole
  period): the vCPU never idles, so what remains above ``lockstep`` is not the sleep's.

    .venv/bin/python benchmarks/bench_wake.py [--seconds 5] [--rate 400] [--gap-us 2000]

``FCU_EMU_TREE=DIR`` imports the code from DIR (e.g. another commit, ``git archive COMMIT | tar
-x -C DIR``, or a copy with compiled modules) for a side-by-side comparison in two runs.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, os.environ.get("FCU_EMU_TREE") or str(Path(__file__).resolve().parents[1]))

from benchmarks.bench_modules import timed_run  # noqa: E402
from fcu.mavlink.endpoint import EndpointConfig  # noqa: E402
from fcu.scheduler import Scheduler  # noqa: E402
from hil.clock import LockstepClock, RealTimeClock  # noqa: E402
from hil.runner import SimulatedVehicle, VehicleConfig  # noqa: E402

WARM_UP_S = 1.0
"""Not measured: start-up of each vehicle run."""


class GapClock(LockstepClock):
    """Lockstep time, with ``gap_s`` of wall-clock sleep in every wait for the next tick."""

    def __init__(self, gap_s: float) -> None:
        super().__init__()
        self.gap_s = gap_s

    def sleep_until_us(self, deadline_us: int) -> None:
        super().sleep_until_us(deadline_us)
        time.sleep(self.gap_s)


def floor_sleep(seconds: float, rate_hz: int) -> dict:
    """CPU of a loop that only sleeps to absolute deadlines (the clock's own sleep)."""
    clock = RealTimeClock()
    period_us = round(1e6 / rate_hz)
    n = max(1, round(seconds * rate_hz))
    deadline = clock.now_us()
    cpu0, wall0 = time.process_time(), time.monotonic()
    for _ in range(n):
        deadline += period_us
        clock.sleep_until_us(deadline)
    return {"ticks": n, "cpu": time.process_time() - cpu0, "wall": time.monotonic() - wall0,
            "modules_ns": None}


def floor_scheduler(seconds: float, rate_hz: int) -> dict:
    """CPU of the scheduler with no module, paced on the real-time clock."""
    sched = Scheduler(RealTimeClock(), tick_hz=rate_hz)
    cpu0, wall0 = time.process_time(), time.monotonic()
    sched.run_for(round(seconds * 1e6))
    return {"ticks": sched.stats.ticks, "cpu": time.process_time() - cpu0, "wall": time.monotonic() - wall0,
            "modules_ns": None}


def vehicle_run(clock, seconds: float, rate_hz: int, instance: int) -> dict:
    """The whole vehicle on ``clock``: modules' and process CPU over ``seconds`` after warm-up."""
    links = EndpointConfig.sitl(instance).open()
    vehicle = SimulatedVehicle(clock, VehicleConfig(params={"IMU_GYRO_RATEMAX": rate_hz}), links=links)
    try:
        r = timed_run(vehicle, WARM_UP_S, seconds)
    finally:
        vehicle.close()
    r["modules_ns"] = sum(t.ns for t in r["timers"].values())
    return r


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=5.0, help="measured seconds per way of running")
    ap.add_argument("--rate", type=int, default=400, help="IMU_GYRO_RATEMAX (tick rate, Hz)")
    ap.add_argument("--gap-us", type=int, default=2000, help="wall sleep between lockstep ticks (µs)")
    ap.add_argument("--instance", type=int, default=33, help="PX4 SITL instance of the vehicle's links")
    args = ap.parse_args()
    s, rate = args.seconds, args.rate
    period_us = round(1e6 / rate)
    gap_s = args.gap_us / 1e6
    runs = [
        ("floor: sleep only", lambda: floor_sleep(s, rate)),
        ("floor: scheduler", lambda: floor_scheduler(s, rate)),
        ("lockstep", lambda: vehicle_run(LockstepClock(), s, rate, args.instance)),
        (f"lockstep + {args.gap_us} us gap", lambda: vehicle_run(GapClock(gap_s), s, rate, args.instance)),
        ("real time", lambda: vehicle_run(RealTimeClock(), s, rate, args.instance)),
        ("real time, spin", lambda: vehicle_run(RealTimeClock(spin_us=period_us), s, rate, args.instance)),
    ]
    print(f"pacing cost, {rate} Hz, {s:g} s measured per row, code from {sys.path[0]}:")
    print(f"  {'way of running':26s} {'modules us/tick':>15s} {'x lockstep':>10s} {'process us/tick':>15s} "
          f"{'% core':>7s}")
    hot = None
    for name, run in runs:
        r = run()
        ticks = max(1, r["ticks"])
        per_tick = r["cpu"] / ticks * 1e6
        share = 100 * r["cpu"] / r["wall"] if r["wall"] > 0 else float("nan")
        if r["modules_ns"] is None:
            mods, ratio = "-", "-"
        else:
            m = r["modules_ns"] / ticks / 1e3
            hot = m if hot is None else hot
            mods, ratio = f"{m:.1f}", f"{m / hot:.2f}"
        print(f"  {name:26s} {mods:>15s} {ratio:>10s} {per_tick:15.1f} {share:6.1f}%", flush=True)
    print("  (lockstep rows run as fast as they can: their % core is 100 by design; "
          "lockstep + gap is paced by the gap, not by deadlines)")


if __name__ == "__main__":
    main()
