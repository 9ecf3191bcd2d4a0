"""``tcp://host:port`` (= ``tcpin://``): a TCP server serving one client at a time."""

from __future__ import annotations

import socket

from drivers.mavlink.base import TransportStats, bind_or_explain, log, split_host_port
from drivers.url import DriverURL

_TX_BUFFER_LIMIT = 256 * 1024


class TcpServerTransport:
    """Listens on host:port; the newest client replaces the previous one.

    Bytes written while no client is connected are dropped; a client that does not read fast
    enough loses bytes beyond a 256 KiB send backlog (counted in ``stats.tx_dropped``).
    """

    is_serial = False
    baud = None
    max_write = None

    def __init__(self, host: str, port: int) -> None:
        self.stats = TransportStats()
        srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        try:
            srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            bind_or_explain(srv, host, port, "tcp")
            srv.listen(1)
            srv.setblocking(False)
        except OSError:
            srv.close()
            raise
        self._srv = srv
        self.local_address: tuple[str, int] = srv.getsockname()
        self.description = f"tcp server {host}:{self.local_address[1]}"
        self._client: socket.socket | None = None
        self._client_addr: tuple[str, int] | None = None
        self._backlog = bytearray()

    @classmethod
    def from_url(cls, url: DriverURL) -> TcpServerTransport:
        url.take({})
        host, port = split_host_port(url.host, url.raw)
        return cls(host, port)

    @property
    def peer(self) -> str | None:
        return None if self._client_addr is None else f"{self._client_addr[0]}:{self._client_addr[1]}"

    def _accept(self) -> None:
        try:
            conn, addr = self._srv.accept()
        except (BlockingIOError, InterruptedError):
            return
        except OSError as exc:
            self.stats.errors += 1
            log.warning("%s: accept: %s", self.description, exc)
            return
        conn.setblocking(False)
        conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._drop_client()
        self._client, self._client_addr = conn, addr[:2]
        self.stats.reopens += 1
        log.info("%s: client %s:%d", self.description, addr[0], addr[1])

    def _drop_client(self) -> None:
        if self._client is not None:
            self._client.close()
        self._client = None
        self._client_addr = None
        self._backlog.clear()

    def read(self) -> bytes:
        self._accept()
        if self._client is None:
            return b""
        chunks: list[bytes] = []
        while True:
            try:
                data = self._client.recv(65536)
            except BlockingIOError:
                break
            except OSError as exc:
                self.stats.errors += 1
                log.warning("%s: %s", self.description, exc)
                self._drop_client()
                break
            if not data:
                self._drop_client()
                break
            chunks.append(data)
        self._flush()
        out = b"".join(chunks)
        self.stats.rx_bytes += len(out)
        return out

    def _flush(self) -> None:
        if self._client is None or not self._backlog:
            return
        try:
            n = self._client.send(self._backlog)
        except BlockingIOError:
            return
        except OSError as exc:
            self.stats.errors += 1
            log.warning("%s: %s", self.description, exc)
            self._drop_client()
            return
        self.stats.tx_bytes += n
        del self._backlog[:n]

    def write(self, data: bytes) -> None:
        if self._client is None:
            self.stats.tx_dropped += len(data)
            return
        if len(self._backlog) + len(data) > _TX_BUFFER_LIMIT:
            self.stats.tx_dropped += len(data)
            return
        self._backlog += data
        self._flush()

    def close(self) -> None:
        self._drop_client()
        self._srv.close()

    def fileno(self) -> int:
        """The client's descriptor if one is connected, else the listening socket's."""
        return self._client.fileno() if self._client is not None else self._srv.fileno()

    def poll_fds(self) -> tuple[int, ...]:
        """The listening socket and the client; () while a send backlog waits (``read()``
        flushes it, so it must run every tick)."""
        if self._backlog:
            return ()
        if self._client is None:
            return (self._srv.fileno(),)
        return (self._srv.fileno(), self._client.fileno())
