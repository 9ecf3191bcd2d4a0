"""A pymavlink "simulator" speaking PX4's simulator protocol over real TCP/UDP loopback sockets.

It plays Gazebo classic's role (``mavlink_interface.cpp``): it waits for the autopilot's
HEARTBEAT, then, step by step, sends HIL_SENSOR (and whatever else the step adds) and, in
lockstep, waits for the HIL_ACTUATOR_CONTROLS answer before the next step. It runs a *script*
in its own thread, so the emulator can block in its lockstep clock in the test's thread.

Roles: ``FakeSimulator.listen()`` (TCP server; the emulator uses ``tcp://127.0.0.1:PORT``),
``FakeSimulator.connect(port)`` (TCP client to the emulator's ``tcpin://``), and
``FakeSimulator.udp(port)`` (datagrams to the emulator's ``udp://``).
"""

from __future__ import annotations

import math
import select
import socket
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from pymavlink.dialects.v20 import common as mavlink2

G = 9.80665
HOME = (47.397742, 8.545594, 488.0)


@dataclass
class Reply:
    """One HIL_ACTUATOR_CONTROLS as received, with the step it answered."""

    step: int
    time_usec: int
    controls: tuple[float, ...]
    mode: int
    flags: int


@dataclass
class Record:
    heartbeats: list = field(default_factory=list)
    commands: list = field(default_factory=list)
    replies: list[Reply] = field(default_factory=list)
    others: list = field(default_factory=list)


