"""MAVLink byte transports, chosen by URL.

Every transport moves raw bytes; framing and parsing belong to :mod:`fcu.mavlink`. The common
interface (:class:`Transport`) is non-blocking: ``read()`` returns what has arrived (``b""`` if
nothing), ``write()`` sends or drops, neither ever raises for I/O trouble — errors are logged,
counted in ``stats`` and the link keeps going (a vanished serial port is reopened periodically).

URLs (see :data:`TRANSPORTS`):

* ``udp://[bind_host]:bind_port?remote=host:port`` — PX4-SITL-style link: bound to a local port,
  sends to ``remote`` until someone talks to it, then answers whoever talked last
  (PX4 SITL: GCS link ``udp://:18570?remote=127.0.0.1:14550``,
  offboard link ``udp://:14580?remote=127.0.0.1:14540``).
* ``udpin://host:port`` — listen; answer the last sender (nothing is sent before that).
* ``udpout://host:port`` — send to host:port from an ephemeral port; receive on the same socket.
* ``tcp://host:port`` / ``tcpin://host:port`` — TCP server; one client at a time (a new one
  replaces the old).
* ``serial:///dev/ttyX?baud=921600`` — pyserial, non-blocking, reopened while it is missing.
* ``pty://`` — a pseudo-terminal pair (``os.openpty``); the transport is the master end, its
  ``peer`` is the slave path another program (or pyserial) opens.
"""

from __future__ import annotations

from drivers.mavlink.base import Transport, TransportStats
from drivers.url import DriverURL, load_driver_class

TRANSPORTS: dict[str, str] = {
    "udp": "drivers.mavlink.udp:UdpTransport",
    "udpin": "drivers.mavlink.udp:UdpInTransport",
    "udpout": "drivers.mavlink.udp:UdpOutTransport",
    "tcp": "drivers.mavlink.tcp:TcpServerTransport",
    "tcpin": "drivers.mavlink.tcp:TcpServerTransport",
    "serial": "drivers.mavlink.serial_port:SerialTransport",
    "pty": "drivers.mavlink.pty:PtyTransport",
}
"""scheme -> "module:Class"; nothing outside this table is ever imported."""


def open_transport(url: str) -> Transport:
    """Open the transport a URL names.

    Raises:
        drivers.url.UnknownScheme: the scheme is not in :data:`TRANSPORTS`.
        drivers.url.MissingDependency: the driver's dependency (pyserial) failed to import.
        drivers.url.BadDriverOption: an unknown option or a bad value/address.
        OSError: the socket could not be bound (port in use).
    """
    parsed = DriverURL.parse(url)
    cls = load_driver_class("MAVLink transport", TRANSPORTS, parsed.scheme)
    return cls.from_url(parsed)


__all__ = ["TRANSPORTS", "Transport", "TransportStats", "open_transport"]
