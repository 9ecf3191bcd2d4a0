"""The vehicle's plan storage (PX4's dataman mission/fence/rally slots and mission state).

One :class:`MissionStore` per vehicle, shared by every link's protocol manager (PX4 keeps the
counts, checksums, current item and the "transfer in progress" flag in static members, so an
upload on one link blocks uploads on the others).
"""

from __future__ import annotations

import json
import zlib
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

from fcu.mission.items import (
    MISSION_TYPE_ALL,
    MISSION_TYPE_FENCE,
    MISSION_TYPE_MISSION,
    MISSION_TYPE_RALLY,
    StoredItem,
    copy_item,
)

SITL_MAX_COUNT: dict[int, int] = {
    MISSION_TYPE_MISSION: 10000,
    MISSION_TYPE_FENCE: 64,
    MISSION_TYPE_RALLY: 32,
}
"""Capacity per mission type: PX4 SITL's CONFIG_NUM_MISSION_ITMES_SUPPORTED=10000 and dataman's
DM_KEY_FENCE_POINTS_MAX / DM_KEY_SAFE_POINTS_MAX."""


def crc32part(data: bytes, crc: int = 0) -> int:
    """NuttX ``crc32part`` (reflected 0xEDB88320, no pre/post inversion), as PX4 uses for the
    plan checksums (MISSION_ACK/MISSION_COUNT opaque_id, MISSION_CURRENT mission_id)."""
    return ~zlib.crc32(data, ~crc & 0xFFFFFFFF) & 0xFFFFFFFF


class MissionStore:
    """Stored plans per mission type, their CRC32 and the mission state.

    Attributes:
        current_seq: the mission's current item (PX4 ``_current_seq``; −1 when an upload marked
            none as current).
        land_start_index, land_index: PX4's DO_LAND_START / first NAV_LAND markers (−1 = none).
        transfer_in_progress: an upload is running on some link.
        generation: increases on every change (for a ``mission`` publication).
    """

    def __init__(self, max_count: dict[int, int] | None = None) -> None:
        self.max_counts = dict(SITL_MAX_COUNT if max_count is None else max_count)
        self._items: dict[int, list[StoredItem]] = {t: [] for t in SITL_MAX_COUNT}
        self._crc32: dict[int, int] = {t: 0 for t in SITL_MAX_COUNT}
        self.current_seq = 0
        self.land_start_index = -1
        self.land_index = -1
        self.transfer_in_progress = False
        self.generation = 0

    def count(self, mission_type: int) -> int:
        items = self._items.get(mission_type)
        return 0 if items is None else len(items)

    def max_count(self, mission_type: int) -> int:
        """Capacity; 0 for a type PX4 does not know (so any upload of it gets NO_SPACE)."""
        return self.max_counts.get(mission_type, 0)

    def crc32(self, mission_type: int) -> int:
        return self._crc32.get(mission_type, 0)

    def item(self, mission_type: int, seq: int) -> StoredItem | None:
        items = self._items.get(mission_type)
        if items is None or not 0 <= seq < len(items):
            return None
        return items[seq]

    def items(self, mission_type: int) -> list[StoredItem]:
        """Copies of the stored items of a type."""
        return [copy_item(i) for i in self._items.get(mission_type, [])]

    def replace(self, mission_type: int, items: Sequence[StoredItem], crc32: int, current_seq: int = 0,
                land_start_index: int = -1, land_index: int = -1) -> None:
        """Make ``items`` the stored plan of ``mission_type`` (0, 1 or 2)."""
        if mission_type not in self._items:
            raise ValueError(f"mission type {mission_type} cannot be stored")
        self._items[mission_type] = list(items)
        self._crc32[mission_type] = crc32
        if mission_type == MISSION_TYPE_MISSION:
            self.current_seq = current_seq
            self.land_start_index = land_start_index
            self.land_index = land_index
        self.generation += 1

    def clear(self, mission_type: int) -> None:
        """Empty one type, or all three for MAV_MISSION_TYPE_ALL; unknown types: no change."""
        types = tuple(self._items) if mission_type == MISSION_TYPE_ALL else (mission_type,)
        for t in types:
            if t in self._items:
                self.replace(t, [], 0, 0)

    def set_current(self, seq: int) -> bool:
        """MISSION_SET_CURRENT: True if ``seq`` is in the mission."""
        if not 0 <= seq < self.count(MISSION_TYPE_MISSION):
            return False
        self.current_seq = seq
        self.generation += 1
        return True

    def track_current(self, seq: int) -> None:
        """The navigator moved on to ``seq`` (PX4's navigator writes its progress back to the
        mission state): no new ``generation``, so the navigator is not told again."""
        if 0 <= seq < self.count(MISSION_TYPE_MISSION):
            self.current_seq = seq

    # --- persistence (PX4 keeps plans in dataman, a file on SITL) -----------------------------

    def to_json(self) -> str:
        """The stored plans and mission state as JSON text."""
        return json.dumps({
            "version": 1,
            "current_seq": self.current_seq,
            "land_start_index": self.land_start_index,
            "land_index": self.land_index,
            "types": {str(t): {"crc32": self._crc32[t], "items": [asdict(i) for i in items]}
                      for t, items in self._items.items()},
        })

    def save(self, path: Path | str) -> None:
        """Write the plans atomically (see :func:`fcu.params.storage.write_atomic`)."""
        from fcu.params.storage import write_atomic

        write_atomic(path, self.to_json().encode())

    def load(self, path: Path | str) -> None:
        """Replace the plans with a file written by :meth:`save`. Raises ValueError for a bad
        file (nothing changed then) or OSError."""
        try:
            doc = json.loads(Path(path).read_text())
            if doc.get("version") != 1:
                raise ValueError(f"unknown mission file version {doc.get('version')!r}")
            plans = {}
            for key, plan in doc["types"].items():
                t = int(key)
                if t not in self._items:
                    raise ValueError(f"mission type {t} cannot be stored")
                items = [StoredItem(**i) for i in plan["items"]]
                if len(items) > self.max_count(t) or any(len(i.params) != 7 for i in items):
                    raise ValueError(f"mission type {t}: bad item list")
                plans[t] = (items, int(plan["crc32"]))
            cur, ls, li = int(doc["current_seq"]), int(doc["land_start_index"]), int(doc["land_index"])
        except (KeyError, TypeError, json.JSONDecodeError) as exc:
            raise ValueError(f"{path}: not a mission file ({exc})") from None
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None
        for t, (items, crc) in plans.items():
            self.replace(t, items, crc, cur, ls, li)

    @property
    def mission_valid_count(self) -> int:
        return self.count(MISSION_TYPE_MISSION)

    @property
    def fence_count(self) -> int:
        return self.count(MISSION_TYPE_FENCE)

    @property
    def rally_count(self) -> int:
        return self.count(MISSION_TYPE_RALLY)
