"""ROS 2 over DDS: setpoint-in → actuator latency and sustained samples/s of ``--dds``.

A real-time vehicle (SIH quad, 400 Hz, the ``uxrce_dds_client`` bridge on Cyclone DDS, loopback
only) runs in this process; a client process on plain Cyclone DDS (rclcpp-default QoS) arms it
in Offboard with ``direct_actuator`` (px4_ros_com's sequence) and then streams
``/fmu/in/actuator_motors`` whose last slot carries a sequence number.

* **Latency**: client write (``time.monotonic_ns``, system-wide) → the tick in which the
  simulated motors were stepped with that sample (a probe module right after the simulator).
  This is DDS delivery + the bridge's queue (drained once per 2.5 ms tick, after the
  world's act modules, so a sample is used by the next tick) + the scheduler. p50 / p99 / max.
* **Throughput**: the client writes as fast as it can (or at ``--rate``) for a few seconds;
  samples/s the bridge took in, samples dropped, loop overruns.

    .venv/bin/python benchmarks/bench_dds.py [--seconds 5] [--latency-hz 50] [--rate 0]
"""

from __future__ import annotations

import argparse
import multiprocessing
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from drivers.dds.cli import Ros2Interface  # noqa: E402
from drivers.dds.cyclone import CycloneTransport  # noqa: E402
from fcu.msg.topics import actuator_motors  # noqa: E402
from hil.clock import RealTimeClock  # noqa: E402
from hil.runner import SimulatedVehicle, VehicleConfig  # noqa: E402

DOMAIN = 211
NAN = float("nan")


def client(domain: int, latency_hz: float, latency_s: float, burst_s: float, burst_rate: float,
           out: multiprocessing.Queue) -> None:
    from tests.dds.ros_client import Node
    node = Node(domain)
    t_wait = time.monotonic()
    while time.monotonic() - t_wait < 15.0:
        node.spin()
        if node.status is not None and node.pubs["vehicle_command"].get_matched_subscriptions():
            break
        time.sleep(0.05)
    seq = 0
    sent: dict[int, int] = {}

    def motors(mark: bool) -> None:
        nonlocal seq
        seq += 1
        control = [0.3] * 4 + [NAN] * 7 + [float(seq)]
        if mark:
            sent[seq] = time.monotonic_ns()
        node.publish("actuator_motors", control=control)

    for n in range(20):  # offboard_control.cpp: 10 setpoints, mode + arm, then stream
        if n == 10:
            node.command(176, 1.0, 6.0)
            node.command(400, 1.0)
        node.publish("offboard_control_mode", direct_actuator=True)
        motors(False)
        time.sleep(0.1)
    # latency: a paced stream (offboard_control_mode at 10 Hz alongside)
    armed = False
    t0 = time.monotonic()
    next_ocm = t0
    period = 1.0 / latency_hz
    next_sp = t0
    while time.monotonic() - t0 < latency_s:
        now = time.monotonic()
        if now >= next_ocm:
            node.publish("offboard_control_mode", direct_actuator=True)
            next_ocm += 0.1
            node.spin()
            armed = node.status is not None and node.status.arming_state == 2 and node.status.nav_state == 14
        if now >= next_sp:
            motors(True)
            next_sp += period
        time.sleep(0.0005)
    lat_sent = dict(sent)
    sent.clear()
    # throughput: as fast as possible (or at burst_rate)
    first = seq + 1
    t0 = time.monotonic()
    next_ocm = t0
    next_sp = t0
    while time.monotonic() - t0 < burst_s:
        now = time.monotonic()
        if now >= next_ocm:
            node.publish("offboard_control_mode", direct_actuator=True)
            next_ocm += 0.1
        if burst_rate <= 0 or now >= next_sp:
            motors(False)
            next_sp += 1.0 / burst_rate if burst_rate > 0 else 0
    elapsed = time.monotonic() - t0
    out.put({"lat_sent": lat_sent, "burst_first": first, "burst_last": seq, "burst_s": elapsed,
             "armed": armed})


