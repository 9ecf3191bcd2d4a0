"""A second process acting as 4 DroneCAN ESCs (esc_index 0..3, node IDs 20..23) on a python-can
bus: it decodes our RawCommand with the ``dronecan`` library (through our PyCanDriver adapter and
a dronecan Node) and answers each ESC's esc.Status at up to 50 Hz.

Usage: python fake_escs.py INTERFACE CHANNEL SECONDS
Prints ``RAW <json list>`` whenever the decoded command changes, ``READY`` once open.
"""

from __future__ import annotations

import json
import sys
import time

import can
import dronecan
from dronecan.transport import Transfer

from drivers.can.adapter import PyCanDriver


def main() -> int:
    interface, channel, seconds = sys.argv[1], sys.argv[2], float(sys.argv[3])
    extra = {"sleep_after_open": 0.0} if interface == "slcan" else {}
    bus = can.Bus(channel=channel, interface=interface, bitrate=1_000_000, **extra)
    drv = PyCanDriver(bus)
    node = dronecan.node.Node(drv, node_id=20)
    seen: dict = {"n": 0}
    last_reply = [0.0] * 4

    def on_raw(event) -> None:
        cmd = list(event.message.cmd)
        if cmd != seen.get("last"):
            print("RAW", json.dumps(cmd), flush=True)
            seen["last"] = cmd
        seen["n"] += 1
        now = time.monotonic()
        for i in range(min(4, len(cmd))):
            if now - last_reply[i] < 0.02:
                continue
            last_reply[i] = now
            st = dronecan.uavcan.equipment.esc.Status(
                error_count=i, voltage=16.0 - 0.5 * i, current=1.0 + i, temperature=300.0 + i,
                rpm=2 * cmd[i], power_rating_pct=min(127, cmd[i] * 100 // 8191), esc_index=i)
            t = Transfer(payload=st, source_node_id=20 + i, transfer_id=seen["n"] & 0x1F,
                         transfer_priority=16)
            for f in t.to_frames():
                drv.send(f.message_id, f.bytes, extended=True)

    node.add_handler(dronecan.uavcan.equipment.esc.RawCommand, on_raw)
    print("READY", flush=True)
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        try:
            node.spin(0.005)
        except dronecan.transport.TransferError:
            pass
    print("DONE", seen["n"], flush=True)
    node.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
