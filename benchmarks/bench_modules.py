"""Per-module cost of the 400 Hz loop: µs per call and µs per tick (amortised over all ticks).

The whole simulated vehicle as ``fcu-emu sim`` runs it (PX4 SITL's two UDP links streaming to
127.0.0.1 ports nobody reads, plus an API link with a 20 Hz companion hovering in Offboard),
each module's ``update`` wrapped in a CPU-time timer (``thread_time_ns``: time the process is
preempted by others is not counted). ``--lockstep`` (default)
measures the modules hot, back to back; ``--realtime`` measures them inside the paced loop
(cold caches after each sleep, as on the Pi) and also prints the loop's own share (sleep,
spin, scheduler) of the process CPU.

    .venv/bin/python benchmarks/bench_modules.py [--seconds 10] [--realtime] [--rate 400]
        [--baseline DIR [--baseline DIR2] [--runs 3]]

``--baseline DIR`` (repeatable): ``--runs`` rounds of one measurement per tree, each in a fresh
process, the starting tree rotating each round, so that a machine whose speed drifts affects
all alike; prints each module's median µs per tick per tree. DIR is a checkout of
another commit (``git archive COMMIT | tar -x -C DIR``); ``FCU_EMU_TREE=DIR`` makes a single
run import the code from DIR. The wrapper's own cost (two clock reads per call, ≈0.5 µs) is
included in every figure.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, os.environ.get("FCU_EMU_TREE") or str(Path(__file__).resolve().parents[1]))

from benchmarks.bench_realtime_loop import SetpointFeeder  # noqa: E402
from fcu.mavlink import open_link  # noqa: E402
from fcu.mavlink.endpoint import EndpointConfig  # noqa: E402
from hil.clock import LockstepClock, RealTimeClock  # noqa: E402
from hil.runner import SimulatedVehicle, VehicleConfig  # noqa: E402
from tests.scenario.harness import Client  # noqa: E402


class Timed:
    """Wraps one scheduler task's update, summing ns and counting calls."""

    def __init__(self, update) -> None:
        self.inner = update
        self.ns = 0
        self.calls = 0

    def __call__(self, now_us: int) -> None:
        t = time.thread_time_ns()
        self.inner(now_us)
        self.ns += time.thread_time_ns() - t
        self.calls += 1


def timed_run(vehicle: SimulatedVehicle, warm_up_s: float, seconds: float) -> dict:
    """Wrap every module of ``vehicle`` in a :class:`Timed`, run ``warm_up_s`` unmeasured, then
    ``seconds``: ``{"timers": {module name: Timed}, "ticks", "wall" (s), "cpu" (process s)}``."""
    timers: dict[str, Timed] = {}
    for task in vehicle.scheduler._tasks:
        timed = Timed(task.update)
        task.update = timed
        timers[task.module.name] = timed
    vehicle.run_for(warm_up_s)
    for t in timers.values():
        t.ns = t.calls = 0
    ticks0 = vehicle.scheduler.stats.ticks
    wall0, cpu0 = time.monotonic(), time.process_time()
    vehicle.run_for(seconds)
    wall, cpu = time.monotonic() - wall0, time.process_time() - cpu0
    return {"timers": timers, "ticks": vehicle.scheduler.stats.ticks - ticks0, "wall": wall, "cpu": cpu}


