"""The transport interface shared by every MAVLink byte transport."""

from __future__ import annotations

import errno
import logging
import socket
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from drivers.url import BadDriverOption

log = logging.getLogger("drivers.mavlink")


@dataclass(slots=True)
class TransportStats:
    """Counters of one transport.

    Attributes:
        rx_bytes, tx_bytes: bytes moved.
        tx_dropped: bytes not sent (no peer yet, buffer full, port gone).
        errors: I/O errors caught (each logged once per burst).
        reopens: successful reopen attempts (serial) / accepted clients (TCP).
    """

    rx_bytes: int = 0
    tx_bytes: int = 0
    tx_dropped: int = 0
    errors: int = 0
    reopens: int = 0


@runtime_checkable
class Transport(Protocol):
    """A non-blocking byte pipe.

    Attributes:
        description: human-readable, e.g. ``"udp :18570 -> 127.0.0.1:14550"``.
        is_serial: a low-bandwidth serial link (parameter transfers are paced slower).
        stats: counters.
    """

    description: str
    is_serial: bool
    stats: TransportStats

    @property
    def peer(self) -> str | None:
        """Who we currently send to (``"host:port"``, a device path), None if nobody."""
        ...

    def read(self) -> bytes:
        """Everything received since the last call (possibly several datagrams), or b""."""
        ...

    def write(self, data: bytes) -> None:
        """Send ``data`` (or drop and count it). Never blocks, never raises for I/O errors."""
        ...

    def close(self) -> None:
        ...

    def fileno(self) -> int:
        """A descriptor to wait on with select (−1 if none right now)."""
        ...

    # Optional, used when present:
    #   baud: int | None — a serial line's speed (the link budgets its bytes to it).
    #   max_write: int | None — the largest write (UDP: one datagram); None = any size.
    #   poll_fds() -> tuple[int, ...] — descriptors whose readability means read() has work;
    #     () = call read() on every poll. Without it read() is called every poll.
    #   static_fds: bool — poll_fds() never changes (asked once).


def bind_or_explain(sock: socket.socket, host: str, port: int, proto: str) -> None:
    """``sock.bind((host, port))``; an address already in use raises OSError(EADDRINUSE) whose
    text names the protocol and port (``udp port 14580 in use``)."""
    try:
        sock.bind((host, port))
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE:
            raise OSError(errno.EADDRINUSE, f"{proto} port {port} in use") from None
        raise


def split_host_port(text: str, what: str, default_host: str = "0.0.0.0") -> tuple[str, int]:
    """``"host:port"`` / ``":port"`` -> (host, port); BadDriverOption if malformed."""
    host, sep, port = text.rpartition(":")
    if not sep:
        raise BadDriverOption(f"{what}: {text!r} is not host:port")
    host = host.strip("[]") or default_host
    try:
        port_n = int(port)
    except ValueError:
        raise BadDriverOption(f"{what}: port {port!r} is not a number") from None
    if not 0 <= port_n <= 65535:
        raise BadDriverOption(f"{what}: port {port_n} out of range")
    return host, port_n
