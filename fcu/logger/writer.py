"""The file side of the logger: a bounded buffer drained by a writer thread (PX4 ``log_writer_file.cpp``).

The logger module (on the 400 Hz scheduler thread) only appends bytes to a buffer; a daemon
thread writes the buffer to the file every ``flush_interval_s`` (or sooner when a quarter of the
buffer is used) and fsyncs at most once a second, so file I/O never runs on the control path.
A kill -9 loses at most what was not yet written; every written block ends on a message
boundary, so the file stays readable up to it. When the thread falls behind and the buffer is
full, :meth:`write` refuses data (``False``): the logger counts a dropout and writes ULog ``O``
once there is room again, as PX4 does.
"""

from __future__ import annotations

import os
import threading
import time
from pathlib import Path

DEFAULT_BUFFER_BYTES = 4 * 1024 * 1024
"""Buffer size (PX4 SITL uses a 12 kB .. several MB buffer; a slow disk here is much slower)."""


class ULogFileWriter:
    """Writes one log file from a buffer on its own thread.

    Args:
        path: the file to create (parents created; an existing file is replaced).
        buffer_bytes: the most bytes that may wait for the thread.
        flush_interval_s: how often the thread writes when the buffer is not filling fast.
    """

    def __init__(self, path: Path, buffer_bytes: int = DEFAULT_BUFFER_BYTES,
                 flush_interval_s: float = 0.1) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        self._buffer_bytes = buffer_bytes
        self._interval = flush_interval_s
        self._chunks: list[bytes] = []
        self._pending = 0
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._stop = False
        self.bytes_written = 0
        self.write_errors = 0
        self._thread = threading.Thread(target=self._run, name="logger_writer", daemon=True)
        self._thread.start()

    @property
    def pending(self) -> int:
        """Bytes accepted but not yet written."""
        return self._pending

    def write(self, data: bytes, reliable: bool = False) -> bool:
        """Queue ``data`` (whole messages); False (nothing queued) if the buffer is full, unless
        ``reliable`` (definitions and headers are always kept, as PX4's reliable transfer)."""
        with self._lock:
            if not reliable and self._pending + len(data) > self._buffer_bytes:
                return False
            self._chunks.append(data)
            self._pending += len(data)
            full = self._pending > self._buffer_bytes // 4
        if full:
            self._wake.set()
        return True

    def _take(self) -> bytes:
        with self._lock:
            chunks, self._chunks = self._chunks, []
            self._pending = 0
        return b"".join(chunks)

    def _write_out(self, data: bytes) -> None:
        view = memoryview(data)
        while view:
            try:
                n = os.write(self._fd, view)
            except OSError:
                self.write_errors += 1
                return
            view = view[n:]
            self.bytes_written += n

    def _run(self) -> None:
        last_sync = time.monotonic()
        while True:
            self._wake.wait(self._interval)
            self._wake.clear()
            data = self._take()
            if data:
                self._write_out(data)
            now = time.monotonic()
            if data and now - last_sync >= 1.0:
                last_sync = now
                try:
                    os.fsync(self._fd)
                except OSError:
                    self.write_errors += 1
            if self._stop:
                return

    def close(self) -> None:
        """Write what is left, fsync and close (idempotent)."""
        if self._fd < 0:
            return
        self._stop = True
        self._wake.set()
        self._thread.join(timeout=10.0)
        rest = self._take()
        if rest:
            self._write_out(rest)
        try:
            os.fsync(self._fd)
        except OSError:
            pass
        os.close(self._fd)
        self._fd = -1
