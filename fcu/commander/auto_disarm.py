"""Auto-disarm (PX4 ``Commander::handleAutoDisarm``).

After a takeoff has been detected since arming: disarm once landed has been true for
COM_DISARM_LAND s (≤ 0 disables; not while landed in an unfinished mission) → reason
AUTO_DISARM_LAND ("Disarmed by landing"). Without a takeoff: disarm COM_DISARM_PRFLT s after
arming (≤ 0 disables) → AUTO_DISARM_PREFLIGHT ("Disarmed by auto preflight disarming").
A kill switch (reason KILL_SWITCH, "Disarmed by kill-switch") or lockdown (LOCKDOWN) forces a
disarm after COM_KILL_DISARM s.
"""

from __future__ import annotations

from fcu.msg.status import ArmDisarmReason


class _DelayedTrue:
    """A boolean that turns true only after being requested true for ``delay_us`` and false at
    once (PX4 ``systemlib::Hysteresis`` with a false→true delay). Unlike
    :class:`fcu.hysteresis.Hysteresis` it reports when it will switch (``switch_time_us``, also
    while already true), which the commander's quiet path uses to sleep until it is due."""

    def __init__(self) -> None:
        self.state = False
        self._requested = False
        self._since_us = 0
        self.delay_us = 0

    def update(self, requested: bool, now_us: int) -> bool:
        if not requested:
            self.state = self._requested = False
            return False
        if not self._requested:
            self._requested, self._since_us = True, now_us
        if not self.state and now_us - self._since_us >= self.delay_us:
            self.state = True
        return self.state

    @property
    def switch_time_us(self) -> int | None:
        """When the state is (or turns) true if the request stays as it is (None: never)."""
        if self._requested:
            return self._since_us + self.delay_us
        return None


NEVER_US = 1 << 62


class AutoDisarm:
    def __init__(self) -> None:
        self._landed = _DelayedTrue()
        self._killed = _DelayedTrue()

    def reset(self, now_us: int) -> None:
        """Forget both timers (on every arming-state change: PX4 resets them while disarmed)."""
        self._landed.update(False, now_us)
        self._killed.update(False, now_us)

    @property
    def next_event_us(self) -> int:
        """Earliest time :meth:`update` can give another answer with unchanged inputs."""
        times = [t for t in (self._landed.switch_time_us, self._killed.switch_time_us) if t is not None]
        return min(times) if times else NEVER_US

    def update(
        self,
        now_us: int,
        armed: bool,
        landed: bool,
        have_taken_off: bool,
        disarm_land_s: float,
        disarm_preflight_s: float,
        landed_amid_mission: bool = False,
        lockdown: bool = False,
        kill_disarm_s: float = 5.0,
        kill: bool = False,
    ) -> tuple[int, bool] | None:
        """Returns (reason, forced) when the vehicle must be disarmed now, else None."""
        if not armed:
            self._landed.update(False, now_us)
            self._killed.update(False, now_us)
            return None
        if disarm_land_s > 0 or disarm_preflight_s > 0:
            if disarm_land_s > 0 and not landed_amid_mission and have_taken_off:
                self._landed.delay_us = int(disarm_land_s * 1e6)
                self._landed.update(landed, now_us)
            elif disarm_preflight_s > 0 and not have_taken_off:
                self._landed.delay_us = int(disarm_preflight_s * 1e6)
                self._landed.update(True, now_us)
            if self._landed.state:
                reason = (
                    ArmDisarmReason.AUTO_DISARM_LAND
                    if have_taken_off
                    else ArmDisarmReason.AUTO_DISARM_PREFLIGHT
                )
                return int(reason), False
        self._killed.delay_us = int(kill_disarm_s * 1e6)
        if self._killed.update(lockdown or kill, now_us):
            return int(ArmDisarmReason.KILL_SWITCH if kill else ArmDisarmReason.LOCKDOWN), True
        return None
