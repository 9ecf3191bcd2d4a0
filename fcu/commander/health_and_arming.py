"""Runs the health & arming checks and answers "can arm in mode X?" / "can mode X run?"
(PX4 ``HealthAndArmingChecks/HealthAndArmingChecks.cpp``)."""

from __future__ import annotations

from collections.abc import Callable

from fcu.commander.checks import CheckContext, CheckInputs, Failure, HealthCheck, default_checks
from fcu.commander.flags import FailsafeFlags
from fcu.commander.mode_requirements import mode_prevents_arming
from fcu.msg.status import VEHICLE_TYPE_ROTARY_WING


class HealthAndArmingChecks:
    """Keeps the last check results.

    Args:
        param: parameter lookup by name.
        checks: the check list (default: :func:`fcu.commander.checks.default_checks`).
    """

    def __init__(self, param: Callable[[str], float | int], checks: list[HealthCheck] | None = None) -> None:
        self._param = param
        self.checks = default_checks() if checks is None else checks
        self.flags = FailsafeFlags()
        self.failures: list[Failure] = []
        self._no_arm: frozenset[int] = frozenset()
        self._no_run: frozenset[int] = frozenset()
        self.ran = False
        self._key: tuple[int, ...] = ()

    def update(
        self,
        now_us: int,
        armed: bool,
        nav_state: int,
        inputs: CheckInputs,
        vehicle_type: int = VEHICLE_TYPE_ROTARY_WING,
    ) -> None:
        """Run every check once (PX4 runs this at 10 Hz and on changes).

        ``flags`` is replaced by a new object only when a flag changed, so a reader can tell
        "new results" by identity.
        """
        flags = FailsafeFlags()
        ctx = CheckContext(now_us, armed, nav_state, self._param, inputs, flags, vehicle_type)
        failures: list[Failure] = []
        for c in self.checks:
            failures.extend(c.check(ctx))
        key = tuple(map(id, failures))
        if key != self._key:
            no_arm: set[int] = set()
            no_run: set[int] = set()
            for fl in failures:
                no_arm |= fl.arming_modes
                no_run |= fl.run_modes
            self._no_arm, self._no_run = frozenset(no_arm), frozenset(no_run)
            self._key = key
        if flags != self.flags:
            self.flags = flags
        self.failures = failures
        self.ran = True

    def can_arm(self, nav_state: int) -> bool:
        return self.ran and int(nav_state) not in self._no_arm

    def can_run(self, nav_state: int) -> bool:
        return self.ran and int(nav_state) not in self._no_run

    @staticmethod
    def mode_prevents_arming(nav_state: int) -> bool:
        return mode_prevents_arming(nav_state)

    def failures_for(self, nav_state: int) -> list[Failure]:
        """The failures that block arming in ``nav_state`` (the health messages of a denial)."""
        ns = int(nav_state)
        return [f for f in self.failures if ns in f.arming_modes or ns in f.run_modes]
