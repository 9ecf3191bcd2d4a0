"""Lockstep speed of the whole stack: simulated seconds per wall second.

Runs a simulated quad (all modules at PX4's rates, both PX4 SITL MAVLink links streaming on
UDP loopback: the GCS link to a port nobody reads, the offboard link to a pymavlink client)
through: boot, arm in Offboard, a 5 m climb and hover, the client streaming a setpoint at 20 Hz
and reading everything it is sent (raw bytes; ``--decode`` also parses them with pymavlink,
which costs the client ~10 µs per tick — the client's cost, not the emulator's). Prints the
median of several runs. ``--no-links``: one onboard link only. ``--airframes 4001,10040``: the
same run once per airframe in turn (4001: PX4 SITL's gz x500, the default; 10040: SIH's quad),
each airframe's median printed, so the vehicle models' costs compare
within one run. Each vehicle type flies its own profile with the same links and client: a
multicopter the Offboard climb, a rover (10045, 10048, 10049) Offboard velocity 1.5 m/s north,
a fixed wing (10041) a runway takeoff (MAV_CMD_NAV_TAKEOFF) and the Hold loiter after it —
``--airframes 4001,10041,10048`` is the lockstep speed per vehicle type.
``--compare-sensors``: each run is done twice, alternating, with the built-in
world's sensor models + the sensor-fed estimator (the default) and without them (ground-truth
estimator, EMU_EKF_SRC 1, as before the sensor models); both medians are printed, and the
process CPU time per tick too (steadier than wall time on a shared machine).

    .venv/bin/python benchmarks/bench_lockstep.py [--seconds 30] [--runs 5] [--no-links] [--decode]
        [--airframes 4001,10040]
        [--compare-sensors] [--instance 20]
        [--baseline DIR [--baseline DIR2]]

``--baseline DIR`` (repeatable): each run is done once per tree, in fresh processes one after
the other, the starting tree rotating each round (a machine whose speed drifts affects all
alike, and no tree always runs first or last): this script on
the code in DIR (a checkout of an older commit: ``git archive COMMIT | tar -x -C DIR``), then
on this tree; every run and each tree's median speed and CPU µs per tick are printed.
``FCU_EMU_TREE=DIR`` makes a single run import the code from DIR.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, os.environ.get("FCU_EMU_TREE") or str(Path(__file__).resolve().parents[1]))

from fcu.mavlink import open_link  # noqa: E402
from fcu.mavlink.endpoint import EndpointConfig  # noqa: E402

try:
    from hil import startup  # noqa: E402
except ImportError:  # a --baseline tree from before hil.startup (no sensor models to switch off)
    startup = None
from hil.clock import LockstepClock  # noqa: E402
from hil.runner import SimulatedVehicle, VehicleConfig  # noqa: E402
from tests.scenario.harness import Client  # noqa: E402


def drain(sock) -> int:
    """Read (without decoding) everything the vehicle sent; returns the byte count."""
    n = 0
    while True:
        try:
            n += len(sock.recv(65535))
        except BlockingIOError:
            return n


def one_run(seconds: float, with_links: bool, instance: int, decode: bool,
            sensors: bool = True, cpu_us: list[float] | None = None) -> tuple[float, float, int]:
    """Speed (sim s per wall s), final z, bytes the client received; ``cpu_us`` gets the
    process CPU time per simulated tick (µs) appended."""
    if with_links:
        links = EndpointConfig.sitl(instance).open()
        api = links[1]
    else:
        api = open_link("udp://127.0.0.1:0", "onboard")
        links = [api]
    saved = list(startup.SENSOR_MODULES) if startup is not None else []
    if not sensors:
        startup.SENSOR_MODULES[:] = saved[:2]  # ground truth + battery only
    try:
        config = VehicleConfig(params={} if sensors else {"EMU_EKF_SRC": 1})
        vehicle = SimulatedVehicle(LockstepClock(), config, links=links)
    finally:
        if startup is not None:
            startup.SENSOR_MODULES[:] = saved
    client = Client(("127.0.0.1", api.transport.local_address[1]))
    mav = client.mav
    vehicle_type = vehicle.world.vehicle_type
    if vehicle_type == "rover":  # Offboard velocity: 1.5 m/s north (position, accel, yaw ignored)
        sp = mav.set_position_target_local_ned_encode(0, 1, 1, 1, 3527, 0, 0, 0, 1.5, 0, 0, 0, 0, 0, 0, 0)
    else:  # the multicopter's Offboard climb; a fixed wing streams it too but flies Takeoff
        sp = mav.set_position_target_local_ned_encode(0, 1, 1, 1, 3576, 0, 0, -5, 0, 0, 0, 0, 0, 0, 0, 0)
    client.send(mav.heartbeat_encode(6, 8, 0, 0, 0, 4))
    for _ in range(10):
        client.send(sp)
        vehicle.run_for(0.05)
    if vehicle_type != "fixedwing":
        client.send(mav.command_long_encode(1, 1, 176, 0, 1, 6, 0, 0, 0, 0, 0))
        vehicle.run_for(0.05)
    client.send(mav.command_long_encode(1, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0))
    if vehicle_type == "fixedwing":  # runway takeoff to MIS_TAKEOFF_ALT, then Hold (loiter)
        vehicle.run_for(0.05)
        nan = float("nan")
        client.send(mav.command_long_encode(1, 1, 22, 0, nan, 0, 0, nan, nan, nan, nan))
    client.poll()
    t0 = time.perf_counter()
    c0 = time.process_time()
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
    if cpu_us is not None:
        cpu_us.append((time.process_time() - c0) / max(1e-9, (vehicle.now_us - sim0) / 2500.0) * 1e6)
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
                rtf, z, _ = one_run(args.seconds, not args.no_links, args.instance + i * len(airframes) + k,
                                   args.decode)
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
    ap.add_argument("--instance", type=int, default=20,
                    help="SITL instance of the first run's links; run n uses instance + n (default 20)")
    ap.add_argument("--decode", action="store_true",
                    help="the client also decodes every message with pymavlink (counts its cost too)")
    ap.add_argument("--compare-sensors", action="store_true",
                    help="also run without the sensor models (ground-truth estimator), alternating")
    ap.add_argument("--baseline", action="append", type=Path, default=[], metavar="DIR",
                    help="also run on the code in DIR (repeatable), alternating, fresh processes")
    args = ap.parse_args()
    if args.baseline:
        compare_trees(args)
        return
    if args.compare_sensors:
        both: dict[bool, list[float]] = {True: [], False: []}
        cpu: dict[bool, list[float]] = {True: [], False: []}
        label = {True: "sensor models + sensor estimator", False: "ground-truth estimator, no sensors"}
        for i in range(args.runs):
            for sensors in (False, True):
                rtf, z, _ = one_run(args.seconds, not args.no_links, args.instance + 2 * i + sensors,
                                    args.decode, sensors, cpu[sensors])
                both[sensors].append(rtf)
                print(f"run {i + 1} {label[sensors]}: {rtf:7.1f}x, {cpu[sensors][-1]:.1f} µs CPU/tick "
                      f"(z = {z:.2f} m)")
        for sensors in (False, True):
            v = both[sensors]
            print(f"{label[sensors]}: median {statistics.median(v):.1f}x (min {min(v):.1f}, "
                  f"max {max(v):.1f}), median {statistics.median(cpu[sensors]):.1f} µs CPU/tick")
        loss = 1.0 - statistics.median(both[True]) / statistics.median(both[False])
        extra = statistics.median(cpu[True]) / statistics.median(cpu[False]) - 1.0
        print(f"cost of the sensor path: {100.0 * loss:.1f} % of the lockstep speed, "
              f"+{100.0 * extra:.1f} % CPU per tick")
        return
    if args.airframes:
        compare_airframes(args)
        return
    speeds = []
    cpu: list[float] = []
    for i in range(args.runs):
        rtf, z, received = one_run(args.seconds, not args.no_links, args.instance + i, args.decode,
                                   cpu_us=cpu)
        speeds.append(rtf)
        rx = "" if args.decode else f", client received {received / args.seconds / 1000:.1f} kB per sim s"
        print(f"run {i + 1}: {rtf:7.1f}x real time, {cpu[-1]:.1f} µs CPU/tick (z = {z:.2f} m{rx})")
    print(f"lockstep, full stack{'' if args.no_links else ' + SITL MAVLink streams'}: "
          f"median {statistics.median(speeds):.1f}x real time "
          f"(min {min(speeds):.1f}, max {max(speeds):.1f}, {args.runs} runs of {args.seconds:g} s), "
          f"median {statistics.median(cpu):.1f} µs CPU/tick")


def compare_trees(args: argparse.Namespace) -> None:
    """``--baseline``: one run per tree in turn (baselines, then this tree), ``args.runs`` rounds."""
    here = Path(__file__).resolve().parents[1]
    trees = [*(d.resolve() for d in args.baseline), here]
    speeds: dict[Path, list[float]] = {t: [] for t in trees}
    cpu: dict[Path, list[float]] = {t: [] for t in trees}
    for i in range(args.runs):
        for tree in trees[i % len(trees):] + trees[:i % len(trees)]:
            cmd = [sys.executable, __file__, "--runs", "1", "--seconds", str(args.seconds),
                   "--instance", str(args.instance)]
            cmd += ["--no-links"] if args.no_links else []
            cmd += ["--decode"] if args.decode else []
            env = dict(os.environ)
            env.pop("FCU_EMU_TREE", None)
            if tree != here:
                env["FCU_EMU_TREE"] = str(tree)
            done = subprocess.run(cmd, capture_output=True, text=True, env=env,
                                  timeout=args.seconds * 20 + 120)
            m = re.search(r"median ([0-9.]+)x real time .*median ([0-9.]+) µs CPU/tick", done.stdout)
            if m is None:
                print(f"run {i + 1} {tree} failed:\n{done.stdout}{done.stderr}")
                continue
            speeds[tree].append(float(m.group(1)))
            cpu[tree].append(float(m.group(2)))
            print(f"run {i + 1} {tree}: {speeds[tree][-1]:7.1f}x real time, {cpu[tree][-1]:.1f} µs CPU/tick",
                  flush=True)
    for tree in trees:
        if speeds[tree]:
            v = speeds[tree]
            print(f"{tree}: median {statistics.median(v):.1f}x real time (min {min(v):.1f}, "
                  f"max {max(v):.1f}), median {statistics.median(cpu[tree]):.1f} µs CPU/tick, "
                  f"{len(v)} runs of {args.seconds:g} s")


if __name__ == "__main__":
    main()
