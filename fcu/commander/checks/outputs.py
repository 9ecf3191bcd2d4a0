"""Actuator outputs ready (the emulator's real outputs; PX4's drivers are always ready): each
reason the output module publishes in ``output_prearm_status`` prevents arming in every mode,
reported as PX4 reports a failed pre-arm check ("Preflight Fail: ...")."""

from __future__ import annotations

from fcu.commander.checks.base import ALL_MODES, CheckContext, Failure
from fcu.msg.commands import Severity


class OutputCheck:
    """One :class:`Failure` per reason, the same object while the reason stays."""

    def __init__(self) -> None:
        self._cache: dict[str, Failure] = {}

    def check(self, ctx: CheckContext) -> list[Failure]:
        reasons = ctx.inputs.output_reasons
        if not reasons:
            return []
        out = []
        for r in reasons:
            f = self._cache.get(r)
            if f is None:
                if len(self._cache) > 64:
                    self._cache.clear()
                f = self._cache[r] = Failure(f"Preflight Fail: {r}", arming_modes=ALL_MODES,
                                             severity=Severity.CRITICAL)
            out.append(f)
        return out
