"""``pty://``: a pseudo-terminal pair (``os.openpty``) — the virtual twin of a serial link.

The transport is the master end; ``peer``/``slave_path`` is a real tty path that pyserial,
pymavlink's ``mavutil`` or another program can open as if it were a serial port.
``pty://?baud=57600`` gives it a baud rate: the MAVLink link then budgets its bytes as on a real
UART of that speed (a pty itself moves bytes as fast as the host does).
"""

from __future__ import annotations

import os
import tty

from drivers.mavlink.base import TransportStats, log
from drivers.url import BadDriverOption, DriverURL


class PtyTransport:
    """Master end of a fresh pty pair. The slave side is put in raw mode (no echo, no CR/LF
    translation) and kept open so the master never sees EIO while the far end reopens."""

    is_serial = True
    max_write = None
    static_fds = True

    def __init__(self, baud: int | None = None) -> None:
        if baud is not None and baud <= 0:
            raise BadDriverOption(f"pty: baud must be > 0, not {baud}")
        self.baud = baud
        self.stats = TransportStats()
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)
        os.set_blocking(self._master, False)
        self.slave_path = os.ttyname(self._slave)
        self.description = f"pty {self.slave_path}" + (f" @{baud}" if baud else "")
        self._closed = False

    @classmethod
    def from_url(cls, url: DriverURL) -> PtyTransport:
        opts = url.take({"baud": int})
        return cls(int(opts["baud"]) if "baud" in opts else None)

    @property
    def peer(self) -> str | None:
        return self.slave_path

    def read(self) -> bytes:
        if self._closed:
            return b""
        chunks: list[bytes] = []
        while True:
            try:
                data = os.read(self._master, 65536)
            except BlockingIOError:
                break
            except OSError as exc:
                self.stats.errors += 1
                log.debug("%s: %s", self.description, exc)
                break
            if not data:
                break
            chunks.append(data)
        out = b"".join(chunks)
        self.stats.rx_bytes += len(out)
        return out

    def write(self, data: bytes) -> None:
        if self._closed:
            self.stats.tx_dropped += len(data)
            return
        try:
            n = os.write(self._master, data)
        except BlockingIOError:
            self.stats.tx_dropped += len(data)
            return
        except OSError as exc:
            self.stats.errors += 1
            self.stats.tx_dropped += len(data)
            log.debug("%s: %s", self.description, exc)
            return
        self.stats.tx_bytes += n
        self.stats.tx_dropped += len(data) - n

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            os.close(self._master)
            os.close(self._slave)

    def fileno(self) -> int:
        """The master end's descriptor."""
        return self._master

    def poll_fds(self) -> tuple[int, ...]:
        return () if self._closed else (self._master,)
