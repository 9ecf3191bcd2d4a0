"""The real-time loop: rate error, lateness and CPU of ``fcu-emu sim``'s 400 Hz scheduler.

Runs the whole simulated vehicle (every module, PX4 SITL's two MAVLink links streaming to
127.0.0.1 ports nobody reads) on a :class:`hil.clock.RealTimeClock` for a while, hovering in
Offboard under a 20 Hz setpoint stream sent from a pymavlink client thread-free (in the loop's
own MAVLink link), and prints:

* tick rate achieved vs 400 Hz (rate error),
* lateness of each tick (wake time − absolute deadline): p50 / p99 / p99.9 / max, overruns,
* CPU used by the process as a share of one core.

    .venv/bin/python benchmarks/bench_realtime_loop.py [--seconds 20] [--spin-us 200] [--fifo]

``--fifo`` tries SCHED_FIFO priority 50 (needs root or CAP_SYS_NICE) and falls back with a note.
"""

from __future__ import annotations

import argparse
import os
import statistics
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


def pct(values: list[int], p: float) -> float:
    s = sorted(values)
    return s[min(len(s) - 1, int(p / 100 * len(s)))]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--spin-us", type=int, default=200)
    ap.add_argument("--fifo", action="store_true")
    ap.add_argument("--instance", type=int, default=30)
    args = ap.parse_args()
    if args.seconds <= 1.0:
        ap.error("--seconds must be more than 1 (the first second is warm-up)")
    if args.fifo:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(50))
            print("SCHED_FIFO 50")
        except PermissionError as exc:
            print(f"SCHED_FIFO not permitted ({exc}); running SCHED_OTHER")

    api = open_link("udp://127.0.0.1:0", "onboard")
    links = [api, *EndpointConfig.sitl(args.instance).open()]
    clock = RealTimeClock(spin_us=args.spin_us)
    client = Client(api.transport.local_address)
    vehicle = SimulatedVehicle(clock, links=links, extra_modules=[SetpointFeeder(client)])
    vehicle.scheduler.record_lateness = True
    wall0, cpu0 = time.monotonic(), time.process_time()
    vehicle.run_for(args.seconds)
    wall, cpu = time.monotonic() - wall0, time.process_time() - cpu0
    stats = vehicle.scheduler.stats
    late = stats.lateness_us[400:]  # skip the first second (warm-up)
    rate = stats.ticks / wall
    z = vehicle.local_position.z
    vehicle.close()
    client.close()
    print(f"real-time loop, full stack, {args.seconds:g} s, spin margin {args.spin_us} us:")
    print(f"  tick rate {rate:.1f} Hz (target 400; error {100 * (rate - 400) / 400:+.2f} %)")
    print(f"  lateness p50 {statistics.median(late):.0f} us, p99 {pct(late, 99):.0f} us, "
          f"p99.9 {pct(late, 99.9):.0f} us, max {max(late)} us; overruns {stats.overruns}")
    print(f"  CPU {100 * cpu / wall:.1f} % of one core; hover z = {z:.2f} m")


if __name__ == "__main__":
    main()
