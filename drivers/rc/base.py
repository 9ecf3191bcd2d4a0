"""The RC receiver contract: :class:`RcInput` owns timing, loss and error handling around ``_read()``.

A receiver is polled from the scheduler's thread with the current time (µs); it reads whatever
bytes arrived (never blocking), feeds its protocol parser and turns decoded frames into one
:class:`fcu.msg.rc.InputRc` per poll, the way PX4's receiver drivers publish ``input_rc`` once
per cycle. A vanished or failing port is counted (``read_errors``), reopened later, and never
raises out of ``poll``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar

from fcu.bus import Bus
from fcu.msg.rc import InputRc
from fcu.msg.topics import input_rc


class RcInput(ABC):
    """Base of every RC receiver driver (serial and virtual).

    Subclasses implement ``_read(now_us) -> bytes`` (raw bytes, may be empty) and
    ``_frames_to_input(frames, now_us) -> InputRc | None`` (PX4's per-protocol mapping), and may
    override ``_idle(now_us)`` for what to publish on a poll without frames.

    Attributes:
        module_name: PX4 driver name (``rc_input`` for SBUS, ``crsf_rc`` for CRSF).
        lost_timeout_us: after this long without channel frames the driver reports
            ``rc_lost``/``rc_failsafe`` (CRSF: 50 ms as crsf_rc); None = publish nothing (SBUS:
            PX4's rc_input stays silent and consumers time out).
        last_frame_us: time the last channel frame was decoded (0 = never).
        read_errors: failed reads / opens (port vanished, I/O error).
        bytes_rx: bytes received.
    """

    module_name: ClassVar[str] = "rc_input"
    lost_timeout_us: int | None = None

    def __init__(self) -> None:
        self.last_frame_us = 0
        self.read_errors = 0
        self.bytes_rx = 0
        self._lost_reported = False

    @abstractmethod
    def _read(self, now_us: int) -> bytes:
        """Bytes that arrived since the last call; b"" if none. May raise OSError."""

    @abstractmethod
    def _feed(self, data: bytes) -> list:
        """Feed bytes to the protocol parser, return decoded frames."""

    @abstractmethod
    def _frames_to_input(self, frames: list, now_us: int) -> InputRc | None:
        """Map this poll's decoded frames to an InputRc (None if none carried channels)."""

    def _idle(self, now_us: int) -> InputRc | None:
        """InputRc to publish on a poll without channel frames (default: one rc_lost report
        after ``lost_timeout_us``)."""
        if self.lost_timeout_us is None or self.last_frame_us == 0 or self._lost_reported:
            return None
        if now_us - self.last_frame_us > self.lost_timeout_us:
            self._lost_reported = True
            return self._lost_input(now_us)
        return None

    def _lost_input(self, now_us: int) -> InputRc:
        return InputRc(timestamp_us=now_us, rc_lost=True, rc_failsafe=True,
                       timestamp_last_signal_us=self.last_frame_us)

    def _reopen(self, now_us: int) -> None:  # noqa: B027 - optional hook
        """Hook for serial drivers to reopen a failed port (rate limited by the subclass)."""

    def poll(self, now_us: int) -> InputRc | None:
        """Read, parse and map; returns the InputRc to publish this cycle, or None."""
        try:
            data = self._read(now_us)
        except (OSError, ValueError, TypeError):
            self.read_errors += 1
            self._reopen(now_us)
            data = b""
        frames = self._feed(data) if data else []
        if data:
            self.bytes_rx += len(data)
        msg = self._frames_to_input(frames, now_us) if frames else None
        if msg is not None:
            if not msg.rc_lost:
                self.last_frame_us = now_us
                self._lost_reported = False
            return msg
        return self._idle(now_us)

    def close(self) -> None:  # noqa: B027 - optional hook
        """Release the port (idempotent)."""


class RcInputModule:
    """Scheduled wrapper: polls an :class:`RcInput` and publishes ``input_rc``.

    Args:
        bus: the topic bus.
        receiver: the driver.
        rate_hz: poll rate (PX4 rc_input runs every 4 ms = 250 Hz; crsf_rc every 4 ms).
    """

    def __init__(self, bus: Bus, receiver: RcInput, rate_hz: float = 250.0) -> None:
        self.name = receiver.module_name
        self.rate_hz = rate_hz
        self._bus = bus
        self.receiver = receiver

    def update(self, now_us: int) -> None:
        msg = self.receiver.poll(now_us)
        if msg is not None:
            self._bus.publish(input_rc, msg)