class Probe:
    """Right after the simulator stepped: which sequence number the motors just used."""

    name = "bench_probe"
    rate_hz = 400.0

    def __init__(self, vehicle_ref: list) -> None:
        self.ref = vehicle_ref
        self.seen: dict[int, int] = {}
        self._ch = None

    def update(self, now_us: int) -> None:
        if self._ch is None:
            self._ch = self.ref[0].bus.channel(actuator_motors)
        msg = self._ch.latest
        if msg is None:
            return
        mark = msg.control[11]
        if mark == mark and mark >= 1.0:
            k = int(mark)
            if k not in self.seen:
                self.seen[k] = time.monotonic_ns()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=5.0, help="length of each phase")
    ap.add_argument("--latency-hz", type=float, default=50.0)
    ap.add_argument("--rate", type=float, default=0.0, help="burst write rate (0 = as fast as possible)")
    args = ap.parse_args()
    transport = CycloneTransport(DOMAIN, "")
    ros2 = Ros2Interface([transport])
    ref: list = []
    probe = Probe(ref)
    vehicle = SimulatedVehicle(RealTimeClock(), VehicleConfig(airframe=10040),
                               extra_modules=[probe, *ros2.modules])
    ref.append(vehicle)
    ros2.bind(vehicle)
    ctx = multiprocessing.get_context("spawn")
    q = ctx.Queue()
    proc = ctx.Process(target=client,
                       args=(DOMAIN, args.latency_hz, args.seconds, args.seconds, args.rate, q))
    proc.start()
    total = 2.0 + 2.0 + 2 * args.seconds + 3.0
    bridge = ros2.bridges[0]
    received_at: list[tuple[float, int]] = []

    class Sampler:
        name = "bench_sampler"
        rate_hz = 100.0

        def update(self, now_us: int) -> None:
            received_at.append((time.monotonic(), bridge.stats.received))

    vehicle.scheduler.add(Sampler())
    try:
        vehicle.run_for(total, until=lambda: not proc.is_alive() and not q.empty())
        result = q.get(timeout=30)
    finally:
        proc.join(timeout=10)
        vehicle.shutdown()
        ros2.close()
    lat = sorted((probe.seen[k] - t) / 1e3 for k, t in result["lat_sent"].items() if k in probe.seen)
    missed = len(result["lat_sent"]) - len(lat)
    n_burst = result["burst_last"] - result["burst_first"] + 1
    stats = vehicle.scheduler.stats
    print(f"client armed in Offboard (direct_actuator): {result['armed']}")
    if lat:
        q99 = lat[min(len(lat) - 1, int(0.99 * len(lat)))]
        print(f"latency DDS write -> simulated motors ({len(lat)} samples at {args.latency_hz:g} Hz, "
              f"{missed} not seen): p50 {statistics.median(lat) / 1e3:.2f} ms, p99 {q99 / 1e3:.2f} ms, "
              f"max {lat[-1] / 1e3:.2f} ms")
    print(f"throughput: client wrote {n_burst} actuator_motors in {result['burst_s']:.2f} s "
          f"({n_burst / result['burst_s']:.0f}/s); bridge took in {bridge.stats.received} samples in all, "
          f"transport dropped {transport.stats.dropped}, malformed {bridge.stats.malformed}")
    if len(received_at) > 2:
        # the busiest 1 s window of samples taken in
        best = 0
        j = 0
        for i in range(len(received_at)):
            while received_at[i][0] - received_at[j][0] > 1.0:
                j += 1
            best = max(best, received_at[i][1] - received_at[j][1])
        print(f"sustained: {best} samples/s taken in by the bridge (busiest second)")
    print(f"loop: {stats.ticks} ticks, {stats.overruns} overruns")
    return 0


if __name__ == "__main__":
    sys.exit(main())
