"""MAVLink endpoint throughput and cost.

Run: ``.venv/bin/python benchmarks/bench_mavlink.py [--messages N] [--repeats R]``

Rows:
* ``ingest SET_POSITION_TARGET_LOCAL_NED``: messages/s the receiver takes in over UDP loopback
  from a pymavlink sender in another process (sender paced in bursts so the socket buffer
  never overflows; the count of offboard_control_mode publications must equal the number sent:
  lossless).
* ``encode <STREAM>``: µs per stream message (payload from the bus + frame + queue + one write
  per message to a null transport).
* ``idle tick``: µs per receiver + streamer tick, SITL's two links (GCS normal + SITL rates,
  onboard), only vehicle_status published (HEARTBEAT/SYS_STATUS/... still go out).
* ``loaded tick``: the same with attitude/position/motors published every tick, so every
  stream sends at its full rate (null transport: socket cost excluded).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import select
import statistics
import time

from fcu.bus import Bus
from fcu.mavlink import MavlinkEndpoint, MavlinkLink, open_link
from fcu.mavlink.params import PARAMS
from fcu.mavlink.streams import SITL_GCS_OVERRIDES_HZ, SPECS
from fcu.msg import topics
from fcu.msg.actuators import ActuatorMotors
from fcu.msg.estimate import VehicleAttitude, VehicleGlobalPosition, VehicleLocalPosition
from fcu.msg.sensors import SensorGps
from fcu.msg.status import HomePosition, VehicleStatus
from fcu.params import Parameters


class NullTransport:
    description = "null"
    is_serial = False
    peer = None

    def __init__(self) -> None:
        from drivers.mavlink.base import TransportStats
        self.stats = TransportStats()

    def read(self) -> bytes:
        return b""

    def write(self, data: bytes) -> None:
        pass

    def close(self) -> None:
        pass

    def fileno(self) -> int:
        return -1


def _sender(port: int, n: int, burst: int, go) -> None:
    import socket

    from pymavlink.dialects.v20 import common as mavlink2
    mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    frames = []
    for i in range(n):
        frames.append(mav.set_position_target_local_ned_encode(
            i, 1, 1, 1, 3576, 1.0 + i * 1e-3, 2.0, -3.0, 0, 0, 0, 0, 0, 0, 0, 0).pack(mav))
        mav.seq = (mav.seq + 1) & 0xFF
    go.wait()
    for i in range(0, n, burst):
        for f in frames[i:i + burst]:
            sock.sendto(f, ("127.0.0.1", port))
        time.sleep(0.0005)


def bench_ingest(n: int) -> tuple[float, int]:
    bus = Bus()
    params = Parameters(PARAMS)
    link = open_link("udpin://127.0.0.1:0", "onboard")
    ep = MavlinkEndpoint(bus, params, [link])
    go = mp.Event()
    proc = mp.Process(target=_sender, args=(link.transport.local_address[1], n, 50, go))
    proc.start()
    got = 0
    now = 0
    go.set()
    t0 = None
    deadline = time.monotonic() + 30
    while got < n and time.monotonic() < deadline:
        select.select([link.transport], [], [], 0.2)
        if t0 is None:
            t0 = time.perf_counter()
        ep.receiver.update(now)
        now += 2500
        got = bus.generation(topics.offboard_control_mode)
    dt = time.perf_counter() - (t0 or time.perf_counter())
    proc.join()
    ep.close()
    return got / dt if dt > 0 else 0.0, got


def bench_encode(name: str, reps: int, repeats: int) -> float:
    bus = Bus()
    params = Parameters(PARAMS)
    link = MavlinkLink(NullTransport(), "onboard")
    ep = MavlinkEndpoint(bus, params, [link])
    bus.publish(topics.vehicle_status, VehicleStatus(0))
    bus.publish(topics.vehicle_attitude, VehicleAttitude(0))
    bus.publish(topics.vehicle_local_position, VehicleLocalPosition(0, x=1.0, y=2.0, z=-3.0))
    bus.publish(topics.vehicle_global_position, VehicleGlobalPosition(0, lat=47.0, lon=8.0, alt=500.0,
                                                                      lat_lon_valid=True))
    bus.publish(topics.home_position, HomePosition(0, lat=47.0, lon=8.0, alt=490.0, valid_hpos=True,
                                                   valid_alt=True))
    bus.publish(topics.actuator_motors, ActuatorMotors(0, control=(0.5,) * 4 + (float("nan"),) * 8))
    bus.publish(topics.sensor_gps, SensorGps(0, latitude_deg=47.0, longitude_deg=8.0, altitude_msl_m=500.0,
                                             fix_type=3, satellites_used=10, eph=0.5, epv=0.8))
    enc, send, flush, spec = ep.streamer.encoder.encode, link.send_payload, link.flush, SPECS[name]
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(reps):
            send(spec, enc(name, 0))
            flush()
        runs.append((time.perf_counter() - t0) / reps * 1e6)
    return statistics.median(runs)


def bench_tick(ticks: int, repeats: int, loaded: bool) -> float:
    bus = Bus()
    params = Parameters(PARAMS)
    links = [MavlinkLink(NullTransport(), "normal", SITL_GCS_OVERRIDES_HZ),
             MavlinkLink(NullTransport(), "onboard")]
    ep = MavlinkEndpoint(bus, params, links)
    runs = []
    now = 0
    bus.publish(topics.vehicle_status, VehicleStatus(0))
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(ticks):
            if loaded:
                bus.publish(topics.vehicle_attitude, VehicleAttitude(now))
                bus.publish(topics.vehicle_local_position, VehicleLocalPosition(now))
                bus.publish(topics.vehicle_global_position, VehicleGlobalPosition(now, lat_lon_valid=True))
                bus.publish(topics.actuator_motors, ActuatorMotors(now))
            ep.receiver.update(now)
            ep.streamer.update(now)
            now += 2500
        runs.append((time.perf_counter() - t0) / ticks * 1e6)
    return statistics.median(runs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--messages", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    rate, got = bench_ingest(args.messages)
    print(f"{'ingest SET_POSITION_TARGET_LOCAL_NED (UDP)':48s} {rate:10.0f} msg/s   "
          f"received {got}/{args.messages} {'lossless' if got == args.messages else 'LOSS'}")
    for name in ("HEARTBEAT", "SYS_STATUS", "ATTITUDE", "ATTITUDE_QUATERNION", "LOCAL_POSITION_NED",
                 "GLOBAL_POSITION_INT", "GPS_RAW_INT", "HOME_POSITION", "SERVO_OUTPUT_RAW", "VFR_HUD"):
        print(f"{'encode ' + name:48s} {bench_encode(name, 5000, args.repeats):10.2f} µs/msg")
    idle = bench_tick(20000, args.repeats, False)
    loaded = bench_tick(4000, args.repeats, True)
    print(f"{'idle tick (rx + tx, SITL 2 links, no data)':48s} {idle:10.2f} µs/tick")
    print(f"{'loaded tick (SITL 2 links, topics every tick)':48s} {loaded:10.2f} µs/tick")


if __name__ == "__main__":
    main()
