"""UDP transports: PX4-SITL-style ``udp://``, ``udpin://`` and ``udpout://``.

All three receive and send on one socket, so a peer that answers to the source address of our
datagrams (MAVSDK ``udpin://``, QGroundControl) reaches us.
"""

from __future__ import annotations

import socket

from drivers.mavlink.base import TransportStats, bind_or_explain, log, split_host_port
from drivers.url import DriverURL

_MAX_DATAGRAMS_PER_READ = 256
_RCVBUF_BYTES = 1 << 20
MAX_DATAGRAM_BYTES = 1472
"""Ethernet MTU 1500 − IP and UDP headers: frames batched into one write stay below this."""


class UdpTransport:
    """A bound UDP socket that answers whoever talked last (PX4 SITL's links).

    Args:
        bind_host, bind_port: local address (port 0 = ephemeral).
        remote: where to send before anyone has talked to us; None = nowhere.
        follow_sender: switch the destination to the source of each received datagram.
    """

    is_serial = False
    baud = None
    max_write = MAX_DATAGRAM_BYTES
    static_fds = True

    def __init__(self, bind_host: str, bind_port: int, remote: tuple[str, int] | None = None,
                 follow_sender: bool = True) -> None:
        self.stats = TransportStats()
        self._remote = remote
        self._follow = follow_sender
        self._error_logged = False
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            # No SO_REUSEADDR: with it a second process could bind the same port and steal
            # half the traffic; a port in use is an error instead.
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, _RCVBUF_BYTES)
            bind_or_explain(sock, bind_host, bind_port, "udp")
            sock.setblocking(False)
        except OSError:
            sock.close()
            raise
        self._sock = sock
        self.local_address: tuple[str, int] = sock.getsockname()
        self.description = f"udp {bind_host}:{self.local_address[1]}" + (
            f" -> {remote[0]}:{remote[1]}" if remote else "")

    @classmethod
    def from_url(cls, url: DriverURL) -> UdpTransport:
        opts = url.take({"remote": str})
        host, port = split_host_port(url.host, url.raw)
        remote = split_host_port(str(opts["remote"]), url.raw, "127.0.0.1") if "remote" in opts else None
        return cls(host, port, remote)

    @property
    def peer(self) -> str | None:
        return None if self._remote is None else f"{self._remote[0]}:{self._remote[1]}"

    def read(self) -> bytes:
        chunks: list[bytes] = []
        recv = self._sock.recvfrom
        for _ in range(_MAX_DATAGRAMS_PER_READ):
            try:
                data, addr = recv(65535)
            except BlockingIOError:
                break
            except OSError as exc:
                self._error(exc)
                break
            chunks.append(data)
            if self._follow:
                self._remote = addr[:2]
        if not chunks:
            return b""
        data = chunks[0] if len(chunks) == 1 else b"".join(chunks)
        self.stats.rx_bytes += len(data)
        return data

    def write(self, data: bytes) -> None:
        if self._remote is None:
            self.stats.tx_dropped += len(data)
            return
        try:
            self._sock.sendto(data, self._remote)
        except OSError as exc:
            self.stats.tx_dropped += len(data)
            self._error(exc)
            return
        self.stats.tx_bytes += len(data)
        self._error_logged = False

    def _error(self, exc: OSError) -> None:
        self.stats.errors += 1
        if not self._error_logged:
            log.warning("%s: %s", self.description, exc)
            self._error_logged = True

    def close(self) -> None:
        self._sock.close()

    def fileno(self) -> int:
        """The socket's descriptor (for select/poll in a real-time runner)."""
        return self._sock.fileno()

    def poll_fds(self) -> tuple[int, ...]:
        """Descriptors whose readability means ``read()`` has something to do."""
        return (self._sock.fileno(),)


class UdpInTransport(UdpTransport):
    """``udpin://host:port``: listen; answer the last sender."""

    def __init__(self, bind_host: str, bind_port: int) -> None:
        super().__init__(bind_host, bind_port, None, True)
        self.description = f"udpin {bind_host}:{self.local_address[1]}"

    @classmethod
    def from_url(cls, url: DriverURL) -> UdpInTransport:
        url.take({})
        host, port = split_host_port(url.host, url.raw)
        return cls(host, port)


class UdpOutTransport(UdpTransport):
    """``udpout://host:port``: send to a fixed address from an ephemeral local port."""

    def __init__(self, host: str, port: int) -> None:
        super().__init__("0.0.0.0", 0, (host, port), False)
        self.description = f"udpout -> {host}:{port}"

    @classmethod
    def from_url(cls, url: DriverURL) -> UdpOutTransport:
        url.take({})
        host, port = split_host_port(url.host, url.raw, "127.0.0.1")
        return cls(host, port)
