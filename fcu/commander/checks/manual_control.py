"""Manual control presence (PX4 ``checks/rcAndDataLinkCheck.cpp``): the signal is lost when
there is no valid ``manual_control_setpoint`` younger than COM_RC_LOSS_T.

Transitions after manual control was valid once give PX4's texts (events there, STATUSTEXT
INFO here, as the project's other events): "Manual control lost" and "Manual control regained
after X.X s" (time since the last valid setpoint). They collect in :attr:`ManualControlCheck.texts`
for the commander to publish.
"""

from __future__ import annotations

from fcu.commander.checks.base import CheckContext, Failure
from fcu.msg.commands import Severity

LOST_TEXT = "Manual control lost"


class ManualControlCheck:
    def __init__(self) -> None:
        self.lost = True
        self.last_valid_us = 0
        self.texts: list[tuple[str, int]] = []

    def check(self, ctx: CheckContext) -> list[Failure]:
        m = ctx.inputs.manual_control
        timeout_us = int(float(ctx.param("COM_RC_LOSS_T")) * 1e6)
        lost = m is None or not m.valid or ctx.now_us > m.timestamp_us + timeout_us
        if lost:
            if not self.lost and self.last_valid_us > 0:
                self.texts.append((LOST_TEXT, Severity.INFO))
        else:
            if self.lost and self.last_valid_us > 0:
                elapsed_s = (ctx.now_us - self.last_valid_us) * 1e-6
                self.texts.append((f"Manual control regained after {elapsed_s:.1f} s", Severity.INFO))
            self.last_valid_us = m.timestamp_us  # type: ignore[union-attr]
        self.lost = lost
        ctx.flags.manual_control_signal_lost = lost
        return []
