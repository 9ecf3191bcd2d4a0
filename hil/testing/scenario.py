"""Whole-vehicle lockstep scenarios spoken over a real MAVLink link (UDP on 127.0.0.1).

:class:`Scenario` is a :class:`hil.testing.lockstep.LockstepVehicle` whose first link is a UDP
socket on 127.0.0.1 with a pymavlink :class:`Client` on its own socket playing the companion
computer (sysid 255, compid 190). Simulated time moves only when the test runs ticks; after
each send the harness waits (select) until the datagram is in the vehicle's socket before
running ticks, so every run is exactly reproducible whatever the machine's speed. fcu-emu's own
scenario tests are written on it (``tests/scenario/harness.py`` re-exports this module).
"""

from __future__ import annotations

import math
import select
import socket
from collections.abc import Callable

from pymavlink.dialects.v20 import common as mavlink2

from fcu.mavlink import open_link
from hil.runner import VehicleConfig
from hil.testing.lockstep import LockstepVehicle

NAN = float("nan")
MASK_POSITION = 3576
MASK_VELOCITY = 3527
FRAME_LOCAL_NED = 1
FRAME_BODY_NED = 8
MAV_CMD_COMPONENT_ARM_DISARM = 400
MAV_CMD_DO_SET_MODE = 176


def join_statustexts(msgs: list) -> list[tuple[int, str]]:
    """(severity, text) per logical STATUSTEXT: a message with id 0 stands alone; chunks with
    the same id are joined in arrival order until a chunk shorter than 50 characters."""
    out: list[tuple[int, str]] = []
    pending: dict[int, tuple[int, list[str]]] = {}
    for m in msgs:
        text = m.text if isinstance(m.text, str) else m.text.decode("utf-8", "replace")
        text = text.split("\x00", 1)[0]
        chunk_id = getattr(m, "id", 0)
        if chunk_id == 0:
            out.append((m.severity, text))
            continue
        severity, parts = pending.setdefault(chunk_id, (m.severity, []))
        parts.append(text)
        if len(text) < 50:
            out.append((severity, "".join(parts)))
            del pending[chunk_id]
    return out


class Client:
    """A pymavlink companion computer (sysid 255, compid 190) on a UDP socket; ``dialect`` a
    generated pymavlink dialect module instead of ``common``."""

    def __init__(self, target: tuple[str, int], sysid: int = 255, compid: int = 190, dialect=None) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.setblocking(False)
        self.target = target
        self.mav = (dialect or mavlink2).MAVLink(None, srcSystem=sysid, srcComponent=compid)
        self.mav.robust_parsing = True
        self.inbox: list = []
        self._by_type: dict[str, list] = {}

    def send(self, msg) -> None:
        self.sock.sendto(msg.pack(self.mav), self.target)
        self.mav.seq = (self.mav.seq + 1) & 0xFF

    def send_bytes(self, data: bytes) -> None:
        self.sock.sendto(data, self.target)

    def poll(self) -> list:
        out = []
        while True:
            try:
                data = self.sock.recv(65535)
            except BlockingIOError:
                break
            out.extend(m for m in (self.mav.parse_buffer(data) or []) if m.get_type() != "BAD_DATA")
        self.inbox.extend(out)
        for m in out:
            self._by_type.setdefault(m.get_type(), []).append(m)
        return out

    def of_type(self, mtype: str) -> list:
        """Every message of ``mtype`` received so far, oldest first (indexed by type: cheap
        enough for an ``until`` predicate evaluated every tick of a long flight)."""
        self.poll()
        return list(self._by_type.get(mtype, ()))

    def close(self) -> None:
        self.sock.close()


