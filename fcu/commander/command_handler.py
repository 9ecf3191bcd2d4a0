"""vehicle_command → vehicle_command_ack, as PX4's ``Commander::handle_command``.

The handler decides; the :class:`CommandTarget` (the commander core) executes arm/disarm/mode
changes. The ACK goes back to the command's source system/component. Commands answered by the
MAVLink module itself (REQUEST_MESSAGE, SET/GET_MESSAGE_INTERVAL, capabilities, protocol
version, home position, flight and storage information) are ignored here without an ACK; any
other command this handler does not know gets UNSUPPORTED.

NaN parameters from MAVSDK are normal. Integer parameters are decoded as PX4's C casts do:
``lroundf`` of NaN/inf gives 0 after the narrowing cast, so a NaN ARM_DISARM param1 means
"disarm"; ``(uint8_t)`` of a mode number keeps the low byte (NaN → 0).
"""

from __future__ import annotations

import math
from typing import Protocol

from fcu.commander.arm_state import TransitionResult
from fcu.msg.commands import Severity, VehicleCmdResult, VehicleCommand, VehicleCommandAck
from fcu.msg.status import VEHICLE_TYPE_FIXED_WING, ArmDisarmReason, NavState

CMD_NAV_RETURN_TO_LAUNCH = 20
CMD_NAV_LAND = 21
CMD_NAV_TAKEOFF = 22
CMD_NAV_PRECLAND = 23
CMD_DO_ORBIT = 34
CMD_DO_SET_MODE = 176
CMD_DO_SET_HOME = 179
CMD_DO_FLIGHTTERMINATION = 185
CMD_DO_CHANGE_ALTITUDE = 186
CMD_DO_REPOSITION = 192
CMD_PREFLIGHT_REBOOT_SHUTDOWN = 246
CMD_DO_SET_STANDARD_MODE = 262
CMD_MISSION_START = 300
CMD_COMPONENT_ARM_DISARM = 400
CMD_RUN_PREARM_CHECKS = 401

CMD_DO_SET_ACTUATOR = 187

ANSWERED_BY_MAVLINK: frozenset[int] = frozenset({512, 511, 510, 520, 519, 410, 528, 525})
"""Commands the MAVLink module answers itself; never ACKed by the commander."""
CMD_DO_CHANGE_SPEED = 178
CMD_DO_SET_MISSION_CURRENT = 224
CMD_INJECT_FAILURE = 420
ANSWERED_ELSEWHERE: frozenset[int] = frozenset({CMD_DO_CHANGE_SPEED, CMD_DO_SET_MISSION_CURRENT,
                                                CMD_INJECT_FAILURE})
"""Commands another module answers: DO_CHANGE_SPEED, DO_SET_MISSION_CURRENT the navigator; INJECT_FAILURE the
MAVLink receiver (DENIED while SYS_FAILURE_EN = 0), then the failure injector / simulator."""

FORCE_MAGIC = 21196
COMP_ID_MISSIONPLANNER = 190

CUSTOM_MODE_ENABLED = 1
MODE_FLAG_AUTO = 4
MODE_FLAG_GUIDED = 8
MODE_FLAG_STABILIZE = 16
MODE_FLAG_MANUAL_INPUT = 64

_MAIN_MODES: dict[int, int] = {
    1: NavState.MANUAL,
    2: NavState.ALTCTL,
    5: NavState.ACRO,
    6: NavState.OFFBOARD,
    7: NavState.STAB,
}
_AUTO_SUB_MODES: dict[int, int] = {
    2: NavState.AUTO_TAKEOFF,
    3: NavState.AUTO_LOITER,
    4: NavState.AUTO_MISSION,
    5: NavState.AUTO_RTL,
    6: NavState.AUTO_LAND,
    8: NavState.AUTO_FOLLOW_TARGET,
    9: NavState.AUTO_PRECLAND,
}
_STANDARD_MODES: dict[int, int] = {
    1: NavState.POSCTL,
    2: NavState.ORBIT,
    4: NavState.ALTCTL,
    5: NavState.AUTO_RTL,
    6: NavState.AUTO_MISSION,
    7: NavState.AUTO_LAND,
    8: NavState.AUTO_TAKEOFF,
}

