"""DO_JUMP execution shared by the multicopter mission task and the fixed-wing/rover navigator
mission (PX4 ``MissionBase``: a DO_JUMP item sends the mission back to its target index until its
repeat count is used up, then the mission continues after it)."""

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
