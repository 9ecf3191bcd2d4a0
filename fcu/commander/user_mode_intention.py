"""The mode the user wants (PX4 ``src/modules/commander/UserModeIntention.cpp``).

PX4 boots with the user-intended mode **AUTO_LOITER (Hold)**: that is the member initialiser of
``UserModeIntention`` (and its unit test ``InitialState``). Commander switches the intention to
POSCTL only when a *valid* ``manual_control_setpoint`` arrives while disarmed and no mode change
has happened yet (``Commander::manualControlCheck``). A companion-computer setup without RC or
joystick therefore stays in Hold: HEARTBEAT custom_mode 4/3 (AUTO.LOITER, 50593792), and arming
right after connecting succeeds because Hold needs only attitude, local and global position,
while POSCTL would need manual control (``modeCheck.cpp`` clears both the arming and the can-run
bits of manual modes without manual control).
"""

from __future__ import annotations

from collections.abc import Callable

from fcu.commander.mode_requirements import NOT_BUILT, mode_prevents_arming
from fcu.msg.status import NavState

INITIAL_MODE = NavState.AUTO_LOITER


class UserModeIntention:
    """Holds the user-intended nav state.

    Args:
        can_run: ``can_run(nav_state)`` from the health checks.
        posctl_navl: returns COM_POSCTL_NAVL (0 allows POSCTL → ALTCTL fallback on a change).
    """

    def __init__(self, can_run: Callable[[int], bool], posctl_navl: Callable[[], int] = lambda: 0) -> None:
        self._can_run = can_run
        self._posctl_navl = posctl_navl
        self._intended: int = INITIAL_MODE
        self._after_disarm: int = INITIAL_MODE
        self.ever_had_mode_change = False
        self._had_mode_change = False

    def get(self) -> int:
        return self._intended

    def change(
        self,
        nav_state: int,
        armed: bool,
        current_nav_state: int,
        allow_fallback: bool = False,
        force: bool = False,
    ) -> bool:
        """Request a mode; True if set (also when unchanged).

        Disarmed, every change is allowed; armed only if the mode can run (or, with
        ``allow_fallback`` and COM_POSCTL_NAVL = 0, POSCTL when ALTCTL can run). Never out of
        TERMINATION, never into a mode this emulator does not have
        (:data:`fcu.commander.mode_requirements.NOT_BUILT`).
        """
        if nav_state in NOT_BUILT:
            return False
        self.ever_had_mode_change = True
        allow = True
        if not (force or not armed):
            allow = self._can_run(nav_state)
            if not allow and allow_fallback and self._posctl_navl() == 0 and nav_state == NavState.POSCTL:
                allow = self._can_run(NavState.ALTCTL)
        if current_nav_state == NavState.TERMINATION:
            allow = False
        if allow:
            self._had_mode_change = True
            self._intended = int(nav_state)
            if not mode_prevents_arming(nav_state) or nav_state == NavState.TERMINATION:
                self._after_disarm = int(nav_state)
        return allow

    def on_disarm(self) -> None:
        """Back to the last intended mode that allows arming."""
        self._intended = self._after_disarm

    @property
    def change_pending(self) -> bool:
        """An accepted change not yet taken by :meth:`take_had_mode_change`."""
        return self._had_mode_change

    def take_had_mode_change(self) -> bool:
        """True once after each accepted change (PX4 ``getHadModeChangeAndClear``)."""
        out, self._had_mode_change = self._had_mode_change, False
        return out