NAV_STATE_NAMES: dict[int, str] = {
    NavState.MANUAL: "Manual",
    NavState.ALTCTL: "Altitude",
    NavState.POSCTL: "Position",
    NavState.AUTO_MISSION: "Mission",
    NavState.AUTO_LOITER: "Hold",
    NavState.AUTO_RTL: "Return",
    NavState.POSITION_SLOW: "Position Slow",
    NavState.ACRO: "Acro",
    NavState.DESCEND: "Descend",
    NavState.TERMINATION: "Termination",
    NavState.OFFBOARD: "Offboard",
    NavState.STAB: "Stabilized",
    NavState.AUTO_TAKEOFF: "Takeoff",
    NavState.AUTO_LAND: "Land",
    NavState.AUTO_FOLLOW_TARGET: "Follow Target",
    NavState.AUTO_PRECLAND: "Precision Land",
    NavState.ORBIT: "Orbit",
    NavState.AUTO_VTOL_TAKEOFF: "VTOL Takeoff",
}


def c_lround_int(x: float, bits: int) -> int:
    """``static_cast<intN_t>(lroundf(x))``: NaN/inf → 0, half away from zero, two's-complement wrap."""
    if not math.isfinite(x):
        return 0
    v = int(math.floor(abs(x) + 0.5)) * (1 if x >= 0 else -1)
    m = 1 << bits
    v &= m - 1
    return v - m if v >= m // 2 else v


def c_u8(x: float) -> int:
    """``(uint8_t)x`` for a float holding a mode number (truncation, low byte; NaN/inf → 0)."""
    if not math.isfinite(x):
        return 0
    return int(x) & 0xFF


def c_u32(x: float) -> int:
    if not math.isfinite(x):
        return 0
    return int(x) & 0xFFFFFFFF


class CommandTarget(Protocol):
    """What the handler needs from the commander core."""

    system_id: int
    component_id: int
    vehicle_type: int
    """VEHICLE_TYPE_* (fcu.msg.status) of the airframe's MAV_TYPE."""

    @property
    def armed(self) -> bool: ...

    def arm(self, now_us: int, reason: int, run_checks: bool) -> TransitionResult: ...

    def disarm(self, now_us: int, reason: int, forced: bool) -> TransitionResult: ...

    def request_mode(self, nav_state: int) -> bool:
        """User-intention change; True if accepted."""
        ...

    def reject_mode(self, now_us: int, nav_state: int) -> None:
        """ "Switching to <mode> is currently not available" (rate limited)."""
        ...

    def run_prearm_checks(self, now_us: int) -> None: ...

    def set_home_current(self, now_us: int) -> bool: ...

    def set_home(self, now_us: int, lat: float, lon: float, alt: float, yaw: float) -> bool: ...

    def param(self, name: str) -> float | int: ...

    def log(self, text: str, severity: int) -> None: ...

    def mission_state(self) -> tuple[bool, int]:
        """(a valid mission is loaded, its item count) from the navigator's mission_result."""
        ...