class FakeSimulator:
    """See the module docstring. ``script(sim)`` runs in a thread after :meth:`start`."""

    def __init__(self, sock: socket.socket | None, kind: str, target: tuple[str, int] | None = None,
                 dt_us: int = 4000) -> None:
        self.kind = kind
        self._srv = sock if kind == "listen" else None
        self.sock: socket.socket | None = sock if kind == "udp" else None
        self.target = target
        self.port = sock.getsockname()[1] if sock is not None else 0
        self.mav = mavlink2.MAVLink(None, srcSystem=1, srcComponent=51)
        self.mav.robust_parsing = True
        self.rec = Record()
        self.dt_us = dt_us
        self.t_us = 0
        self.step_no = 0
        self.error: BaseException | None = None
        self.done = threading.Event()
        self._thread: threading.Thread | None = None
        self._rx = bytearray()

    # -- construction ----------------------------------------------------------------------
    @classmethod
    def listen(cls, **kw) -> FakeSimulator:
        srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        srv.bind(("127.0.0.1", 0))
        srv.listen(1)
        return cls(srv, "listen", **kw)

    @classmethod
    def connect(cls, port: int, **kw) -> FakeSimulator:
        return cls(None, "connect", ("127.0.0.1", port), **kw)

    @classmethod
    def udp(cls, port: int, **kw) -> FakeSimulator:
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        return cls(s, "udp", ("127.0.0.1", port), **kw)

    # -- connection ------------------------------------------------------------------------
    def open(self, timeout: float = 10.0) -> None:
        """Accept / connect (TCP); for UDP nothing (the first datagram opens the link)."""
        if self.kind == "listen":
            assert self._srv is not None
            self._srv.settimeout(timeout)
            conn, _ = self._srv.accept()
            self.sock = conn
        elif self.kind == "connect":
            end = time.monotonic() + timeout
            while True:
                try:
                    self.sock = socket.create_connection(self.target, timeout=1.0)
                    break
                except OSError:
                    if time.monotonic() > end:
                        raise
                    time.sleep(0.02)
        if self.kind != "udp":
            self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.mav = mavlink2.MAVLink(None, srcSystem=1, srcComponent=51)
        self.mav.robust_parsing = True
        self._rx.clear()

    def disconnect(self) -> None:
        if self.sock is not None and self.kind != "udp":
            self.sock.close()
            self.sock = None

    def close(self) -> None:
        self.disconnect()
        if self.kind == "udp" and self.sock is not None:
            self.sock.close()
        if self._srv is not None:
            self._srv.close()

    def send_bytes(self, data: bytes) -> None:
        if self.kind == "udp":
            self.sock.sendto(data, self.target)
        else:
            self.sock.sendall(data)

    def send(self, *msgs) -> None:
        self.send_bytes(b"".join(m.pack(self.mav) for m in msgs))

    def _read(self, timeout: float) -> list:
        r, _, _ = select.select([self.sock], [], [], max(0.0, timeout))
        if not r:
            return []
        data = self.sock.recv(65536) if self.kind != "udp" else self.sock.recvfrom(65536)[0]
        if not data:
            raise ConnectionError("emulator closed the connection")
        out = [m for m in (self.mav.parse_buffer(data) or []) if m.get_type() != "BAD_DATA"]
        for m in out:
            kind = m.get_type()
            if kind == "HEARTBEAT":
                self.rec.heartbeats.append(m)
            elif kind == "COMMAND_LONG":
                self.rec.commands.append(m)
            elif kind == "HIL_ACTUATOR_CONTROLS":
                self.rec.replies.append(Reply(self.step_no, m.time_usec, tuple(m.controls), m.mode, m.flags))
            else:
                self.rec.others.append(m)
        return out

    def wait_heartbeat(self, timeout: float = 10.0) -> None:
        end = time.monotonic() + timeout
        n = len(self.rec.heartbeats)
        while len(self.rec.heartbeats) == n:
            if time.monotonic() > end:
                raise TimeoutError("no HEARTBEAT from the emulator")
            self._read(end - time.monotonic())

    def wait_replies(self, count: int, timeout: float = 10.0) -> None:
        end = time.monotonic() + timeout
        while len(self.rec.replies) < count:
            if time.monotonic() > end:
                raise TimeoutError(f"{len(self.rec.replies)} replies, waited for {count}")
            self._read(end - time.monotonic())

    # -- messages --------------------------------------------------------------------------
    def hil_sensor(self, t_us: int, accel=(0.0, 0.0, -G), gyro=(0.0, 0.0, 0.0),
                   mag=(0.21, 0.0, 0.42), abs_pressure=954.6, diff_pressure=0.0,
                   pressure_alt=488.0, temperature=20.0, fields=0b1111111111111, sensor_id=0):
        return self.mav.hil_sensor_encode(t_us, *accel, *gyro, *mag, abs_pressure, diff_pressure,
                                          pressure_alt, temperature, fields, sensor_id)

    def hil_gps(self, t_us: int, north_m=0.0, east_m=0.0, up_m=0.0, v_ned=(0.0, 0.0, 0.0), fix=3,
                eph=30, epv=40, cog=65535, sats=10, gps_id=0):
        lat = HOME[0] + math.degrees(north_m / 6371000.0)
        lon = HOME[1] + math.degrees(east_m / (6371000.0 * math.cos(math.radians(HOME[0]))))
        vn, ve, vd = (round(v * 100) for v in v_ned)
        vel = round(math.hypot(v_ned[0], v_ned[1]) * 100)
        return self.mav.hil_gps_encode(t_us, fix, round(lat * 1e7), round(lon * 1e7),
                                       round((HOME[2] + up_m) * 1000), eph, epv, vel, vn, ve, vd, cog,
                                       sats, gps_id, 0)

    def hil_state(self, t_us: int, q=(1.0, 0.0, 0.0, 0.0), rates=(0.0, 0.0, 0.0), north_m=0.0,
                  east_m=0.0, up_m=0.0, v_ned=(0.0, 0.0, 0.0)):
        lat = HOME[0] + math.degrees(north_m / 6371000.0)
        lon = HOME[1] + math.degrees(east_m / (6371000.0 * math.cos(math.radians(HOME[0]))))
        vx, vy, vz = (round(v * 100) for v in v_ned)
        return self.mav.hil_state_quaternion_encode(t_us, q, *rates, round(lat * 1e7), round(lon * 1e7),
                                                    round((HOME[2] + up_m) * 1000), vx, vy, vz, 0, 0,
                                                    0, 0, -1000)

    def step(self, *extra, sensor=None, wait_reply: bool = True, timeout: float = 10.0) -> Reply | None:
        """Advance the simulator's time by ``dt_us``, send ``extra`` then a HIL_SENSOR (default
        at rest), and in lockstep wait for the reply to it."""
        self.t_us += self.dt_us
        self.step_no += 1
        before = len(self.rec.replies)
        self.send(*extra, sensor if sensor is not None else self.hil_sensor(self.t_us))
        if not wait_reply:
            return None
        self.wait_replies(before + 1, timeout)
        return self.rec.replies[-1]

    # -- running ---------------------------------------------------------------------------
    def start(self, script: Callable[[FakeSimulator], None]) -> FakeSimulator:
        def run() -> None:
            try:
                script(self)
            except BaseException as exc:  # noqa: BLE001 - reported by join()
                self.error = exc
            finally:
                self.done.set()

        self._thread = threading.Thread(target=run, name="fake-simulator", daemon=True)
        self._thread.start()
        return self

    def join(self, timeout: float = 30.0) -> None:
        assert self._thread is not None
        self._thread.join(timeout)
        if self._thread.is_alive():
            raise TimeoutError("simulator script did not finish")
        if self.error is not None:
            raise self.error
