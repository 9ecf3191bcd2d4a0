"""Lockstep speed of the whole stack: simulated seconds per wall second.

Runs a simulated quad (all modules at PX4's rates, both PX4 SITL MAVLink links streaming on
UDP loopback: the GCS link to a port nobody reads, the offboard link to a pymavlink client)
through: boot, arm in Offboard, a 5 m climb and hover, the client streaming a setpoint at 20 Hz
and reading everything it is sent (raw bytes; ``--decode`` also parses them with pymavlink,
which costs the client ~10 µs per tick — the client's cost, not the emulator's). Prints the
median of several runs. ``--no-links``: one onboard link only. ``--airframes 4001,10040``: the
same run once per airframe in turn (4001: PX4 SITL's gz x500, the default; 10040: SIH's quad),
each airframe's median printed, so the vehicle models' costs compare
within one run.

    .venv/bin/python benchmarks/bench_lockstep.py [--seconds 30] [--runs 5] [--no-links] [--decode]
        [--airframes 4001,10040]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fcu.mavlink import open_link  # noqa: E402
from fcu.mavlink.endpoint import EndpointConfig  # noqa: E402
from hil.clock import LockstepClock  # noqa: E402
from hil.runner import SimulatedVehicle  # noqa: E402
from tests.scenario.harness import Client  # noqa: E402


def drain(sock) -> int:
    """Read (without decoding) everything the vehicle sent; returns the byte count."""
    n = 0
    while True:
        try:
            n += len(sock.recv(65535))
        except BlockingIOError:
            return n


def one_run(seconds: float, with_links: bool, instance: int, decode: bool) -> tuple[float, float, int]:
    if with_links:
        links = EndpointConfig.sitl(instance).open()
        api = links[1]
    else:
        api = open_link("udp://127.0.0.1:0", "onboard")
        links = [api]
    vehicle = SimulatedVehicle(LockstepClock(), links=links)
    client = Client(("127.0.0.1", api.transport.local_address[1]))
    mav = client.mav
    sp = mav.set_position_target_local_ned_encode(0, 1, 1, 1, 3576, 0, 0, -5, 0, 0, 0, 0, 0, 0, 0, 0)
    client.send(mav.heartbeat_encode(6, 8, 0, 0, 0, 4))
    for _ in range(10):
        client.send(sp)
        vehicle.run_for(0.05)
    client.send(mav.command_long_encode(1, 1, 176, 0, 1, 6, 0, 0, 0, 0, 0))
    vehicle.run_for(0.05)
    client.send(mav.command_long_encode(1, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0))
    client.poll()
    t0 = time.perf_counter()
    sim0 = vehicle.now_us
    received = 0
    for _ in range(round(seconds * 20)):
        client.send(sp)
        vehicle.run_for(0.05)
        if decode:
            client.poll()
        else:
            received += drain(client.sock)
    wall = time.perf_counter() - t0
    sim = (vehicle.now_us - sim0) / 1e6
    z = vehicle.local_position.z
    vehicle.close()
    client.close()
    return sim / wall, z, received


def compare_airframes(args: argparse.Namespace) -> None:
    """``--airframes``: alternate the airframes run by run; print each one's median."""
    global SimulatedVehicle
    from dataclasses import replace

    from hil.runner import VehicleConfig

    base = SimulatedVehicle
    airframes = [int(a) for a in args.airframes.split(",")]
    speeds: dict[int, list[float]] = {a: [] for a in airframes}
    try:
        for i in range(args.runs):
            for k, airframe in enumerate(airframes):
                def with_airframe(clock, config=None, _a=airframe, **kw):
                    return base(clock, replace(config or VehicleConfig(), airframe=_a), **kw)
                SimulatedVehicle = with_airframe
                rtf, z, _ = one_run(args.seconds, not args.no_links, 20 + i * len(airframes) + k, args.decode)
                speeds[airframe].append(rtf)
                print(f"run {i + 1} airframe {airframe}: {rtf:7.1f}x real time (z = {z:.2f} m)")
    finally:
        SimulatedVehicle = base
    for airframe, v in speeds.items():
        print(f"airframe {airframe}: median {statistics.median(v):.1f}x real time "
              f"(min {min(v):.1f}, max {max(v):.1f}, {args.runs} runs of {args.seconds:g} s)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--airframes", default=None, metavar="N,M",
                    help="run these airframes in turn (e.g. 4001,10040) and compare their medians")
    ap.add_argument("--no-links", action="store_true", help="only the client's link, no SITL links")
    ap.add_argument("--decode", action="store_true",
                    help="the client also decodes every message with pymavlink (counts its cost too)")
    args = ap.parse_args()
    if args.airframes:
        compare_airframes(args)
        return
    speeds = []
    for i in range(args.runs):
        rtf, z, received = one_run(args.seconds, not args.no_links, 20 + i, args.decode)
        speeds.append(rtf)
        rx = "" if args.decode else f", client received {received / args.seconds / 1000:.1f} kB per sim s"
        print(f"run {i + 1}: {rtf:7.1f}x real time (z = {z:.2f} m{rx})")
    print(f"lockstep, full stack{'' if args.no_links else ' + SITL MAVLink streams'}: "
          f"median {statistics.median(speeds):.1f}x real time "
          f"(min {min(speeds):.1f}, max {max(speeds):.1f}, {args.runs} runs of {args.seconds:g} s)")


if __name__ == "__main__":
    main()
