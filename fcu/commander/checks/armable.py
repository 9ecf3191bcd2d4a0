"""COM_ARMABLE (PX4 ``checks/armPermissionCheck.cpp``): 0 denies arming in every mode."""

from __future__ import annotations

from fcu.commander.checks.base import ALL_MODES, CheckContext, Failure
from fcu.msg.commands import Severity

SAFETY_CONFIGURATION = Failure(
    "Vehicle is in safety configuration", arming_modes=ALL_MODES, severity=Severity.ERROR
)


class ArmPermissionCheck:
    def check(self, ctx: CheckContext) -> list[Failure]:
        if int(ctx.param("COM_ARMABLE")) < 1:
            return [SAFETY_CONFIGURATION]
        return []
