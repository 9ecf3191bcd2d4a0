"""Lockstep speed with an external simulator over TCP loopback, next to the built-in world.

Two figures from the same run and machine:

* **built-in**: the default vehicle on :class:`hil.clock.LockstepClock` (dynamics, sensor models
  and ground truth in the process), at rest on the ground for ``--seconds``: ticks per wall s.
* **external**: the same autopilot with ``--simulator tcp://127.0.0.1:PORT`` (lockstep,
  :class:`hil.clock.SimulatorClock`) against a minimal raw-socket simulator in another process
  that listens like Gazebo classic, waits for the HEARTBEAT, then per step sends one
  pre-packed HIL_SENSOR (+ HIL_STATE_QUATERNION) and blocks until the HIL_ACTUATOR_CONTROLS
  answer; steps per wall s (= round trips) and the emulator's ticks per wall s.

The simulator steps at ``--rate`` Hz (400 = one emulator tick per step; 250 = PX4 SITL's IMU
rate, 1-2 ticks per step). Both figures are medians over ``--runs``. ``--thread`` runs the
simulator in a thread of this process instead (it then shares the GIL: slower).

    .venv/bin/python benchmarks/bench_hil.py [--seconds 10] [--runs 3] [--rate 400]
"""

from __future__ import annotations

import argparse
import multiprocessing
import socket
import statistics
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from pymavlink.dialects.v20 import common as mavlink2  # noqa: E402

from hil.bridge import SimulatorLink, SimulatorURL, simulator_world  # noqa: E402
from hil.clock import LockstepClock, SimulatorClock  # noqa: E402
from hil.runner import SimulatedVehicle, VehicleConfig  # noqa: E402

G = 9.80665
HIL_ACTUATOR_CONTROLS_ID = 93


def count_replies(buf: bytearray) -> int:
    """Consume complete MAVLink 2 frames from ``buf``; return how many were HIL_ACTUATOR_CONTROLS."""
    n = 0
    while True:
        start = buf.find(b"\xfd")
        if start < 0:
            buf.clear()
            return n
        if start:
            del buf[:start]
        if len(buf) < 10:
            return n
        size = 12 + buf[1] + (13 if buf[2] & 1 else 0)
        if len(buf) < size:
            return n
        if buf[7] | buf[8] << 8 | buf[9] << 16 == HIL_ACTUATOR_CONTROLS_ID:
            n += 1
        del buf[:size]


def raw_simulator(srv: socket.socket, steps: int, dt_us: int, result: dict) -> None:
    conn, _ = srv.accept()
    conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    mav = mavlink2.MAVLink(None, 1, 51)
    buf = bytearray()
    while b"\xfd" not in buf:  # the emulator's HEARTBEAT
        buf += conn.recv(4096)
    buf.clear()
    frames = []
    for k in range(steps):  # pre-pack: the simulator's own cost stays out of the figure
        t = (k + 1) * dt_us
        st = mav.hil_state_quaternion_encode(t, (1, 0, 0, 0), 0, 0, 0, 473977420, 85455940, 488000,
                                             0, 0, 0, 0, 0, 0, 0, -1000).pack(mav)
        se = mav.hil_sensor_encode(t, 0, 0, -G, 0, 0, 0, 0.21, 0, 0.42, 954.6, 0, 488, 20,
                                   0b1111111111111, 0).pack(mav)
        frames.append(st + se)
    t0 = time.perf_counter()
    for frame in frames:
        conn.sendall(frame)
        got = 0
        while got == 0:
            data = conn.recv(65536)
            if not data:
                result["error"] = "emulator closed"
                return
            buf += data
            got = count_replies(buf)
    result["wall"] = time.perf_counter() - t0
    conn.close()


def _simulator_process(srv: socket.socket, steps: int, dt_us: int, wall, done) -> None:
    result: dict = {}
    raw_simulator(srv, steps, dt_us, result)
    wall.value = result.get("wall", -1.0)
    done.set()


def run_external(seconds: float, rate_hz: float, thread: bool = False) -> tuple[float, float]:
    dt_us = round(1e6 / rate_hz)
    steps = round(seconds * rate_hz)
    srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    srv.bind(("127.0.0.1", 0))
    srv.listen(1)
    result: dict = {}
    if thread:
        th = threading.Thread(target=raw_simulator, args=(srv, steps, dt_us, result), daemon=True)
        finished = lambda: "wall" in result  # noqa: E731
    else:
        ctx = multiprocessing.get_context("fork")
        wall, done = ctx.Value("d", -1.0), ctx.Event()
        th = ctx.Process(target=_simulator_process, args=(srv, steps, dt_us, wall, done), daemon=True)
        finished = done.is_set
    th.start()
    link = SimulatorLink(SimulatorURL.parse(f"tcp://127.0.0.1:{srv.getsockname()[1]}?timeout=2"))
    vehicle = SimulatedVehicle(SimulatorClock(link), VehicleConfig(),
                               world=simulator_world(link, lambda _: None))
    ticks0 = vehicle.scheduler.stats.ticks
    # the simulator closes after its last step: the emulator then stops at once (until)
    vehicle.run_for(seconds + 5, until=finished)
    ticks = vehicle.scheduler.stats.ticks - ticks0
    th.join(10)
    if not thread and wall.value > 0:
        result["wall"] = wall.value
    vehicle.close()
    srv.close()
    if "wall" not in result:
        raise RuntimeError(result.get("error", "simulator did not finish"))
    return steps / result["wall"], ticks / result["wall"]


def run_builtin(seconds: float) -> float:
    vehicle = SimulatedVehicle(LockstepClock(), VehicleConfig())
    t0 = time.perf_counter()
    vehicle.run_for(seconds)
    wall = time.perf_counter() - t0
    ticks = vehicle.scheduler.stats.ticks
    vehicle.close()
    return ticks / wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per run")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--rate", type=float, default=400.0, help="the simulator's step rate, Hz")
    ap.add_argument("--thread", action="store_true", help="simulator in a thread, not a process")
    args = ap.parse_args()
    builtin, ext_steps, ext_ticks = [], [], []
    for _ in range(args.runs):
        builtin.append(run_builtin(args.seconds))
        s, t = run_external(args.seconds, args.rate, args.thread)
        ext_steps.append(s)
        ext_ticks.append(t)
    b, s, t = statistics.median(builtin), statistics.median(ext_steps), statistics.median(ext_ticks)
    print(f"built-in world, lockstep:            {b:8.0f} ticks/s  ({b / 400:5.1f}x real time at 400 Hz)")
    print(f"external simulator, TCP loopback:    {s:8.0f} steps/s  ({t:8.0f} ticks/s, "
          f"{s / args.rate:5.1f}x real time at {args.rate:g} Hz)")


if __name__ == "__main__":
    main()
