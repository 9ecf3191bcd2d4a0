"""The real-time loop: rate error, lateness and CPU of ``fcu-emu sim``'s 400 Hz scheduler.

Runs the whole simulated vehicle (every module, PX4 SITL's two MAVLink links streaming to
127.0.0.1 ports nobody reads) on a :class:`hil.clock.RealTimeClock` for a while, hovering in
Offboard under a 20 Hz setpoint stream from a companion in another process (a third, API
link; ``--client inloop`` runs it as a module of the loop instead, as before, and then its
pymavlink parsing counts in the CPU figure), and prints:

* tick rate achieved vs 400 Hz (rate error),
* lateness of each tick (wake time − absolute deadline): p50 / p99 / p99.9 / max, overruns,
* CPU used by the process as a share of one core.

    .venv/bin/python benchmarks/bench_realtime_loop.py [--seconds 20] [--spin-us 200] [--fifo]
    .venv/bin/python benchmarks/bench_realtime_loop.py --ab 3 --seconds 10

``--fifo`` tries SCHED_FIFO priority 50 (needs root or CAP_SYS_NICE) and falls back with a note.
``--spin-us N`` fixes the clock's spin margin (default: adaptive); ``--before`` runs the loop as
it was before issue 11 (200 µs fixed margin, default 50 µs timer slack, in-loop client).
``--ab N`` runs N alternating before/after pairs as separate processes (so a busy machine
affects both alike) and prints each run and the medians.
"""

from __future__ import annotations

import argparse
import ctypes
import multiprocessing
import os
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fcu.mavlink import open_link  # noqa: E402
from fcu.mavlink.endpoint import EndpointConfig  # noqa: E402
from hil.clock import RealTimeClock  # noqa: E402
from hil.runner import SimulatedVehicle  # noqa: E402
from tests.scenario.harness import Client  # noqa: E402


class SetpointFeeder:
    """A 20 Hz companion: streams a hover setpoint into the vehicle's API link."""

    name = "bench_feeder"
    rate_hz = 20.0

    def __init__(self, client: Client) -> None:
        self.client = client
        mav = client.mav
        self.sp = mav.set_position_target_local_ned_encode(0, 1, 1, 1, 3576, 0, 0, -3, 0, 0, 0, 0, 0, 0, 0, 0)
        self.n = 0

    def update(self, now_us: int) -> None:
        mav = self.client.mav
        self.client.send(self.sp)
        if self.n == 20:
            self.client.send(mav.command_long_encode(1, 1, 176, 0, 1, 6, 0, 0, 0, 0, 0))
        if self.n == 22:
            self.client.send(mav.command_long_encode(1, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0))
        self.client.poll()
        self.n += 1


def companion(port: int, stop) -> None:
    """The 20 Hz companion in its own process: hover setpoints, Offboard at 1 s, arm at 1.1 s;
    what the vehicle sends is drained unparsed."""
    from pymavlink.dialects.v20 import common as mavlink2

    mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setblocking(False)
    target = ("127.0.0.1", port)

    def send(msg) -> None:
        sock.sendto(msg.pack(mav), target)
        mav.seq = (mav.seq + 1) & 0xFF

    send(mav.heartbeat_encode(18, 8, 0, 0, 0, 4))
    n = 0
    t = time.monotonic()
    while not stop.is_set():
        send(mav.set_position_target_local_ned_encode(0, 1, 1, 1, 3576, 0, 0, -3, 0, 0, 0, 0, 0, 0, 0, 0))
        if n == 20:
            send(mav.command_long_encode(1, 1, 176, 0, 1, 6, 0, 0, 0, 0, 0))
        if n == 22:
            send(mav.command_long_encode(1, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0))
        if n % 20 == 0:
            send(mav.heartbeat_encode(18, 8, 0, 0, 0, 4))
        while True:
            try:
                sock.recv(65535)
            except BlockingIOError:
                break
        n += 1
        t += 0.05
        time.sleep(max(0.0, t - time.monotonic()))
    sock.close()


