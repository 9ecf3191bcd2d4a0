"""Commander outputs: ``vehicle_status``, ``vehicle_control_mode``, ``home_position``,
``vehicle_land_detected`` (PX4 ``msg/VehicleStatus.msg`` etc.)."""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum


class ArmingState(IntEnum):
    DISARMED = 1
    ARMED = 2


class NavState(IntEnum):
    """PX4 ``vehicle_status.nav_state`` values (NAVIGATION_STATE_*)."""

    MANUAL = 0
    ALTCTL = 1
    POSCTL = 2
    AUTO_MISSION = 3
    AUTO_LOITER = 4
    AUTO_RTL = 5
    POSITION_SLOW = 6
    ACRO = 10
    DESCEND = 12
    TERMINATION = 13
    OFFBOARD = 14
    STAB = 15
    AUTO_TAKEOFF = 17
    AUTO_LAND = 18
    AUTO_FOLLOW_TARGET = 19
    AUTO_PRECLAND = 20
    ORBIT = 21
    AUTO_VTOL_TAKEOFF = 22


class ArmDisarmReason(IntEnum):
    """PX4 ``vehicle_status.ARM_DISARM_REASON_*``."""

    TRANSITION_TO_STANDBY = 0
    RC_STICK = 1
    RC_SWITCH = 2
    COMMAND_INTERNAL = 3
    COMMAND_EXTERNAL = 4
    MISSION_START = 5
    SAFETY_BUTTON = 6
    AUTO_DISARM_LAND = 7
    AUTO_DISARM_PREFLIGHT = 8
    KILL_SWITCH = 9
    LOCKDOWN = 10
    FAILURE_DETECTOR = 11
    SHUTDOWN = 12
    UNIT_TEST = 13


VEHICLE_TYPE_ROTARY_WING = 1
VEHICLE_TYPE_FIXED_WING = 2
VEHICLE_TYPE_ROVER = 3


@dataclass(slots=True)
class VehicleStatus:
    """System state published by the commander (topic ``vehicle_status``).

    Attributes:
        nav_state: the active mode (NavState); during a failsafe, the failsafe's mode.
        nav_state_user_intention: the mode the user selected.
        failsafe: a failsafe action (Warn included) is active.
        system_type: MAVLink MAV_TYPE (2 = quadrotor).
        armed_time_us / takeoff_time_us: 0 when not armed / not taken off.
        pre_flight_checks_pass: arming checks pass for the current mode.
    """

    timestamp_us: int
    arming_state: int = ArmingState.DISARMED
    nav_state: int = NavState.AUTO_LOITER
    nav_state_user_intention: int = NavState.AUTO_LOITER
    nav_state_timestamp_us: int = 0
    armed_time_us: int = 0
    takeoff_time_us: int = 0
    latest_arming_reason: int = 0
    latest_disarming_reason: int = 0
    failsafe: bool = False
    failsafe_and_user_took_over: bool = False
    gcs_connection_lost: bool = False
    rc_signal_lost: bool = True
    vehicle_type: int = VEHICLE_TYPE_ROTARY_WING
    is_vtol: bool = False
    system_type: int = 2
    system_id: int = 1
    component_id: int = 1
    pre_flight_checks_pass: bool = False
    hil_state: int = 0

    @property
    def armed(self) -> bool:
        return self.arming_state == ArmingState.ARMED


@dataclass(slots=True)
class VehicleControlMode:
    """Which controllers run (topic ``vehicle_control_mode``), derived by the commander from
    nav_state and, in Offboard, from offboard_control_mode."""

    timestamp_us: int
    flag_armed: bool = False
    flag_multicopter_position_control_enabled: bool = False
    flag_control_manual_enabled: bool = False
    flag_control_auto_enabled: bool = False
    flag_control_offboard_enabled: bool = False
    flag_control_position_enabled: bool = False
    flag_control_velocity_enabled: bool = False
    flag_control_altitude_enabled: bool = False
    flag_control_climb_rate_enabled: bool = False
    flag_control_acceleration_enabled: bool = False
    flag_control_attitude_enabled: bool = False
    flag_control_rates_enabled: bool = False
    flag_control_allocation_enabled: bool = True
    flag_control_termination_enabled: bool = False


@dataclass(slots=True)
class HomePosition:
    """Home (topic ``home_position``): lat/lon deg, alt m AMSL, x/y/z m local NED, yaw rad."""

    timestamp_us: int
    lat: float = 0.0
    lon: float = 0.0
    alt: float = 0.0
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    yaw: float = 0.0
    valid_alt: bool = False
    valid_hpos: bool = False
    valid_lpos: bool = False
    manual_home: bool = False


@dataclass(slots=True)
class VehicleLandDetected:
    """Land detector output (topic ``vehicle_land_detected``), PX4's three stages:
    ground_contact → maybe_landed → landed."""

    timestamp_us: int
    landed: bool = True
    maybe_landed: bool = True
    ground_contact: bool = True
    freefall: bool = False
    at_rest: bool = True
    in_ground_effect: bool = False
    in_descend: bool = False
    has_low_throttle: bool = False
    vertical_movement: bool = False
    horizontal_movement: bool = False
    rotational_movement: bool = False
    close_to_ground_or_skipped_check: bool = True