class CommandHandler:
    """Decides each command's result. ``handle`` returns the ACK to publish, or None for no ACK."""

    def __init__(self, target: CommandTarget) -> None:
        self._t = target

    def handle(self, now_us: int, cmd: VehicleCommand) -> VehicleCommandAck | None:
        t = self._t
        if (cmd.target_system not in (t.system_id, 0)) or (cmd.target_component not in (t.component_id, 0)):
            return None
        if cmd.command in ANSWERED_BY_MAVLINK or cmd.command in ANSWERED_ELSEWHERE:
            return None
        fn = _HANDLERS.get(cmd.command)
        result = VehicleCmdResult.UNSUPPORTED if fn is None else fn(self, now_us, cmd)
        if result is None:
            return None
        return VehicleCommandAck(
            timestamp_us=now_us,
            command=cmd.command,
            result=int(result),
            target_system=cmd.source_system,
            target_component=cmd.source_component,
            from_external=cmd.from_external,
        )

    # -- handlers ---------------------------------------------------------------------
    def _mode_change(self, now_us: int, nav_state: int, always_report: bool = True) -> VehicleCmdResult:
        if self._t.request_mode(nav_state):
            return VehicleCmdResult.ACCEPTED
        if always_report:
            self._t.reject_mode(now_us, nav_state)
        return VehicleCmdResult.TEMPORARILY_REJECTED

    def _do_set_mode(self, now_us: int, cmd: VehicleCommand) -> VehicleCmdResult:
        base, main, sub = c_u8(cmd.param1), c_u8(cmd.param2), c_u8(cmd.param3)
        desired: int | None = None
        if base & CUSTOM_MODE_ENABLED:
            if main in _MAIN_MODES:
                desired = _MAIN_MODES[main]
            elif main == 3:
                desired = NavState.POSITION_SLOW if sub == 2 else NavState.POSCTL
            elif main == 4:
                if sub == 0:
                    desired = NavState.AUTO_MISSION
                elif sub in _AUTO_SUB_MODES:
                    desired = _AUTO_SUB_MODES[sub]
                else:
                    self._t.log("Unsupported auto mode", Severity.CRITICAL)
                    return VehicleCmdResult.TEMPORARILY_REJECTED
        elif base & MODE_FLAG_AUTO:
            desired = NavState.AUTO_MISSION
        elif base & MODE_FLAG_MANUAL_INPUT:
            if base & MODE_FLAG_GUIDED:
                desired = NavState.POSCTL
            elif base & MODE_FLAG_STABILIZE:
                desired = NavState.STAB
            else:
                desired = NavState.MANUAL
        if desired is None:
            return VehicleCmdResult.ACCEPTED
        report = cmd.from_external and cmd.source_component == COMP_ID_MISSIONPLANNER
        return self._mode_change(now_us, desired, always_report=report)

    def _do_set_standard_mode(self, now_us: int, cmd: VehicleCommand) -> VehicleCmdResult:
        desired = _STANDARD_MODES.get(c_u8(cmd.param1)) if math.isfinite(cmd.param1) else None
        if desired is None:
            return VehicleCmdResult.FAILED
        return self._mode_change(now_us, desired)

    def _arm_disarm(self, now_us: int, cmd: VehicleCommand) -> VehicleCmdResult | None:
        action = c_lround_int(cmd.param1, 8)
        if action not in (0, 1):
            self._t.log(f"Unsupported ARM_DISARM param: {cmd.param1:.3f}", Severity.CRITICAL)
            return None
        forced = c_lround_int(cmd.param2, 32) == FORCE_MAGIC
        reason = ArmDisarmReason.COMMAND_EXTERNAL if cmd.from_external else ArmDisarmReason.COMMAND_INTERNAL
        if action == 1:
            res = self._t.arm(now_us, reason, run_checks=cmd.from_external or not forced)
        else:
            res = self._t.disarm(now_us, reason, forced=forced)
        return (
            VehicleCmdResult.TEMPORARILY_REJECTED
            if res == TransitionResult.DENIED
            else VehicleCmdResult.ACCEPTED
        )

    def _takeoff(self, now_us: int, cmd: VehicleCommand) -> VehicleCmdResult:
        return self._mode_change(now_us, NavState.AUTO_TAKEOFF)

    def _land(self, now_us: int, cmd: VehicleCommand) -> VehicleCmdResult:
        r = self._mode_change(now_us, NavState.AUTO_LAND)
        if r == VehicleCmdResult.ACCEPTED:
            self._t.log("Landing at current position", Severity.INFO)
        return r

    def _precland(self, now_us: int, cmd: VehicleCommand) -> VehicleCmdResult:
        r = self._mode_change(now_us, NavState.AUTO_PRECLAND)
        if r == VehicleCmdResult.ACCEPTED:
            self._t.log("Precision landing", Severity.INFO)
        return r

    def _rtl(self, now_us: int, cmd: VehicleCommand) -> VehicleCmdResult:
        r = self._mode_change(now_us, NavState.AUTO_RTL)
        if r == VehicleCmdResult.ACCEPTED:
            self._t.log("Returning to launch", Severity.INFO)
        return r

    def _reposition(self, now_us: int, cmd: VehicleCommand) -> VehicleCmdResult:
        flags = c_u32(cmd.param2)
        if (flags & 1) == 0 or (flags & ~1) != 0:
            return VehicleCmdResult.UNSUPPORTED
        return self._mode_change(now_us, NavState.AUTO_LOITER)

    def _change_altitude(self, now_us: int, cmd: VehicleCommand) -> VehicleCmdResult:
        """Hold; the navigator part (the new altitude) is flight_mode_manager's."""
        return self._mode_change(now_us, NavState.AUTO_LOITER)

    def _orbit(self, now_us: int, cmd: VehicleCommand) -> VehicleCmdResult:
        """PX4 switches a multicopter to the Orbit mode, whose flight task takes the parameters,
        and a fixed wing to Hold, whose loiter the navigator moves to the orbit's centre and
        radius (PX4's commander: a fixed wing's orbit is its loiter)."""
        if self._t.vehicle_type == VEHICLE_TYPE_FIXED_WING:
            return self._mode_change(now_us, NavState.AUTO_LOITER)
        return self._mode_change(now_us, NavState.ORBIT)

    def _termination(self, now_us: int, cmd: VehicleCommand) -> VehicleCmdResult:
        if not cmd.param1 > 0.5 or not self._t.armed:
            return VehicleCmdResult.DENIED
        ok = self._t.request_mode(NavState.TERMINATION)
        return VehicleCmdResult.ACCEPTED if ok else VehicleCmdResult.TEMPORARILY_REJECTED

    def _set_home(self, now_us: int, cmd: VehicleCommand) -> VehicleCmdResult:
        if not int(self._t.param("COM_HOME_EN")):
            return VehicleCmdResult.DENIED
        if cmd.param1 > 0.5:
            ok = self._t.set_home_current(now_us)
            return VehicleCmdResult.ACCEPTED if ok else VehicleCmdResult.TEMPORARILY_REJECTED
        lat, lon, alt = cmd.param5, cmd.param6, cmd.param7
        if not (math.isfinite(lat) and math.isfinite(lon) and math.isfinite(alt)):
            return VehicleCmdResult.DENIED
        yaw = math.radians(cmd.param4) % (2 * math.pi) if math.isfinite(cmd.param4) else math.nan
        ok = self._t.set_home(now_us, lat, lon, alt, yaw)
        return VehicleCmdResult.ACCEPTED if ok else VehicleCmdResult.TEMPORARILY_REJECTED

    def _mission_start(self, now_us: int, cmd: VehicleCommand) -> VehicleCmdResult:
        """PX4: with a valid mission and param1 (first item) in [−1, count): switch to Mission
        and arm → ACCEPTED, else TEMPORARILY_REJECTED ("Switching to Mission is currently not
        available"); a NaN / out-of-range param1 → DENIED; no valid mission → DENIED, "Mission
        start denied! No valid mission". The navigator takes param1 as the current item."""
        valid, total = self._t.mission_state()
        if not valid:
            self._t.log("Mission start denied! No valid mission", Severity.CRITICAL)
            return VehicleCmdResult.DENIED
        if not (math.isfinite(cmd.param1) and -1 <= cmd.param1 < total):
            return VehicleCmdResult.DENIED
        reason = ArmDisarmReason.MISSION_START
        if self._t.request_mode(NavState.AUTO_MISSION) and \
                self._t.arm(now_us, reason, run_checks=True) != TransitionResult.DENIED:
            return VehicleCmdResult.ACCEPTED
        self._t.reject_mode(now_us, NavState.AUTO_MISSION)
        return VehicleCmdResult.TEMPORARILY_REJECTED

    def _reboot(self, now_us: int, cmd: VehicleCommand) -> VehicleCmdResult:
        p1 = int(cmd.param1) if math.isfinite(cmd.param1) else 0
        return VehicleCmdResult.ACCEPTED if p1 == 0 else VehicleCmdResult.DENIED

    def _prearm(self, now_us: int, cmd: VehicleCommand) -> VehicleCmdResult:
        self._t.run_prearm_checks(now_us)
        return VehicleCmdResult.ACCEPTED

    def _set_actuator(self, now_us: int, cmd: VehicleCommand) -> VehicleCmdResult:
        """DO_SET_ACTUATOR: the output module drives functions 301-306 from the command itself;
        the newest PX4 commander acknowledges it (MAVSDK's set_actuator waits for that ACK)."""
        return VehicleCmdResult.ACCEPTED


