"""Offboard signal (PX4 ``checks/offboardCheck.cpp``).

The signal is present when the last ``offboard_control_mode`` is younger than COM_OF_LOSS_T and
has any flag set, and the estimate the first flag needs is valid, tested as an else-if chain:
position → local position; else velocity → local velocity; else acceleration → attitude.
Attitude, body-rate, thrust/torque and actuator setpoints need no estimate here (the mode's own
attitude/rates requirements still apply).

Doc-strict (EMU_DOC_STRICT = 1): the PX4 Offboard page also asks for a stream running "for more
than a second" at 2 Hz or more before Offboard can be entered; the firmware does not enforce
that. In strict mode the signal only counts once a stream has run continuously (gaps < 0.5 s)
for more than 1 s, and a gap of 0.5 s or more counts as signal loss; each time this rule alone
blocks the signal a STATUSTEXT WARNING reports it.
"""

from __future__ import annotations

from fcu.commander.checks.base import CheckContext, Failure
from fcu.msg.commands import Severity

DOC_STRICT_TEXT = "[doc-strict] Offboard needs setpoints for > 1 s at >= 2 Hz"
"""Reported (STATUSTEXT WARNING, once per occurrence) when only the doc rule blocks the signal."""
DOC_MIN_STREAM_US = 1_000_000
DOC_MAX_GAP_US = 500_000


class OffboardCheck:
    def __init__(self) -> None:
        self._stream_start_us = -1
        self._last_stamp_us = -1

    def _doc_stream_ok(self, stamp_us: int, now_us: int) -> bool:
        if stamp_us != self._last_stamp_us:
            if self._last_stamp_us < 0 or stamp_us - self._last_stamp_us > DOC_MAX_GAP_US:
                self._stream_start_us = stamp_us
            self._last_stamp_us = stamp_us
        return (
            now_us - self._last_stamp_us <= DOC_MAX_GAP_US
            and self._last_stamp_us - self._stream_start_us > DOC_MIN_STREAM_US
        )

    def check(self, ctx: CheckContext) -> list[Failure]:
        f = ctx.flags
        f.offboard_control_signal_lost = True
        ocm = ctx.inputs.offboard_control_mode
        if ocm is None:
            return []
        recent = ctx.now_us < ocm.timestamp_us + int(float(ctx.param("COM_OF_LOSS_T")) * 1e6)
        available = ocm.any_flag() and recent
        if ocm.position and f.local_position_invalid:
            available = False
        elif ocm.velocity and f.local_velocity_invalid:
            available = False
        elif ocm.acceleration and f.attitude_invalid:
            available = False
        out: list[Failure] = []
        strict = _doc_strict(ctx)
        doc_ok = self._doc_stream_ok(ocm.timestamp_us, ctx.now_us) if strict else True
        if available and not doc_ok:
            available = False
            out.append(Failure(DOC_STRICT_TEXT, severity=Severity.WARNING))
        f.offboard_control_signal_lost = not available
        return out


def _doc_strict(ctx: CheckContext) -> bool:
    try:
        return bool(ctx.param("EMU_DOC_STRICT"))
    except KeyError:
        return False
