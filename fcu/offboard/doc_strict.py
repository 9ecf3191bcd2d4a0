"""Doc-strict mode (``EMU_DOC_STRICT = 1``): the PX4 Offboard page's rules that the firmware does
not enforce, enforced, and every violation by the client reported.

Default (0) is the firmware's behaviour; nothing here acts then. The rules, as the page states
them (``shared/seed/000_c5e17442d7ef693e.txt``) and as enforced here:

``stream-before-offboard``
    "The stream must be sent for at least a second before PX4 will arm in offboard mode, or
    switch to offboard mode when flying" / "a continuous 2Hz proof of life". Enforced by the
    commander: arming in Offboard, switching to Offboard while armed, and the failsafe's return
    to Offboard need a setpoint stream that has run for more than 1 s with no gap above 0.5 s.
    Refused as PX4 refuses a missing signal (TEMPORARILY_REJECTED, "No offboard signal").
    A switch while disarmed stays accepted (the page scopes the rule to arming and flying).
``stream-rate``
    "If the rate falls below 2Hz while under external control PX4 will switch out of offboard
    mode after a timeout (COM_OF_LOSS_T)". Enforced by the commander: armed in Offboard, the
    signal is lost once the stream has been below 2 Hz (a gap above 0.5 s) for COM_OF_LOSS_T,
    besides the firmware's COM_OF_LOSS_T since the last setpoint. A 1.5 Hz stream therefore
    fails 1.5 s after it became slow. Reported at each slow gap while armed in Offboard.
``frame`` / ``type-mask`` / ``fw-type-mask``
    Documented coordinate frames, documented setpoint field combinations (copter) and the
    documented fixed-wing type_mask values (292, 4096, 8192, 12288, 16384). Checked by the
    MAVLink receiver, which classifies each setpoint with :func:`setpoint_violations` and
    reports with :func:`report_violation` (the message is still handled as the firmware does).
``fw setpoint types`` (executed, not violations)
    On a fixed wing the documented type_mask values 292 (glide), 4096 (takeoff), 8192 (land),
    12288 (loiter) and 16384 (idle) are *executed* as the page describes: the receiver publishes
    their meaning (:func:`publish_fw_setpoint_kind`, topic ``doc_strict_fw_setpoint``) and
    fw_pos_control flies them (glide: TECS airspeed priority without thrust; takeoff and land as
    its auto takeoff/landing; loiter: a NAV_LOITER_RAD circle centred on the setpoint; idle: zero
    throttle, zero roll and pitch), reporting each new one with a STATUSTEXT. In firmware mode
    they stay plain ignore bits (PX4's receiver does not interpret them).
``setpoint-outside-offboard``
    "Publish PX4 setpoint messages ONLY in Offboard mode" is the ROS 2 / uORB rule (external
    writers of trajectory_setpoint etc.). Over MAVLink the page asks for the opposite — stream
    *before* switching — so MAVLink setpoints outside Offboard are not violations. The rule is
    here for a future uXRCE/ROS 2 bridge; nothing raises it today.

Reporting: each occurrence is counted per rule; a STATUSTEXT WARNING goes out at the first
occurrence of a burst (occurrences of one rule less than :data:`BURST_QUIET_US` apart form a
burst); :meth:`DocStrictReporter.summary` gives the text the CLI prints at exit.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from fcu.bus import Bus, Topic
from fcu.msg.commands import Severity
from fcu.msg.position_setpoint import (
    SETPOINT_TYPE_IDLE,
    SETPOINT_TYPE_LAND,
    SETPOINT_TYPE_LOITER,
    SETPOINT_TYPE_POSITION,
    SETPOINT_TYPE_TAKEOFF,
)

STREAM_BEFORE_OFFBOARD = "stream-before-offboard"
STREAM_RATE = "stream-rate"
FRAME = "frame"
TYPE_MASK = "type-mask"
FW_TYPE_MASK = "fw-type-mask"
SETPOINT_OUTSIDE_OFFBOARD = "setpoint-outside-offboard"

RULES: dict[str, tuple[str, str]] = {
    STREAM_BEFORE_OFFBOARD: (
        "doc-strict: need >1 s of setpoints at >=2 Hz",
        "Offboard armed in / switched to without > 1 s of setpoints at >= 2 Hz",
    ),
    STREAM_RATE: ("doc-strict: setpoint stream below 2 Hz", "setpoint stream below 2 Hz in Offboard"),
    FRAME: ("doc-strict: undocumented coordinate frame", "setpoint in an undocumented coordinate frame"),
    TYPE_MASK: (
        "doc-strict: undocumented setpoint type_mask",
        "setpoint field combination not documented",
    ),
    FW_TYPE_MASK: (
        "doc-strict: undocumented fixed-wing type_mask",
        "fixed-wing type_mask not 292/4096/8192/12288/16384",
    ),
    SETPOINT_OUTSIDE_OFFBOARD: (
        "doc-strict: setpoint outside Offboard",
        "setpoint topic written outside Offboard (ROS 2 rule)",
    ),
}
"""rule → (STATUSTEXT ≤ 50 characters, summary description)."""

BURST_QUIET_US = 2_000_000
DOC_MAX_GAP_US = 500_000
"""2 Hz: the longest gap between setpoints of a conforming stream."""
DOC_MIN_STREAM_US = 1_000_000
"""The stream must have run longer than this before Offboard is entered."""


# --- violation topic (the receiver's hook) --------------------------------------------------------


@dataclass(slots=True)
class DocStrictViolation:
    """One violation seen by a module other than the commander (topic ``doc_strict_violation``).

    Attributes:
        timestamp_us: when it was seen.
        rule: one of the rule names in :data:`RULES`.
        detail: free text for the log/summary, e.g. ``"SET_POSITION_TARGET_LOCAL_NED frame 12"``.
    """

    timestamp_us: int
    rule: str
    detail: str = ""


doc_strict_violation: Topic[DocStrictViolation] = Topic(
    "doc_strict_violation", DocStrictViolation, queue_len=16
)


def report_violation(bus: Bus, now_us: int, rule: str, detail: str = "") -> None:
    """Hook for the MAVLink receiver (call only when EMU_DOC_STRICT = 1): the commander counts the
    violation and sends the STATUSTEXT. Raises ValueError for an unknown rule."""
    if rule not in RULES:
        raise ValueError(f"unknown doc-strict rule {rule!r}")
    bus.publish(doc_strict_violation, DocStrictViolation(now_us, rule, detail))


# --- receiver-side classification ----------------------------------------------------------------

SET_POSITION_TARGET_LOCAL_NED = "SET_POSITION_TARGET_LOCAL_NED"
SET_POSITION_TARGET_GLOBAL_INT = "SET_POSITION_TARGET_GLOBAL_INT"
SET_ATTITUDE_TARGET = "SET_ATTITUDE_TARGET"

_LOCAL_FRAMES = frozenset({1, 8})
_GLOBAL_FRAMES = frozenset({5, 6, 11})
_POS, _VEL, _ACC = 0b000000111, 0b000111000, 0b111000000
FORCE_SET = 512
FW_GLIDE = 292
FW_SETPOINT_TYPES = frozenset({4096, 8192, 12288, 16384})
_FW_TYPE_BITS = 0xF000


def _group(type_mask: int, bits: int) -> bool | None:
    """True = all three used, False = all ignored, None = partly (not documented)."""
    m = type_mask & bits
    if m == 0:
        return True
    if m == bits:
        return False
    return None


_MC_LOCAL_COMBOS = frozenset(
    {
        (True, False, False),
        (False, True, False),
        (False, False, True),
        (True, True, False),
        (True, True, True),
    }
)
_MC_GLOBAL_COMBOS = frozenset(
    {(True, False, False), (False, True, False), (False, False, True), (True, True, False)}
)


def setpoint_violations(
    message: str, frame: int, type_mask: int, fixed_wing: bool = False
) -> tuple[str, ...]:
    """The doc rules a setpoint message breaks (empty: documented use).

    Args:
        message: MAVLink message name (SET_POSITION_TARGET_LOCAL_NED, SET_POSITION_TARGET_GLOBAL_INT,
            SET_ATTITUDE_TARGET).
        frame: ``coordinate_frame`` (ignored for SET_ATTITUDE_TARGET).
        type_mask: the message's type_mask.
        fixed_wing: the vehicle is a fixed wing (or a VTOL in fixed-wing phase).
    """
    out: list[str] = []
    if message == SET_ATTITUDE_TARGET:
        attitude = not type_mask & 128
        rates = not type_mask & 0b111
        thrust = not type_mask & 64 or bool(type_mask & 32)
        if attitude == rates or not thrust:
            out.append(TYPE_MASK)
        return tuple(out)
    local = message == SET_POSITION_TARGET_LOCAL_NED
    if frame not in (_LOCAL_FRAMES if local else _GLOBAL_FRAMES):
        out.append(FRAME)
    if fixed_wing:
        kind = type_mask & _FW_TYPE_BITS
        if not (kind in FW_SETPOINT_TYPES or (local and type_mask == FW_GLIDE)):
            out.append(FW_TYPE_MASK)
        return tuple(out)
    combo = (_group(type_mask, _POS), _group(type_mask, _VEL), _group(type_mask, _ACC))
    if type_mask & FORCE_SET or combo not in (_MC_LOCAL_COMBOS if local else _MC_GLOBAL_COMBOS):
        out.append(TYPE_MASK)
    return tuple(out)


# --- fixed-wing setpoint types (executed in doc-strict mode) -------------------------------------

FW_KIND_NONE = -1
"""Not one of the documented fixed-wing setpoint types (the message is flown as the firmware does)."""
_FW_KIND_BY_BITS = {4096: SETPOINT_TYPE_TAKEOFF, 8192: SETPOINT_TYPE_LAND, 12288: SETPOINT_TYPE_LOITER,
                    16384: SETPOINT_TYPE_IDLE}


@dataclass(slots=True)
class DocStrictFwSetpoint:
    """The documented fixed-wing meaning of the last SET_POSITION_TARGET_* message (topic
    ``doc_strict_fw_setpoint``; published by the receiver in doc-strict mode on a fixed wing,
    stamped like the ``trajectory_setpoint`` it describes).

    Attributes:
        kind: ``SETPOINT_TYPE_*`` of :mod:`fcu.msg.position_setpoint` (POSITION for the glide
            setpoint 292, TAKEOFF 4096, LAND 8192, LOITER 12288, IDLE 16384), or FW_KIND_NONE.
        gliding: 292: TECS airspeed priority without thrust.
        type_mask: the message's type_mask (for the report).
    """

    timestamp_us: int
    kind: int = FW_KIND_NONE
    gliding: bool = False
    type_mask: int = 0


doc_strict_fw_setpoint: Topic[DocStrictFwSetpoint] = Topic("doc_strict_fw_setpoint", DocStrictFwSetpoint)


def fw_setpoint_kind(message: str, type_mask: int) -> tuple[int, bool]:
    """(kind, gliding) of a fixed-wing position setpoint as the Offboard page documents it:
    292 (LOCAL_NED only) glide, type bits 4096/8192/12288/16384 takeoff/land/loiter/idle."""
    if message == SET_POSITION_TARGET_LOCAL_NED and type_mask == FW_GLIDE:
        return SETPOINT_TYPE_POSITION, True
    if message in (SET_POSITION_TARGET_LOCAL_NED, SET_POSITION_TARGET_GLOBAL_INT):
        return _FW_KIND_BY_BITS.get(type_mask & _FW_TYPE_BITS, FW_KIND_NONE), False
    return FW_KIND_NONE, False


def publish_fw_setpoint_kind(bus: Bus, now_us: int, message: str, type_mask: int) -> None:
    """Hook for the MAVLink receiver (doc-strict, fixed wing): tell fw_pos_control what the
    setpoint stamped ``now_us`` means."""
    kind, gliding = fw_setpoint_kind(message, type_mask)
    bus.publish(doc_strict_fw_setpoint, DocStrictFwSetpoint(now_us, kind, gliding, type_mask))


# --- commander side: stream timing ---------------------------------------------------------------


class StreamMonitor:
    """Timing of the setpoint stream as the doc sees it (times in µs).

    Feed every new ``offboard_control_mode`` timestamp to :meth:`on_setpoint`.
    """

    def __init__(self) -> None:
        self.last_us = -1
        self.start_us = -1
        self.last_interval_us = 0
        self._slow_since_us: int | None = None

    def on_setpoint(self, stamp_us: int) -> bool:
        """Record one setpoint; True if it ended a gap longer than 2 Hz allows."""
        if stamp_us == self.last_us:
            return False
        slow = False
        if self.last_us < 0:
            self.start_us = stamp_us
        else:
            self.last_interval_us = stamp_us - self.last_us
            if self.last_interval_us > DOC_MAX_GAP_US:
                slow = True
                self.start_us = stamp_us
                if self._slow_since_us is None:
                    self._slow_since_us = self.last_us + DOC_MAX_GAP_US
            else:
                self._slow_since_us = None
        self.last_us = stamp_us
        return slow

    def below_2hz_for_us(self, now_us: int) -> int:
        """How long the stream has been below 2 Hz without a break (0 = at ≥ 2 Hz now)."""
        if self.last_us < 0:
            return 0
        if self._slow_since_us is not None:
            return max(0, now_us - self._slow_since_us)
        return max(0, now_us - (self.last_us + DOC_MAX_GAP_US))

    def ready(self, now_us: int) -> bool:
        """The stream has run for more than 1 s at ≥ 2 Hz up to ``now_us``."""
        return (
            self.last_us >= 0
            and self._slow_since_us is None
            and now_us - self.last_us <= DOC_MAX_GAP_US
            and now_us - self.start_us > DOC_MIN_STREAM_US
        )


# --- reporting ------------------------------------------------------------------------------------


@dataclass(slots=True)
class _RuleState:
    count: int = 0
    last_us: int = -(1 << 62)
    details: list[str] = field(default_factory=list)


class DocStrictReporter:
    """Counts violations by rule; new texts (``(text, severity)``) collect in ``texts``."""

    MAX_DETAILS = 5

    def __init__(self) -> None:
        self._rules: dict[str, _RuleState] = {}
        self.texts: list[tuple[str, int]] = []

    def report(self, rule: str, now_us: int, detail: str = "") -> None:
        """Count one violation of ``rule``; STATUSTEXT WARNING at the start of a burst."""
        if rule not in RULES:
            raise ValueError(f"unknown doc-strict rule {rule!r}")
        st = self._rules.setdefault(rule, _RuleState())
        if now_us - st.last_us >= BURST_QUIET_US:
            self.texts.append((RULES[rule][0], Severity.WARNING))
        st.count += 1
        st.last_us = now_us
        if detail and detail not in st.details and len(st.details) < self.MAX_DETAILS:
            st.details.append(detail)

    @property
    def counts(self) -> dict[str, int]:
        """Violations so far by rule (rules never violated are absent)."""
        return {r: s.count for r, s in self._rules.items()}

    @property
    def total(self) -> int:
        return sum(s.count for s in self._rules.values())

    def summary(self) -> str:
        """Text for the end of a run, one line per violated rule."""
        if not self._rules:
            return "doc-strict: no violations of the PX4 Offboard documentation"
        lines = [f"doc-strict: {self.total} violation(s) of the PX4 Offboard documentation"]
        for rule in RULES:
            st = self._rules.get(rule)
            if st is None:
                continue
            extra = f" ({'; '.join(st.details)})" if st.details else ""
            lines.append(f"  {rule}: {st.count} - {RULES[rule][1]}{extra}")
        return "\n".join(lines)


__all__ = [
    "DOC_MAX_GAP_US",
    "DOC_MIN_STREAM_US",
    "FRAME",
    "FW_KIND_NONE",
    "FW_TYPE_MASK",
    "RULES",
    "SETPOINT_OUTSIDE_OFFBOARD",
    "STREAM_BEFORE_OFFBOARD",
    "STREAM_RATE",
    "TYPE_MASK",
    "DocStrictReporter",
    "DocStrictFwSetpoint",
    "DocStrictViolation",
    "StreamMonitor",
    "doc_strict_fw_setpoint",
    "doc_strict_violation",
    "fw_setpoint_kind",
    "publish_fw_setpoint_kind",
    "report_violation",
    "setpoint_violations",
]
