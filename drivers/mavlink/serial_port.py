"""``serial:///dev/ttyX?baud=921600``: a pyserial port, non-blocking, reopened when it vanishes."""

from __future__ import annotations

import time

import serial  # pyserial; a missing install becomes MissingDependency via the registry

from drivers.mavlink.base import TransportStats, log
from drivers.url import BadDriverOption, DriverURL

REOPEN_INTERVAL_S = 1.0


class SerialTransport:
    """A serial port in raw 8N1, no flow control unless ``flow_control``.

    The port may be missing at start or vanish later (USB unplugged): the error is logged and
    counted, reads return b"", writes are dropped, and the port is reopened every
    REOPEN_INTERVAL_S of wall time (a driver, not fcu/: it may look at the clock).
    """

    is_serial = True
    max_write = None

    def __init__(self, path: str, baud: int = 921600, flow_control: bool = False) -> None:
        if not path:
            raise BadDriverOption("serial transport needs a device path (serial:///dev/ttyX)")
        if baud <= 0:
            raise BadDriverOption(f"serial {path}: baud must be > 0, not {baud}")
        self.path = path
        self.baud = baud
        self.flow_control = flow_control
        self.stats = TransportStats()
        self.description = f"serial {path} @{baud}"
        self._port: serial.Serial | None = None
        self._next_open_s = 0.0
        self._open()

    @classmethod
    def from_url(cls, url: DriverURL) -> SerialTransport:
        opts = url.take({"baud": int, "flow_control": int})
        return cls(url.path, int(opts.get("baud", 921600)), bool(opts.get("flow_control", 0)))

    @property
    def peer(self) -> str | None:
        return self.path if self._port is not None else None

    @property
    def is_open(self) -> bool:
        return self._port is not None

    def _open(self) -> None:
        self._next_open_s = time.monotonic() + REOPEN_INTERVAL_S
        try:
            self._port = serial.Serial(self.path, self.baud, timeout=0, write_timeout=0,
                                       rtscts=self.flow_control)
        except (serial.SerialException, OSError, ValueError) as exc:
            if self.stats.errors == 0 or self.stats.reopens:
                log.warning("%s: cannot open: %s (retrying every %.0f s)", self.description, exc,
                            REOPEN_INTERVAL_S)
            self.stats.errors += 1
            self._port = None
            return
        self.stats.reopens += 1

    def _lost(self, exc: BaseException) -> None:
        log.warning("%s: %s; will reopen", self.description, exc)
        self.stats.errors += 1
        try:
            if self._port is not None:
                self._port.close()
        except (serial.SerialException, OSError):
            pass
        self._port = None
        self._next_open_s = time.monotonic() + REOPEN_INTERVAL_S

    def read(self) -> bytes:
        port = self._port
        if port is None:
            if time.monotonic() >= self._next_open_s:
                self._open()
            return b""
        try:
            n = port.in_waiting
            data = port.read(n) if n else b""
        except (serial.SerialException, OSError, TypeError) as exc:
            self._lost(exc)
            return b""
        self.stats.rx_bytes += len(data)
        return data

    def write(self, data: bytes) -> None:
        port = self._port
        if port is None:
            self.stats.tx_dropped += len(data)
            return
        try:
            n = port.write(data)
        except serial.SerialTimeoutException:
            self.stats.tx_dropped += len(data)
            return
        except (serial.SerialException, OSError) as exc:
            self.stats.tx_dropped += len(data)
            self._lost(exc)
            return
        n = len(data) if n is None else n
        self.stats.tx_bytes += n
        self.stats.tx_dropped += len(data) - n

    def close(self) -> None:
        if self._port is not None:
            try:
                self._port.close()
            except (serial.SerialException, OSError):
                pass
        self._port = None
        self._next_open_s = float("inf")

    def fileno(self) -> int:
        """The port's descriptor, −1 while it is closed."""
        return self._port.fileno() if self._port is not None else -1

    def poll_fds(self) -> tuple[int, ...]:
        """() while the port is closed: ``read()`` must then run every tick (reopening)."""
        return (self._port.fileno(),) if self._port is not None else ()
