"""Mode requirements against the flags (PX4 ``checks/modeCheck.cpp``).

For every requirement that is not met, one failure listing all modes that need it: they can
neither be armed in nor run. Missing manual control blocks the manual modes the same way (it is
only reported as an error when COM_RC_IN_MODE = 4). While disarmed, a mode that prevents arming
(RTL, Land, ...) adds "Mode not suitable for arming".
"""

from __future__ import annotations

from fcu.commander.checks.base import CheckContext, Failure
from fcu.commander.mode_requirements import ModeRequirements, requirements_for
from fcu.msg.commands import Severity
from fcu.msg.status import NavState

_ESTIMATE_RULES: tuple[tuple[str, tuple[str, ...], str, int], ...] = (
    ("angular_velocity_invalid", ("angular_velocity",), "Angular velocity not valid", Severity.CRITICAL),
    ("attitude_invalid", ("attitude",), "No valid attitude estimate", Severity.CRITICAL),
    (
        "local_altitude_invalid",
        ("local_alt",),
        "Navigation error: No valid altitude estimate",
        Severity.CRITICAL,
    ),
    ("auto_mission_missing", ("mission",), "No valid mission available", Severity.INFO),
    ("home_position_invalid", ("home_position",), "Home position not set", Severity.INFO),
    ("offboard_control_signal_lost", ("offboard_signal",), "No offboard signal", Severity.ERROR),
)


def _modes_needing(vehicle_type: int, *fields: str) -> frozenset[int]:
    out = set()
    for ns in NavState:
        req: ModeRequirements = requirements_for(ns, vehicle_type)
        if any(getattr(req, f) for f in fields):
            out.add(int(ns))
    return frozenset(out)


class ModeCheck:
    def __init__(self) -> None:
        self._cache: dict[tuple[int, tuple[str, ...]], frozenset[int]] = {}

    def _modes(self, vehicle_type: int, *fields: str) -> frozenset[int]:
        key = (vehicle_type, fields)
        m = self._cache.get(key)
        if m is None:
            m = self._cache[key] = _modes_needing(vehicle_type, *fields)
        return m

    def check(self, ctx: CheckContext) -> list[Failure]:
        f, vt = ctx.flags, ctx.vehicle_type
        out: list[Failure] = []
        if not ctx.armed and requirements_for(ctx.nav_state, vt).prevent_arming:
            out.append(
                Failure(
                    "Mode not suitable for arming",
                    arming_modes=self._modes(vt, "prevent_arming"),
                    severity=Severity.INFO,
                )
            )

        def add(modes: frozenset[int], message: str, severity: int) -> None:
            if modes:
                out.append(Failure(message, arming_modes=modes, run_modes=modes, severity=severity))

        add(
            self._modes(vt, "angular_velocity") if f.angular_velocity_invalid else frozenset(),
            _ESTIMATE_RULES[0][2],
            _ESTIMATE_RULES[0][3],
        )
        add(
            self._modes(vt, "attitude") if f.attitude_invalid else frozenset(),
            _ESTIMATE_RULES[1][2],
            _ESTIMATE_RULES[1][3],
        )
        local = set()
        if f.local_position_invalid:
            local |= self._modes(vt, "local_position")
        if f.local_position_invalid_relaxed:
            local |= self._modes(vt, "local_position_relaxed")
        add(frozenset(local), "Navigation error: No valid position estimate", Severity.ERROR)
        if f.global_position_invalid:
            add(
                self._modes(vt, "global_position", "global_position_relaxed"),
                "Navigation error: No valid global position estimate",
                Severity.ERROR,
            )
        for flag, fields, message, severity in _ESTIMATE_RULES[2:]:
            if getattr(f, flag):
                add(self._modes(vt, *fields), message, severity)
        if f.manual_control_signal_lost:
            severity = Severity.ERROR if int(ctx.param("COM_RC_IN_MODE")) == 4 else Severity.WARNING
            add(self._modes(vt, "manual_control"), "No manual control input", severity)
        nope = self._modes(vt, "not_possible")
        if nope:
            out.append(Failure("Mode not supported", run_modes=nope, severity=Severity.ERROR))
        return out
