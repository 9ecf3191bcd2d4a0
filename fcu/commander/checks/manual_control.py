"""Manual control presence (PX4 ``checks/rcAndDataLinkCheck.cpp``): the signal is lost when
there is no valid ``manual_control_setpoint`` younger than COM_RC_LOSS_T."""

from __future__ import annotations

from fcu.commander.checks.base import CheckContext, Failure


class ManualControlCheck:
    def check(self, ctx: CheckContext) -> list[Failure]:
        m = ctx.inputs.manual_control
        timeout_us = int(float(ctx.param("COM_RC_LOSS_T")) * 1e6)
        ctx.flags.manual_control_signal_lost = (
            m is None or not m.valid or ctx.now_us > m.timestamp_us + timeout_us
        )
        return []
