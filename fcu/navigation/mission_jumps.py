"""Mission sequencing shared by the multicopter mission task and the fixed-wing/rover navigator
mission (PX4 ``MissionBase``): the plan, the current item and the DO_JUMP counters
(:class:`MissionSequence`), and DO_JUMP execution (:func:`resolve_jumps`: a DO_JUMP item sends
the mission back to its target index until its repeat count is used up, then the mission
continues after it)."""

from __future__ import annotations

from collections.abc import Sequence

from fcu.mission.items import CMD_DO_JUMP, StoredItem

MAX_JUMP_ITERATION = 10
"""PX4 ``MissionBase::MAX_JUMP_ITERATION``."""


def resolve_jumps(items: Sequence[StoredItem], jumps: list[int], idx: int) -> int | None:
    """The index of the next item to execute from ``idx`` on, DO_JUMPs executed.

    ``jumps`` holds one counter per item (how often its DO_JUMP has jumped) and is updated in
    place. None: the mission ends (``idx`` or a jump target outside the mission, or still on a
    DO_JUMP after ``MAX_JUMP_ITERATION`` steps)."""
    n = len(items)
    for _ in range(MAX_JUMP_ITERATION):
        if not 0 <= idx < n:
            return None
        it = items[idx]
        if it.nav_cmd != CMD_DO_JUMP:
            return idx
        target = it.do_jump_mission_index
        if not 0 <= target < n:
            return None
        if jumps[idx] < it.do_jump_repeat_count:
            jumps[idx] += 1
            idx = target
        else:
            idx += 1
    return idx if 0 <= idx < n and items[idx].nav_cmd != CMD_DO_JUMP else None


class MissionSequence:
    """Base of the mission sequencers: ``items``, ``mission_id``, ``current`` (index of the item
    being flown), ``reached`` (last reached index, −1: none), ``started``, ``complete`` and
    ``commands`` ((command, params) for the commander), the DO_JUMP counters and the
    "enter ``current`` on the next update" flag. A subclass calls :meth:`_init_sequence` in its
    constructor and extends :meth:`load` / :meth:`set_current` for its own state."""

    def _init_sequence(self) -> None:
        self.items: list[StoredItem] = []
        self.mission_id = 0
        self.current = 0
        self.reached = -1
        self.started = False
        self.complete = False
        self.commands: list[tuple[int, tuple[float, ...]]] = []
        self._jumps: list[int] = []
        self._entered = False

    def load(self, items: Sequence[StoredItem], mission_id: int, current_seq: int) -> None:
        """A new mission: start at ``current_seq`` (0 if outside the plan) with fresh jump counters."""
        self.items = list(items)
        self.mission_id = mission_id
        self._jumps = [0] * len(self.items)
        self.current = current_seq if 0 <= current_seq < len(self.items) else 0
        self.reached = -1
        self.started = self.complete = False
        self._entered = False

    def set_current(self, seq: int, reset_jumps: bool = False) -> bool:
        """MISSION_SET_CURRENT / DO_SET_MISSION_CURRENT / MISSION_START param1; False if ``seq``
        is not in the mission."""
        if not 0 <= seq < len(self.items):
            return False
        self.current = seq
        self.complete = False
        if reset_jumps:
            self._jumps = [0] * len(self.items)
        self._entered = False
        return True
