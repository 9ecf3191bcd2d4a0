"""Byte connections to an external simulator, chosen by URL, with PX4's roles.

PX4's ``simulator_mavlink`` (``src/modules/simulation/simulator_mavlink/SimulatorMavlink.cpp``,
``run()``) is the TCP *client*: the simulator (Gazebo classic's mavlink_interface, jMAVSim,
RotorPy's ``PX4Multirotor`` with ``tcpin:localhost:4560``, AirSim) listens on 4560 + instance and
PX4 connects, retrying until it is accepted. In UDP mode PX4 binds the port, waits for the first
datagram and answers its sender. The URLs:

``tcp://HOST:PORT``
    connect to a simulator that listens (PX4's default role); a refused or dropped connection is
    retried every :data:`RECONNECT_PERIOD_S`.
``tcpin://BIND:PORT``
    listen for one simulator that connects (reverse role, for simulators that are clients); a new
    connection replaces the old one.
``udp://BIND:PORT``
    bind and answer whoever sent the last datagram (PX4's ``-u PORT``).

Every connection is non-blocking; :meth:`SimulatorConnection.wait` blocks (select) until bytes
can be read or the timeout passes. No method raises for network trouble: the connection drops,
counts it and reconnects.
"""

from __future__ import annotations

import errno
import logging
import select
import socket
import time
from typing import Protocol

from drivers.mavlink.base import split_host_port

log = logging.getLogger("hil.bridge")

RECONNECT_PERIOD_S = 0.1
"""How often a ``tcp://`` connection is retried while the simulator does not accept (PX4: 500 µs)."""
_MAX_BACKLOG = 1 << 20


class SimulatorConnection(Protocol):
    """A byte pipe to one simulator.

    Attributes:
        description: e.g. ``"tcp -> 127.0.0.1:4560"``.
        generation: increases by one each time a new simulator connects (0 = never connected).
    """

    description: str
    generation: int

    @property
    def connected(self) -> bool:
        """A simulator is connected (TCP) or has sent something (UDP)."""
        ...

    def read(self) -> bytes:
        """What arrived since the last call (b"" if nothing); connects/accepts as needed."""
        ...

    def write(self, data: bytes) -> bool:
        """Send ``data``; False if there is no simulator to send to (dropped)."""
        ...

    def wait(self, timeout_s: float) -> None:
        """Block until :meth:`read` may return bytes, or ``timeout_s`` (wall) has passed."""
        ...

    def close(self) -> None:
        ...


class _StreamConnection:
    """Shared TCP reading/writing over a connected non-blocking socket."""

    def __init__(self) -> None:
        self._sock: socket.socket | None = None
        self._backlog = bytearray()
        self.generation = 0
        self.disconnects = 0

    @property
    def connected(self) -> bool:
        return self._sock is not None

    def _attach(self, sock: socket.socket) -> None:
        sock.setblocking(False)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._sock = sock
        self._backlog.clear()
        self.generation += 1

    def _drop(self, why: str) -> None:
        if self._sock is not None:
            if why:
                log.warning("%s: %s", self.description, why)
            self._sock.close()
            self.disconnects += 1
        self._sock = None
        self._backlog.clear()

    def _recv_all(self) -> bytes:
        sock = self._sock
        if sock is None:
            return b""
        chunks: list[bytes] = []
        while True:
            try:
                data = sock.recv(65536)
            except (BlockingIOError, InterruptedError):
                break
            except OSError as exc:
                self._drop(f"receive failed: {exc}")
                break
            if not data:
                self._drop("simulator closed the connection")
                break
            chunks.append(data)
        self._flush()
        return b"".join(chunks)

    def _flush(self) -> None:
        if self._sock is None or not self._backlog:
            return
        try:
            n = self._sock.send(self._backlog)
        except (BlockingIOError, InterruptedError):
            return
        except OSError as exc:
            self._drop(f"send failed: {exc}")
            return
        del self._backlog[:n]

    def write(self, data: bytes) -> bool:
        if self._sock is None or len(self._backlog) + len(data) > _MAX_BACKLOG:
            return False
        self._backlog += data
        self._flush()
        return True

    description = "tcp"