class Scenario(LockstepVehicle):
    """A lockstep vehicle with one MAVLink link (``profile`` streams, UDP) and a client on it.

    Args:
        config: what to build (:class:`hil.runner.VehicleConfig`).
        profile: the link's stream profile.
        rc_inputs, outputs, extra_modules, model: as :class:`hil.testing.lockstep.LockstepVehicle`.
        dialect: the client's pymavlink dialect module (default ``common``).
    """

    def __init__(self, config: VehicleConfig | None = None, profile: str = "onboard",
                 rc_inputs=(), *, outputs=(), extra_modules=(), model=None, dialect=None) -> None:
        self.link = open_link("udp://127.0.0.1:0", profile)
        super().__init__(config, links=[self.link], rc_inputs=rc_inputs, outputs=outputs,
                         extra_modules=extra_modules, model=model)
        self.client = Client(self.link.transport.local_address, dialect=dialect)
        self.on_close(self.client.close)
        self.heartbeat_period_s: float | None = None
        """Set (e.g. 1.0) to have ``run`` send the client's GCS HEARTBEAT periodically, as a
        real client does; None (default) = only the one at start."""
        self._next_heartbeat_s = 0.0
        self.send(self.client.mav.heartbeat_encode(6, 8, 0, 0, 0, 4))
        self.run(0.1)

    # --- time -----------------------------------------------------------------------------
    @property
    def t(self) -> float:
        return self.vehicle.now_us / 1e6

    def run(self, seconds: float, until: Callable[[], bool] | None = None) -> bool:
        """Run ``seconds`` of simulated time (or until ``until()``), reading what the vehicle
        sends every 0.1 s so the client's socket buffer never overflows."""
        return self.advance(seconds, until)

    def _run_ticks(self, seconds: float, until: Callable[[], bool] | None) -> bool:
        if self.heartbeat_period_s is not None and self.t + 1e-9 >= self._next_heartbeat_s:
            self._next_heartbeat_s = self.t + self.heartbeat_period_s
            self.send(self.client.mav.heartbeat_encode(6, 8, 0, 0, 0, 4))
        hit = self.vehicle.run_for(seconds, until)
        self.client.poll()
        return hit

    def _delivered(self) -> None:
        select.select([self.link.transport], [], [], 1.0)

    def send(self, msg) -> None:
        self.client.send(msg)
        self._delivered()

    def send_bytes(self, data: bytes) -> None:
        self.client.send_bytes(data)
        self._delivered()

    def stream(self, make_msg: Callable[[], object] | None, seconds: float, rate_hz: float = 20.0,
               until: Callable[[], bool] | None = None) -> bool:
        """For ``seconds``, send ``make_msg()`` at ``rate_hz`` (None = send nothing) and run."""
        n = max(1, round(seconds * rate_hz))
        for _ in range(n):
            if make_msg is not None:
                self.send(make_msg())
            if self.run(1.0 / rate_hz, until):
                return True
        return False

    # --- messages -------------------------------------------------------------------------
    def position_sp(self, x: float, y: float, z: float, yaw: float = NAN, mask: int = MASK_POSITION,
                    frame: int = FRAME_LOCAL_NED, v=(0.0, 0.0, 0.0), a=(0.0, 0.0, 0.0)):
        return self.client.mav.set_position_target_local_ned_encode(
            0, 1, 1, frame, mask, x, y, z, *v, *a, 0.0 if math.isnan(yaw) else yaw, 0.0)

    def velocity_sp(self, vx: float, vy: float, vz: float, frame: int = FRAME_LOCAL_NED, yaw: float = 0.0):
        mask = MASK_VELOCITY if frame == FRAME_LOCAL_NED else MASK_VELOCITY
        return self.client.mav.set_position_target_local_ned_encode(
            0, 1, 1, frame, mask, 0, 0, 0, vx, vy, vz, 0, 0, 0, yaw, 0.0)

    def command(self, command: int, *params: float) -> list:
        """Send COMMAND_LONG (unused params NaN, as MAVSDK does); return the ACKs that came back."""
        p = list(params) + [NAN] * (7 - len(params))
        before = len(self.client.of_type("COMMAND_ACK"))
        self.send(self.client.mav.command_long_encode(1, 1, command, 0, *p))
        self.run(0.05)
        return [a for a in self.client.of_type("COMMAND_ACK")[before:] if a.command == command]

    def arm(self) -> list:
        return self.command(MAV_CMD_COMPONENT_ARM_DISARM, 1.0)

    def set_mode(self, main: int, sub: int = 0) -> list:
        return self.command(MAV_CMD_DO_SET_MODE, 1.0, float(main), float(sub))

    def texts(self) -> list[str]:
        return [m.text for m in self.client.of_type("STATUSTEXT")]

    def statustexts(self) -> list[tuple[int, str]]:
        """(severity, text) of every STATUSTEXT so far, chunked long texts (id ≠ 0, 50-char
        chunks by chunk_seq) joined again as a GCS does."""
        return join_statustexts(self.client.of_type("STATUSTEXT"))

    def heartbeats(self) -> list:
        return self.client.of_type("HEARTBEAT")

    # --- state ----------------------------------------------------------------------------
    @property
    def pos(self):
        return self.vehicle.local_position
