"""DroneCAN output benchmark: sustained CAN frames/s and setpoint → frame latency.

Measures, on python-can's in-process ``virtual`` bus (and, with ``--slcan``, slcan over a socat
pty pair to a second process):

1. encode cost: hand-packed vs dronecan's generic RawCommand encoder (µs per message);
2. sustained frames/s: RawCommand ×4 (1 frame) and ×8 (3 frames) sent back to back through
   ``DroneCanOutput`` from the output module (``OutputModule.update``), no rate cap;
3. setpoint → frame latency p50/p99: wall time from publishing ``actuator_motors`` to an observer
   on the same bus receiving the RawCommand frame, one 400 Hz cycle at a time.

Run: ``.venv/bin/python benchmarks/bench_can.py [--seconds 1.0] [--slcan]``. Not a test: numbers
vary with the machine; nothing is asserted.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
import timeit

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import can  # noqa: E402
import dronecan  # noqa: E402

from drivers.can.codec import message_frames, raw_command_frames  # noqa: E402
from drivers.output import open_output  # noqa: E402
from fcu.bus import Bus  # noqa: E402
from fcu.msg.actuators import ActuatorMotors  # noqa: E402
from fcu.msg.outputs import ActuatorArmed  # noqa: E402
from fcu.msg.topics import actuator_armed, actuator_motors  # noqa: E402
from fcu.output import OutputModule  # noqa: E402
from fcu.output.params import PARAMS  # noqa: E402
from fcu.params.store import Parameters  # noqa: E402

NAN = float("nan")


def pct(xs: list[float], q: float) -> float:
    s = sorted(xs)
    return s[min(len(s) - 1, int(q * len(s)))]


def encode_costs() -> None:
    for n in (4, 8):
        cmds = list(range(100, 100 + 1000 * n, 1000))
        k = 3000
        msg = dronecan.uavcan.equipment.esc.RawCommand
        fast = timeit.timeit(lambda c=cmds: raw_command_frames(c, 5), number=k) / k * 1e6
        k3 = k // 3
        slow = timeit.timeit(lambda c=cmds, m=msg: message_frames(m(cmd=c), 5), number=k3) / k3 * 1e6
        print(f"encode RawCommand x{n}: hand-packed {fast:6.1f} us, dronecan DSDL {slow:6.1f} us")


def make(n_motors: int, url: str, rate: str = "400"):
    p = Parameters(PARAMS)
    for i in range(1, n_motors + 1):
        p.set(f"UAVCAN_EC_FUNC{i}", 100 + i)
    drv = open_output(f"{url}{'&' if '?' in url else '?'}arm=1&rate={rate}&watchdog_ms=50", params=p)
    bus = Bus()
    mod = OutputModule(bus, p, [drv])
    return bus, mod, drv


def sustained(n_motors: int, seconds: float) -> None:
    obs = can.Bus("bench-rate", interface="virtual", rx_queue_size=0)
    bus, mod, drv = make(n_motors, "dronecan+virtual://bench-rate", rate="400")
    drv.esc_period_us = 0  # no rate cap: as fast as the path goes
    control = tuple(0.5 for _ in range(n_motors)) + (NAN,) * (12 - n_motors)
    t_us = 0
    f0 = drv.frames_sent
    end = time.perf_counter() + seconds
    ticks = 0
    start = time.perf_counter()
    while time.perf_counter() < end:
        for _ in range(100):
            bus.publish(actuator_motors, ActuatorMotors(t_us, control=control))
            bus.publish(actuator_armed, ActuatorArmed(t_us, armed=True))
            mod.update(t_us)
            t_us += 2500
            ticks += 1
        while obs.recv(0.0) is not None:
            pass
    dt = time.perf_counter() - start
    frames = drv.frames_sent - f0
    print(f"sustained x{n_motors}: {frames / dt:8.0f} frames/s, {ticks / dt:7.0f} RawCommand/s "
          f"({dt / ticks * 1e6:5.1f} us per output cycle incl. module)")
    drv.close()
    obs.shutdown()


def latency(url: str, observer: can.BusABC | None, seconds: float, label: str) -> None:
    bus, mod, drv = make(4, url)
    obs = observer
    lat: list[float] = []
    t_us = 0
    period = 0.0025
    next_t = time.perf_counter()
    end = next_t + seconds
    control = (0.5,) * 4 + (NAN,) * 8
    lost = 0
    while time.perf_counter() < end:
        while time.perf_counter() < next_t:
            pass
        next_t += period
        t0 = time.perf_counter()
        bus.publish(actuator_motors, ActuatorMotors(t_us, control=control))
        bus.publish(actuator_armed, ActuatorArmed(t_us, armed=True))
        mod.update(t_us)
        t_us += 2500
        got = False
        while True:
            m = obs.recv(0.02) if obs is not None else None
            if m is None:
                break
            if (m.arbitration_id >> 8) & 0xFFFF == 1030:
                got = True
                break
        if got:
            lat.append((time.perf_counter() - t0) * 1e6)
        else:
            lost += 1
    drv.close()
    if lat:
        print(f"latency {label}: p50 {pct(lat, 0.5):7.1f} us, p99 {pct(lat, 0.99):7.1f} us, "
              f"max {max(lat):7.1f} us over {len(lat)} setpoints ({lost} lost)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=1.0)
    ap.add_argument("--slcan", action="store_true", help="also measure slcan over a socat pty pair")
    a = ap.parse_args()
    encode_costs()
    sustained(4, a.seconds)
    sustained(8, a.seconds)
    obs = can.Bus("bench-lat", interface="virtual")
    latency("dronecan+virtual://bench-lat", obs, a.seconds, "virtual bus")
    obs.shutdown()
    if a.slcan:
        if shutil.which("socat") is None:
            print("slcan: socat not installed, skipped")
            return
        d = tempfile.mkdtemp()
        pa, pb = os.path.join(d, "A"), os.path.join(d, "B")
        sp = subprocess.Popen(["socat", f"pty,raw,echo=0,link={pa}", f"pty,raw,echo=0,link={pb}"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            while not (os.path.exists(pa) and os.path.exists(pb)):
                time.sleep(0.01)
            far = can.Bus(channel=pb, interface="slcan", bitrate=1_000_000, sleep_after_open=0)
            latency(f"dronecan+slcan://{pa}?sleep_after_open=0", far, a.seconds, "slcan over pty")
            far.shutdown()
        finally:
            sp.terminate()
            sp.wait()


if __name__ == "__main__":
    main()
