"""A stand-in for an rmw_zenoh ROS 2 node, in its own process: a Zenoh peer that connects to
fcu-emu's session and does offboard_control.cpp's sequence with rmw_zenoh keys (XCDR1 payload
+ the 33-byte attachment), reading /fmu/out/vehicle_status and vehicle_local_position.

Usage: ``python -m tests.dds.zenoh_client --connect tcp/127.0.0.1:PORT [--timeout S]``; prints
one JSON object (offboard_armed, max_climb, keys seen, attachment length).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import zenoh

from drivers.dds.zenoh import attachment, topic_key
from fcu.dds.cdr import codec
from fcu.dds.topics import IN_BY_NAME

NAN = float("nan")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--connect", required=True)
    ap.add_argument("--timeout", type=float, default=40.0)
    args = ap.parse_args(argv)
    conf = zenoh.Config()
    conf.insert_json5("mode", json.dumps("peer"))
    conf.insert_json5("connect/endpoints", json.dumps([args.connect]))
    conf.insert_json5("listen/endpoints", "[]")
    conf.insert_json5("scouting/multicast/enabled", "false")
    session = zenoh.open(conf)
    state: dict = {"status": None, "lp": None, "keys": set(), "attachment": 0}
    st_codec, lp_codec = codec("VehicleStatus"), codec("VehicleLocalPosition")

    def on_out(sample) -> None:
        key = str(sample.key_expr)
        state["keys"].add(key.split("/")[3] if key.count("/") >= 3 else key)
        att = sample.attachment
        state["attachment"] = len(att.to_bytes()) if att is not None else 0
        if "/vehicle_status/" in key:
            state["status"] = st_codec.decode(sample.payload.to_bytes())
        elif "/vehicle_local_position/" in key:
            state["lp"] = lp_codec.decode(sample.payload.to_bytes())

    sub = session.declare_subscriber("0/fmu/out/**", on_out)
    pubs = {n: session.declare_publisher(topic_key(0, "", IN_BY_NAME[n]))
            for n in ("offboard_control_mode", "trajectory_setpoint", "vehicle_command")}
    gid = os.urandom(16)
    seq = [0]

    def put(name: str, **fields) -> None:
        c = codec(IN_BY_NAME[name].px4_type)
        v = c.defaults()
        v["timestamp"] = time.time_ns() // 1000
        v.update(fields)
        seq[0] += 1
        pubs[name].put(c.encode(v), attachment=attachment(seq[0], time.time_ns(), gid))

    seen = {"offboard_armed": False, "max_climb": 0.0}
    t_wait = time.monotonic()  # connected once fcu-emu's vehicle_status arrives
    while state["status"] is None and time.monotonic() - t_wait < 15.0:
        time.sleep(0.05)
    time.sleep(0.2)  # and its subscriber has our interest declared
    t0 = time.monotonic()
    n = 0
    while time.monotonic() - t0 < args.timeout:
        if n == 10:
            for cmd, p1, p2 in ((176, 1.0, 6.0), (400, 1.0, 0.0)):
                put("vehicle_command", command=cmd, param1=p1, param2=p2, target_system=1, target_component=1,
                    source_system=1, source_component=1, from_external=True)
        put("offboard_control_mode", position=True)
        put("trajectory_setpoint", position=(0.0, 0.0, -5.0), velocity=(NAN,) * 3, acceleration=(NAN,) * 3,
            jerk=(NAN,) * 3, yaw=-3.14, yawspeed=NAN)
        n += 1
        time.sleep(0.1)
        st, lp = state["status"], state["lp"]
        if st is not None and st["nav_state"] == 14 and st["arming_state"] == 2:
            seen["offboard_armed"] = True
        if lp is not None and math.isfinite(lp["z"]):
            seen["max_climb"] = max(seen["max_climb"], -lp["z"])
        if seen["offboard_armed"] and seen["max_climb"] >= 4.5:
            break
    seen["out_topics"] = sorted(state["keys"])
    seen["attachment_len"] = state["attachment"]
    del sub
    session.close()
    print(json.dumps(seen), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
