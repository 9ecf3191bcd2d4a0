"""GCS connection state from ``telemetry_status`` (PX4 ``Commander::dataLinkCheck``, GCS part).

* Starts *lost* (PX4 initialises ``vehicle_status.gcs_connection_lost = true``), so with
  NAV_DLL_ACT > 0 arming needs a GCS first ("No connection to the ground control station").
* Every ``telemetry_status`` with ``heartbeat_type_gcs`` (a MAV_TYPE_GCS HEARTBEAT on that link
  younger than 2.5 s) marks the GCS present and stores the message's timestamp; after the first
  loss, "GCS connection regained" (INFO).
* Lost once COM_DL_LOSS_T has passed since that timestamp — only after a GCS was seen once:
  "Connection to ground station lost" (INFO). The failsafe then applies NAV_DLL_ACT.

Because the links publish ``telemetry_status`` once a second, a GCS that stops sending is
declared lost between 2.5 + COM_DL_LOSS_T and 3.5 + COM_DL_LOSS_T s after its last HEARTBEAT,
as on PX4.
"""

from __future__ import annotations

from collections.abc import Iterable

from fcu.msg.commands import Severity
from fcu.msg.telemetry import TelemetryStatus

NEVER_US = 1 << 62

LOST_TEXT = "Connection to ground station lost"
REGAINED_TEXT = "GCS connection regained"


class GcsLinkMonitor:
    """Pure state: feed it ``telemetry_status`` messages and the time, read ``lost``."""

    def __init__(self) -> None:
        self.lost = True
        self.lost_counter = 0
        self.last_heartbeat_gcs_us = 0
        self.texts: list[tuple[str, int]] = []

    def on_telemetry(self, messages: Iterable[TelemetryStatus]) -> bool:
        """Process new ``telemetry_status`` messages; True if ``lost`` changed."""
        changed = False
        for m in messages:
            if not m.heartbeat_type_gcs:
                continue
            if self.lost:
                self.lost = False
                changed = True
                if self.last_heartbeat_gcs_us != 0:
                    self.texts.append((REGAINED_TEXT, Severity.INFO))
            self.last_heartbeat_gcs_us = m.timestamp_us
        return changed

    def update(self, now_us: int, loss_timeout_s: float) -> bool:
        """Check the timeout (COM_DL_LOSS_T, s); True if ``lost`` changed."""
        if self.lost or self.last_heartbeat_gcs_us == 0:
            return False
        if now_us - self.last_heartbeat_gcs_us > loss_timeout_s * 1e6:
            self.lost = True
            self.lost_counter += 1
            self.texts.append((LOST_TEXT, Severity.INFO))
            return True
        return False

    def deadline_us(self, loss_timeout_s: float) -> int:
        """When :meth:`update` would declare the link lost if nothing arrives (µs)."""
        if self.lost or self.last_heartbeat_gcs_us == 0:
            return NEVER_US
        return self.last_heartbeat_gcs_us + int(loss_timeout_s * 1e6) + 1


__all__ = ["LOST_TEXT", "REGAINED_TEXT", "GcsLinkMonitor"]
