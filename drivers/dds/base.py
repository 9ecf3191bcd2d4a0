"""What the transports share: the receive-queue bound and their counters."""

from __future__ import annotations

QUEUE_MAX = 4096
"""Received samples held for the scheduler at most; beyond, the oldest are dropped (counted)."""


class TransportStats:
    """Counters of a transport (all since start): samples received and queued, dropped because
    the queue was full, written, and writers/samples of another type on a served topic name."""

    __slots__ = ("received", "dropped", "written", "wrong_type_writers")

    def __init__(self) -> None:
        self.received = 0
        self.dropped = 0
        self.written = 0
        self.wrong_type_writers = 0

    def as_dict(self) -> dict[str, int]:
        return {k: getattr(self, k) for k in self.__slots__}
