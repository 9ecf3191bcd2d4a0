"""Action requests from manual control to the commander (PX4 ``msg/ActionRequest.msg``).

PX4's ``manual_control`` turns stick gestures, RC switches and the flight-mode switch into
``action_request`` messages; the commander executes them (``Commander::executeActionRequest``).
The topic is defined here, next to its only publisher.
"""

from __future__ import annotations

from dataclasses import dataclass

from fcu.bus import Topic
from fcu.msg.status import NavState

ACTION_DISARM = 0
ACTION_ARM = 1
ACTION_TOGGLE_ARMING = 2
ACTION_UNKILL = 3
ACTION_KILL = 4
ACTION_SWITCH_MODE = 5

SOURCE_STICK_GESTURE = 0
SOURCE_RC_SWITCH = 1
SOURCE_RC_BUTTON = 2
SOURCE_RC_MODE_SLOT = 3


@dataclass(slots=True)
class ActionRequest:
    """One request (topic ``action_request``).

    action: ACTION_*; source: SOURCE_* (what triggered it); mode: the nav state for
    ACTION_SWITCH_MODE (NavState value).
    """

    timestamp_us: int
    action: int
    source: int
    mode: int = 0


action_request = Topic("action_request", ActionRequest, queue_len=8)

FLTMODE_TO_NAV_STATE: dict[int, int] = {
    0: NavState.MANUAL,
    1: NavState.ALTCTL,
    2: NavState.POSCTL,
    3: NavState.AUTO_MISSION,
    4: NavState.AUTO_LOITER,
    5: NavState.AUTO_RTL,
    6: NavState.ACRO,
    7: NavState.OFFBOARD,
    8: NavState.STAB,
    10: NavState.AUTO_TAKEOFF,
    11: NavState.AUTO_LAND,
    12: NavState.AUTO_FOLLOW_TARGET,
    13: NavState.AUTO_PRECLAND,
}
"""COM_FLTMODEn value (PX4 ``commander_state`` main state) → nav state; -1 and others: none."""

__all__ = [
    "ACTION_ARM",
    "ACTION_DISARM",
    "ACTION_KILL",
    "ACTION_SWITCH_MODE",
    "ACTION_TOGGLE_ARMING",
    "ACTION_UNKILL",
    "FLTMODE_TO_NAV_STATE",
    "SOURCE_RC_BUTTON",
    "SOURCE_RC_MODE_SLOT",
    "SOURCE_RC_SWITCH",
    "SOURCE_STICK_GESTURE",
    "ActionRequest",
    "action_request",
]