_HANDLERS = {
    CMD_DO_SET_MODE: CommandHandler._do_set_mode,
    CMD_DO_SET_STANDARD_MODE: CommandHandler._do_set_standard_mode,
    CMD_COMPONENT_ARM_DISARM: CommandHandler._arm_disarm,
    CMD_NAV_TAKEOFF: CommandHandler._takeoff,
    CMD_NAV_LAND: CommandHandler._land,
    CMD_NAV_PRECLAND: CommandHandler._precland,
    CMD_NAV_RETURN_TO_LAUNCH: CommandHandler._rtl,
    CMD_DO_REPOSITION: CommandHandler._reposition,
    CMD_DO_CHANGE_ALTITUDE: CommandHandler._change_altitude,
    CMD_DO_ORBIT: CommandHandler._orbit,
    CMD_DO_FLIGHTTERMINATION: CommandHandler._termination,
    CMD_DO_SET_HOME: CommandHandler._set_home,
    CMD_MISSION_START: CommandHandler._mission_start,
    CMD_PREFLIGHT_REBOOT_SHUTDOWN: CommandHandler._reboot,
    CMD_RUN_PREARM_CHECKS: CommandHandler._prearm,
    CMD_DO_SET_ACTUATOR: CommandHandler._set_actuator,
}
