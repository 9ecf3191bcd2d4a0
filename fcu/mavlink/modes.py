"""PX4 custom_mode encoding (``px4_custom_mode.h``): nav_state <-> (main mode, sub mode)."""

from __future__ import annotations

from fcu.msg.status import NavState

MAIN_MANUAL, MAIN_ALTCTL, MAIN_POSCTL, MAIN_AUTO = 1, 2, 3, 4
MAIN_ACRO, MAIN_OFFBOARD, MAIN_STABILIZED = 5, 6, 7
SUB_AUTO_READY, SUB_AUTO_TAKEOFF, SUB_AUTO_LOITER = 1, 2, 3
SUB_AUTO_MISSION, SUB_AUTO_RTL, SUB_AUTO_LAND = 4, 5, 6
SUB_AUTO_FOLLOW_TARGET, SUB_AUTO_PRECLAND, SUB_AUTO_VTOL_TAKEOFF = 8, 9, 10
SUB_POSCTL_ORBIT, SUB_POSCTL_SLOW = 1, 2

NAV_STATE_TO_MODE: dict[int, tuple[int, int]] = {
    NavState.MANUAL: (MAIN_MANUAL, 0),
    NavState.ALTCTL: (MAIN_ALTCTL, 0),
    NavState.POSCTL: (MAIN_POSCTL, 0),
    NavState.POSITION_SLOW: (MAIN_POSCTL, SUB_POSCTL_SLOW),
    NavState.ORBIT: (MAIN_POSCTL, SUB_POSCTL_ORBIT),
    NavState.AUTO_MISSION: (MAIN_AUTO, SUB_AUTO_MISSION),
    NavState.AUTO_LOITER: (MAIN_AUTO, SUB_AUTO_LOITER),
    NavState.AUTO_RTL: (MAIN_AUTO, SUB_AUTO_RTL),
    NavState.DESCEND: (MAIN_AUTO, SUB_AUTO_LAND),
    NavState.AUTO_LAND: (MAIN_AUTO, SUB_AUTO_LAND),
    NavState.AUTO_TAKEOFF: (MAIN_AUTO, SUB_AUTO_TAKEOFF),
    NavState.AUTO_FOLLOW_TARGET: (MAIN_AUTO, SUB_AUTO_FOLLOW_TARGET),
    NavState.AUTO_PRECLAND: (MAIN_AUTO, SUB_AUTO_PRECLAND),
    NavState.AUTO_VTOL_TAKEOFF: (MAIN_AUTO, SUB_AUTO_VTOL_TAKEOFF),
    NavState.ACRO: (MAIN_ACRO, 0),
    NavState.OFFBOARD: (MAIN_OFFBOARD, 0),
    NavState.STAB: (MAIN_STABILIZED, 0),
    NavState.TERMINATION: (MAIN_MANUAL, 0),
}
"""nav_state -> (main, sub), as PX4's get_px4_custom_mode (TERMINATION shown as MANUAL)."""

AUTO_NAV_STATES = frozenset({
    NavState.AUTO_MISSION, NavState.AUTO_LOITER, NavState.AUTO_RTL, NavState.DESCEND,
    NavState.AUTO_LAND, NavState.AUTO_TAKEOFF, NavState.AUTO_FOLLOW_TARGET, NavState.AUTO_PRECLAND,
    NavState.AUTO_VTOL_TAKEOFF,
})


def custom_mode_of(nav_state: int) -> int:
    """HEARTBEAT custom_mode (uint32): main mode in bits 16-23, sub mode in bits 24-31; 0 if the
    nav_state has no PX4 mode."""
    main, sub = NAV_STATE_TO_MODE.get(nav_state, (0, 0))
    return (main << 16) | (sub << 24)
