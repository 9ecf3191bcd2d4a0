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
    """Failure objects are built once per (vehicle type, message) and reused, so a check cycle
    allocates nothing when the health state does not change."""

    def __init__(self) -> None:
        self._cache: dict[tuple[int, tuple[str, ...]], frozenset[int]] = {}
        self._failures: dict[tuple[int, str, int, bool], Failure | None] = {}

    def _modes(self, vehicle_type: int, *fields: str) -> frozenset[int]:
        key = (vehicle_type, fields)
        m = self._cache.get(key)
        if m is None:
            m = self._cache[key] = _modes_needing(vehicle_type, *fields)
        return m

    def _failure(
        self, vt: int, message: str, severity: int, fields: tuple[str, ...], run: bool = True
    ) -> Failure | None:
        key = (vt, message, severity, run)
        if key in self._failures:
            return self._failures[key]
        modes = self._modes(vt, *fields)
        f = None
        if modes:
            f = Failure(
                message, arming_modes=modes, run_modes=modes if run else frozenset(), severity=severity
            )
        self._failures[key] = f
        return f

    def check(self, ctx: CheckContext) -> list[Failure]:
        f, vt = ctx.flags, ctx.vehicle_type
        out: list[Failure] = []
        get = self._failure
        if not ctx.armed and requirements_for(ctx.nav_state, vt).prevent_arming:
            x = get(vt, "Mode not suitable for arming", Severity.INFO, ("prevent_arming",), run=False)
            if x is not None:
                out.append(x)
        picks: list[Failure | None] = []
        if f.angular_velocity_invalid:
            picks.append(get(vt, _ESTIMATE_RULES[0][2], _ESTIMATE_RULES[0][3], _ESTIMATE_RULES[0][1]))
        if f.attitude_invalid:
            picks.append(get(vt, _ESTIMATE_RULES[1][2], _ESTIMATE_RULES[1][3], _ESTIMATE_RULES[1][1]))
        pos_fields = ()
        if f.local_position_invalid:
            pos_fields += ("local_position",)
        if f.local_position_invalid_relaxed:
            pos_fields += ("local_position_relaxed",)
        if pos_fields:
            picks.append(get(vt, "Navigation error: No valid position estimate", Severity.ERROR, pos_fields))
        if f.global_position_invalid:
            picks.append(
                get(
                    vt,
                    "Navigation error: No valid global position estimate",
                    Severity.ERROR,
                    ("global_position", "global_position_relaxed"),
                )
            )
        for flag, fields, message, severity in _ESTIMATE_RULES[2:]:
            if getattr(f, flag):
                picks.append(get(vt, message, severity, fields))
        if f.manual_control_signal_lost:
            severity = Severity.ERROR if int(ctx.param("COM_RC_IN_MODE")) == 4 else Severity.WARNING
            picks.append(get(vt, "No manual control input", severity, ("manual_control",)))
        out.extend(x for x in picks if x is not None)
        nope = self._modes(vt, "not_possible")
        if nope:
            key = (vt, "Mode not supported", Severity.ERROR, True)
            x = self._failures.get(key)
            if x is None:
                x = self._failures[key] = Failure(
                    "Mode not supported", run_modes=nope, severity=Severity.ERROR
                )
            out.append(x)
        return out
