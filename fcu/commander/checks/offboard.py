"""Offboard signal (PX4 ``checks/offboardCheck.cpp``).

The signal is present when the last ``offboard_control_mode`` is younger than COM_OF_LOSS_T and
has any flag set, and the estimate the first flag needs is valid, tested as an else-if chain:
position → local position; else velocity → local velocity; else acceleration → attitude.
Attitude, body-rate, thrust/torque and actuator setpoints need no estimate here (the mode's own
attitude/rates requirements still apply).

Doc-strict (EMU_DOC_STRICT = 1, ``inputs.doc_stream`` set): see :mod:`fcu.offboard.doc_strict`.
Armed in Offboard, the signal is also lost once the stream has been below 2 Hz for
COM_OF_LOSS_T; otherwise (disarmed, or another mode) it only counts once the stream has run for
more than 1 s at ≥ 2 Hz, so arming in Offboard, switching to it while armed and the failsafe's
return need that. ``doc_blocked`` tells that the doc rule alone makes the signal lost.
"""

from __future__ import annotations

from fcu.commander.checks.base import CheckContext, Failure
from fcu.msg.status import NavState


class OffboardCheck:
    def __init__(self) -> None:
        self.doc_blocked = False

    def check(self, ctx: CheckContext) -> list[Failure]:
        f = ctx.flags
        f.offboard_control_signal_lost = True
        self.doc_blocked = False
        ocm = ctx.inputs.offboard_control_mode
        if ocm is None:
            return []
        loss_t_us = int(float(ctx.param("COM_OF_LOSS_T")) * 1e6)
        available = ocm.any_flag() and ctx.now_us < ocm.timestamp_us + loss_t_us
        if ocm.position and f.local_position_invalid:
            available = False
        elif ocm.velocity and f.local_velocity_invalid:
            available = False
        elif ocm.acceleration and f.attitude_invalid:
            available = False
        stream = ctx.inputs.doc_stream
        if available and stream is not None:
            if ctx.armed and ctx.nav_state == NavState.OFFBOARD:
                ok = stream.below_2hz_for_us(ctx.now_us) < loss_t_us
            else:
                ok = stream.ready(ctx.now_us)
            if not ok:
                available = False
                self.doc_blocked = True
        f.offboard_control_signal_lost = not available
        return []