class TcpClientConnection(_StreamConnection):
    """``tcp://HOST:PORT``: PX4's role; connects and reconnects to a listening simulator."""

    def __init__(self, host: str, port: int) -> None:
        super().__init__()
        self.address = (host, port)
        self.description = f"tcp -> {host}:{port}"
        self._pending: socket.socket | None = None
        self._next_try = 0.0

    def _try_connect(self) -> None:
        now = time.monotonic()
        if self._pending is None:
            if now < self._next_try:
                return
            self._next_try = now + RECONNECT_PERIOD_S
            sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            sock.setblocking(False)
            err = sock.connect_ex(self.address)
            if err not in (0, errno.EINPROGRESS, errno.EWOULDBLOCK, errno.EALREADY):
                sock.close()
                return
            self._pending = sock
        sock = self._pending
        _, writable, _ = select.select([], [sock], [], 0)
        if not writable:
            if now > self._next_try + 1.0:  # stuck half-open: start over
                sock.close()
                self._pending = None
            return
        self._pending = None
        err = sock.getsockopt(socket.SOL_SOCKET, socket.SO_ERROR)
        if err:
            sock.close()
            return
        self._attach(sock)
        log.info("%s: connected", self.description)

    def read(self) -> bytes:
        if self._sock is None:
            self._try_connect()
        return self._recv_all()

    def wait(self, timeout_s: float) -> None:
        if self._sock is not None:
            fds = [self._sock] if not self._backlog else []
            if fds:
                select.select(fds, [], [], max(0.0, timeout_s))
            return
        end = time.monotonic() + max(0.0, timeout_s)
        while self._sock is None:
            self._try_connect()
            left = end - time.monotonic()
            if self._sock is not None or left <= 0:
                break
            if self._pending is not None:
                select.select([], [self._pending], [], min(left, RECONNECT_PERIOD_S))
            else:
                time.sleep(min(left, max(0.0, self._next_try - time.monotonic()), RECONNECT_PERIOD_S))
        if self._sock is not None:
            left = end - time.monotonic()
            if left > 0:
                select.select([self._sock], [], [], left)

    def close(self) -> None:
        self._drop("")
        if self._pending is not None:
            self._pending.close()
            self._pending = None


class TcpServerConnection(_StreamConnection):
    """``tcpin://BIND:PORT``: listens; the newest simulator to connect replaces the previous one."""

    def __init__(self, host: str, port: int) -> None:
        super().__init__()
        srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        try:
            srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            srv.bind((host, port))
            srv.listen(1)
            srv.setblocking(False)
        except OSError:
            srv.close()
            raise
        self._srv = srv
        self.local_address: tuple[str, int] = srv.getsockname()[:2]
        self.description = f"tcpin {host}:{self.local_address[1]}"

    def _accept(self) -> None:
        try:
            conn, addr = self._srv.accept()
        except (BlockingIOError, InterruptedError):
            return
        except OSError as exc:
            log.warning("%s: accept: %s", self.description, exc)
            return
        if self._sock is not None:
            self._drop("replaced by a new simulator connection")
        self._attach(conn)
        log.info("%s: simulator %s:%d connected", self.description, addr[0], addr[1])

    def read(self) -> bytes:
        self._accept()
        return self._recv_all()

    def wait(self, timeout_s: float) -> None:
        fds: list[socket.socket] = [self._srv]
        if self._sock is not None and not self._backlog:
            fds.append(self._sock)
        elif self._sock is not None:
            return
        select.select(fds, [], [], max(0.0, timeout_s))

    def close(self) -> None:
        self._drop("")
        self._srv.close()


class UdpConnection:
    """``udp://BIND:PORT``: PX4's ``-u``; bound, answers the sender of the last datagram."""

    def __init__(self, host: str, port: int) -> None:
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:  # no SO_REUSEADDR: on Linux it would let two UDP sockets share the port
            sock.bind((host, port))
            sock.setblocking(False)
        except OSError:
            sock.close()
            raise
        self._sock = sock
        self.local_address: tuple[str, int] = sock.getsockname()[:2]
        self.description = f"udp {host}:{self.local_address[1]}"
        self._peer: tuple[str, int] | None = None
        self.generation = 0
        self.disconnects = 0

    @property
    def connected(self) -> bool:
        return self._peer is not None

    def read(self) -> bytes:
        chunks: list[bytes] = []
        for _ in range(256):
            try:
                data, addr = self._sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                break
            except OSError as exc:
                log.warning("%s: %s", self.description, exc)
                break
            if addr[:2] != self._peer:
                self._peer = addr[:2]
                self.generation += 1
            chunks.append(data)
        return b"".join(chunks)

    def write(self, data: bytes) -> bool:
        if self._peer is None:
            return False
        try:
            self._sock.sendto(data, self._peer)
        except OSError:
            return False
        return True

    def wait(self, timeout_s: float) -> None:
        select.select([self._sock], [], [], max(0.0, timeout_s))

    def close(self) -> None:
        self._sock.close()


def open_connection(scheme: str, host_port: str, raw: str) -> SimulatorConnection:
    """The connection for ``scheme`` (``tcp``, ``tcpin``, ``udp``) and ``host:port``.

    Raises drivers.url.BadDriverOption for a malformed address, OSError if a port cannot be bound.
    """
    if scheme == "tcp":
        host, port = split_host_port(host_port, raw, "127.0.0.1")
        return TcpClientConnection(host, port)
    if scheme == "tcpin":
        host, port = split_host_port(host_port, raw)
        return TcpServerConnection(host, port)
    if scheme == "udp":
        host, port = split_host_port(host_port, raw)
        return UdpConnection(host, port)
    raise ValueError(f"no simulator connection for scheme {scheme!r}")
