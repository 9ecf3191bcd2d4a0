"""Battery (PX4 ``checks/batteryCheck.cpp``, minimal): copies the battery warning level into
the flags for the battery failsafe; arming is not blocked here."""

from __future__ import annotations

from fcu.commander.checks.base import CheckContext, Failure


class BatteryCheck:
    def check(self, ctx: CheckContext) -> list[Failure]:
        b = ctx.inputs.battery
        ctx.flags.battery_warning = 0 if b is None or not b.connected else int(b.warning)
        return []