def measure(seconds: float, realtime: bool, rate_hz: int, instance: int) -> dict:
    api = open_link("udp://127.0.0.1:0", "onboard")
    links = [api, *EndpointConfig.sitl(instance).open()]
    clock = RealTimeClock() if realtime else LockstepClock()
    client = Client(api.transport.local_address)
    config = VehicleConfig(params={"IMU_GYRO_RATEMAX": rate_hz})
    vehicle = SimulatedVehicle(clock, config, links=links, extra_modules=[SetpointFeeder(client)])
    r = timed_run(vehicle, 1.0, seconds)  # warm-up: arm, climb
    vehicle.close()
    client.close()
    return r


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--realtime", action="store_true", help="paced loop instead of lockstep")
    ap.add_argument("--rate", type=int, default=400, help="IMU_GYRO_RATEMAX (tick rate)")
    ap.add_argument("--instance", type=int, default=31)
    ap.add_argument("--baseline", action="append", type=Path, default=[], metavar="DIR",
                    help="also measure the code in DIR (repeatable), alternating, fresh processes")
    ap.add_argument("--runs", type=int, default=3, help="--baseline: rounds (medians are printed)")
    args = ap.parse_args()
    if args.baseline:
        compare_trees(args)
        return
    r = measure(args.seconds, args.realtime, args.rate, args.instance)
    ticks, timers = r["ticks"], r["timers"]
    total_ns = sum(t.ns for t in timers.values())
    mode = "real time" if args.realtime else "lockstep"
    print(f"per-module cost, {mode}, {args.rate} Hz, {ticks} ticks ({args.seconds:g} s simulated):")
    print(f"  {'module':28s} {'calls/s':>8s} {'us/call':>8s} {'us/tick':>8s} {'% core':>7s}")
    sim_s = ticks / args.rate
    for name, t in sorted(timers.items(), key=lambda kv: -kv[1].ns):
        if not t.calls:
            continue
        per_call = t.ns / t.calls / 1e3
        per_tick = t.ns / ticks / 1e3
        share = 100 * t.ns / 1e9 / sim_s
        print(f"  {name:28s} {t.calls / sim_s:8.0f} {per_call:8.1f} {per_tick:8.2f} {share:6.2f}%")
    per_tick = total_ns / ticks / 1e3
    print(f"  {'all modules':28s} {'':8s} {'':8s} {per_tick:8.2f} {100 * total_ns / 1e9 / sim_s:6.2f}%")
    if args.realtime:
        loop = r["cpu"] - total_ns / 1e9
        print(f"  process CPU {100 * r['cpu'] / r['wall']:.1f} % of one core; outside the modules "
              f"(sleep/spin/scheduler) {100 * loop / r['wall']:.1f} %")


def _rotated(trees: list[Path], i: int) -> list[tuple[int, Path]]:
    """(index, tree) pairs, round ``i`` starting at tree ``i`` (no tree always runs first or last)."""
    pairs = list(enumerate(trees))
    return pairs[i % len(pairs):] + pairs[:i % len(pairs)]


def compare_trees(args: argparse.Namespace) -> None:
    """``--baseline``: per-module median µs per tick of each tree, side by side."""
    here = Path(__file__).resolve().parents[1]
    trees = [*(d.resolve() for d in args.baseline), here]
    per_tick: dict[Path, dict[str, list[float]]] = {t: {} for t in trees}
    for i in range(args.runs):
        for k, tree in _rotated(trees, i):
            cmd = [sys.executable, __file__, "--seconds", str(args.seconds), "--rate", str(args.rate),
                   "--instance", str(args.instance + k)] + (["--realtime"] if args.realtime else [])
            env = dict(os.environ)
            env.pop("FCU_EMU_TREE", None)
            if tree != here:
                env["FCU_EMU_TREE"] = str(tree)
            done = subprocess.run(cmd, capture_output=True, text=True, env=env,
                                  timeout=args.seconds * 40 + 120)
            rows = [line.split() for line in done.stdout.splitlines()[2:]]
            got = {r[0]: float(r[3]) for r in rows if len(r) == 5}
            for r in rows:
                if r[:2] == ["all", "modules"]:
                    got["all modules"] = float(r[2])
            if not got:
                print(f"round {i + 1} {tree} failed:\n{done.stdout}{done.stderr}")
            for name, v in got.items():
                per_tick[tree].setdefault(name, []).append(v)
            print(f"round {i + 1} {tree}: all modules {got.get('all modules', float('nan')):.2f} us/tick",
                  flush=True)
    first = per_tick[trees[0]] or per_tick[here]
    names = sorted({n for t in trees for n in per_tick[t]},
                   key=lambda n: -statistics.median(first.get(n, [0.0])))
    print(f"median us/tick over {args.runs} rounds ({args.rate} Hz, {args.seconds:g} s simulated each):")
    for k, tree in enumerate(trees):
        print(f"  [{k}] {tree}")
    print(f"  {'module':28s}" + "".join(f"{f'[{k}]':>10s}" for k in range(len(trees))))
    for name in names:
        vals = [statistics.median(per_tick[t][name]) if name in per_tick[t] else float("nan") for t in trees]
        print(f"  {name:28s}" + "".join(f"{v:10.2f}" for v in vals))


if __name__ == "__main__":
    main()