def pct(values: list[int], p: float) -> float:
    s = sorted(values)
    return s[min(len(s) - 1, int(p / 100 * len(s)))]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--spin-us", type=int, default=None)
    ap.add_argument("--fifo", action="store_true")
    ap.add_argument("--instance", type=int, default=30)
    ap.add_argument("--client", choices=("process", "inloop"), default="process")
    ap.add_argument("--before", action="store_true", help="the loop as before issue 11")
    ap.add_argument("--ab", type=int, default=0, metavar="N", help="N before/after pairs")
    args = ap.parse_args()
    if args.seconds <= 1.0:
        ap.error("--seconds must be more than 1 (the first second is warm-up)")
    if args.ab:
        return ab(args)
    if args.before:
        args.spin_us, args.client = 200, "inloop"
    if args.fifo:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(50))
            print("SCHED_FIFO 50")
        except PermissionError as exc:
            print(f"SCHED_FIFO not permitted ({exc}); running SCHED_OTHER")

    api = open_link("udp://127.0.0.1:0", "onboard")
    links = [api, *EndpointConfig.sitl(args.instance).open()]
    clock = RealTimeClock(spin_us=args.spin_us)
    if args.before:
        ctypes.CDLL(None).prctl(29, ctypes.c_ulong(50_000), 0, 0, 0)  # the kernel's default slack
    client = proc = stop = None
    if args.client == "inloop":
        client = Client(api.transport.local_address)
        extra = [SetpointFeeder(client)]
    else:
        stop = multiprocessing.get_context("fork").Event()
        proc = multiprocessing.get_context("fork").Process(
            target=companion, args=(api.transport.local_address[1], stop), daemon=True)
        proc.start()
        extra = []
    vehicle = SimulatedVehicle(clock, links=links, extra_modules=extra)
    vehicle.scheduler.record_lateness = True
    wall0, cpu0 = time.monotonic(), time.process_time()
    vehicle.run_for(args.seconds)
    wall, cpu = time.monotonic() - wall0, time.process_time() - cpu0
    stats = vehicle.scheduler.stats
    late = stats.lateness_us[400:]  # skip the first second (warm-up)
    rate = stats.ticks / wall
    z = vehicle.local_position.z
    vehicle.close()
    if client is not None:
        client.close()
    if proc is not None:
        stop.set()
        proc.join(5)
    margin = (f"{args.spin_us} us" if args.spin_us is not None
              else f"adaptive (ended at {clock.spin_ns // 1000} us)")
    label = "before issue 11" if args.before else f"client {args.client}"
    print(f"real-time loop, full stack, {args.seconds:g} s, spin margin {margin}, {label}:")
    print(f"  tick rate {rate:.1f} Hz (target 400; error {100 * (rate - 400) / 400:+.2f} %)")
    print(f"  lateness p50 {statistics.median(late):.0f} us, p99 {pct(late, 99):.0f} us, "
          f"p99.9 {pct(late, 99.9):.0f} us, max {max(late)} us; overruns {stats.overruns}")
    print(f"  CPU {100 * cpu / wall:.1f} % of one core; hover z = {z:.2f} m")
    print(f"RESULT cpu={100 * cpu / wall:.2f} p99={pct(late, 99):.0f} p50={statistics.median(late):.0f} "
          f"overruns={stats.overruns} ticks={stats.ticks}")


def ab(args: argparse.Namespace) -> None:
    """Alternate before/after runs in fresh processes; print every run and the medians."""
    runs: dict[str, list[dict[str, float]]] = {"before": [], "after": []}
    for i in range(args.ab):
        for name in ("before", "after") if i % 2 == 0 else ("after", "before"):
            cmd = [sys.executable, __file__, "--seconds", str(args.seconds), "--instance", str(args.instance)]
            if name == "before":
                cmd.append("--before")
            if args.fifo:
                cmd.append("--fifo")
            done = subprocess.run(cmd, capture_output=True, text=True, timeout=args.seconds * 4 + 60)
            line = next((x for x in done.stdout.splitlines() if x.startswith("RESULT ")), "")
            if not line:
                print(f"  {name} run {i + 1} failed:\n{done.stdout}{done.stderr}", flush=True)
            vals = {k: float(v) for k, v in (kv.split("=") for kv in line.split()[1:])}
            runs[name].append(vals)
            print(f"  {name:6s} run {i + 1}: CPU {vals.get('cpu', float('nan')):5.1f} %  p50 "
                  f"{vals.get('p50', 0):4.0f} us  p99 {vals.get('p99', 0):5.0f} us  overruns "
                  f"{vals.get('overruns', 0):.0f}/{vals.get('ticks', 0):.0f}", flush=True)
    for name, vals in runs.items():
        good = [v for v in vals if "cpu" in v]
        if good:
            med = {k: statistics.median(v[k] for v in good) for k in ("cpu", "p99", "overruns")}
            print(f"{name:6s} median: CPU {med['cpu']:.1f} % of one core, p99 lateness {med['p99']:.0f} us, "
                  f"overruns {med['overruns']:.0f} ({len(good)} runs of {args.seconds:g} s)")


if __name__ == "__main__":
    main()
