"""Arming state machine (PX4 ``Commander::arm`` / ``Commander::disarm``).

Pure decisions: the caller passes what the decision depends on and gets a result plus the
operator texts (PX4's exact strings) to publish. ``TransitionResult.DENIED`` maps to
MAV_RESULT TEMPORARILY_REJECTED, ``CHANGED`` / ``NOT_CHANGED`` to ACCEPTED.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from fcu.msg.commands import Severity
from fcu.msg.status import VEHICLE_TYPE_ROTARY_WING, VEHICLE_TYPE_ROVER, ArmDisarmReason, ArmingState

FAILSAFE_REASON = 15
"""PX4 ``arm_disarm_reason_t::failsafe`` (not in fcu.msg.status.ArmDisarmReason)."""

REASON_TEXT: dict[int, str] = {
    ArmDisarmReason.TRANSITION_TO_STANDBY: "",
    ArmDisarmReason.RC_STICK: "RC",
    ArmDisarmReason.RC_SWITCH: "RC (switch)",
    ArmDisarmReason.COMMAND_INTERNAL: "internal command",
    ArmDisarmReason.COMMAND_EXTERNAL: "external command",
    ArmDisarmReason.MISSION_START: "mission start",
    ArmDisarmReason.AUTO_DISARM_LAND: "landing",
    ArmDisarmReason.AUTO_DISARM_PREFLIGHT: "auto preflight disarming",
    ArmDisarmReason.KILL_SWITCH: "kill-switch",
    ArmDisarmReason.LOCKDOWN: "lockdown",
    ArmDisarmReason.FAILURE_DETECTOR: "failure detector",
    ArmDisarmReason.SHUTDOWN: "shutdown request",
    ArmDisarmReason.UNIT_TEST: "unit tests",
    14: "RC (button)",
    FAILSAFE_REASON: "failsafe",
}

RC_REASONS = frozenset({ArmDisarmReason.RC_STICK, ArmDisarmReason.RC_SWITCH, 14})


class TransitionResult(Enum):
    CHANGED = 0
    NOT_CHANGED = 1
    DENIED = 2


@dataclass(slots=True)
class ArmConditions:
    """Inputs of an arming decision.

    Attributes:
        checks_pass: health & arming checks pass for the current nav state.
        manual_mode / climb_rate_mode: vehicle_control_mode manual / climb-rate flags.
        manual_control_present: a valid manual control input exists.
        throttle_above_center / throttle_low: last stick throttle > 0.2 / < -0.8.
    """

    checks_pass: bool
    manual_mode: bool = False
    climb_rate_mode: bool = False
    manual_control_present: bool = False
    throttle_above_center: bool = False
    throttle_low: bool = True
    calibrating: bool = False
    vehicle_type: int = VEHICLE_TYPE_ROTARY_WING


@dataclass(slots=True)
class ArmStateMachine:
    """Arming state plus armed/takeoff bookkeeping. Texts produced go to ``texts``."""

    arming_state: int = ArmingState.DISARMED
    armed_time_us: int = 0
    takeoff_time_us: int = 0
    latest_arming_reason: int = 0
    latest_disarming_reason: int = 0
    have_taken_off_since_arming: bool = False
    texts: list[tuple[str, int]] = field(default_factory=list)

    @property
    def armed(self) -> bool:
        return self.arming_state == ArmingState.ARMED

    def arm(self, now_us: int, reason: int, run_checks: bool, cond: ArmConditions) -> TransitionResult:
        if self.armed:
            return TransitionResult.NOT_CHANGED
        if cond.calibrating:
            return self._deny("Arming denied: calibrating")
        if run_checks:
            if cond.manual_mode:
                if cond.climb_rate_mode and cond.manual_control_present and cond.throttle_above_center:
                    return self._deny("Arming denied: throttle above center")
                if (
                    not cond.climb_rate_mode
                    and cond.manual_control_present
                    and not cond.throttle_low
                    and cond.vehicle_type != VEHICLE_TYPE_ROVER
                ):
                    return self._deny("Arming denied: high throttle")
            elif reason in RC_REASONS:
                return self._deny("Arming denied: switch to manual mode first")
            if not cond.checks_pass:
                return self._deny("Arming denied: Resolve system health failures first")
        self.arming_state = ArmingState.ARMED
        self.armed_time_us = now_us
        self.latest_arming_reason = int(reason)
        self.texts.append((f"Armed by {REASON_TEXT.get(int(reason), '')}", Severity.INFO))
        return TransitionResult.CHANGED

    def disarm(
        self,
        now_us: int,
        reason: int,
        forced: bool,
        landed: bool,
        manual_thrust_mode: bool = False,
        vehicle_type: int = VEHICLE_TYPE_ROTARY_WING,
        disarm_man: bool = True,
    ) -> TransitionResult:
        """``landed`` = land detector landed or maybe_landed; ``manual_thrust_mode`` = manual
        control without climb-rate control (a multicopter may then be disarmed from RC in air
        when ``disarm_man``, PX4's COM_DISARM_MAN)."""
        if not self.armed:
            return TransitionResult.NOT_CHANGED
        if not forced:
            ok = landed or vehicle_type == VEHICLE_TYPE_ROVER
            mc_manual = vehicle_type == VEHICLE_TYPE_ROTARY_WING and manual_thrust_mode and disarm_man
            if not ok and not (mc_manual and reason in RC_REASONS):
                if reason != ArmDisarmReason.RC_STICK:
                    self.texts.append(("Disarming denied: not landed", Severity.CRITICAL))
                return TransitionResult.DENIED
        self.arming_state = ArmingState.DISARMED
        self.armed_time_us = 0
        self.takeoff_time_us = 0
        self.latest_disarming_reason = int(reason)
        self.have_taken_off_since_arming = False
        self.texts.append((f"Disarmed by {REASON_TEXT.get(int(reason), '')}", Severity.INFO))
        return TransitionResult.CHANGED

    def _deny(self, text: str) -> TransitionResult:
        self.texts.append((text, Severity.CRITICAL))
        return TransitionResult.DENIED
