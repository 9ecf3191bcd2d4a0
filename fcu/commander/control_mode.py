"""nav_state → vehicle_control_mode (PX4 ``ModeUtil/control_mode.cpp`` + ``Commander::updateControlMode``).

Offboard uses :func:`fcu.offboard.apply_offboard_control_mode`. Commander then adds flag_armed
and flag_multicopter_position_control_enabled = multicopter AND any of altitude, climb rate,
position, velocity, acceleration.
"""

from __future__ import annotations

from fcu.msg.offboard import OffboardControlMode
from fcu.msg.status import VEHICLE_TYPE_ROTARY_WING, NavState, VehicleControlMode
from fcu.offboard import apply_offboard_control_mode

_AUTO = frozenset(
    {
        NavState.AUTO_RTL,
        NavState.AUTO_LAND,
        NavState.AUTO_PRECLAND,
        NavState.AUTO_MISSION,
        NavState.AUTO_LOITER,
        NavState.AUTO_TAKEOFF,
        NavState.AUTO_VTOL_TAKEOFF,
    }
)

# manual, auto, rates, attitude, acceleration, velocity, position, altitude, climb_rate
_TABLE: dict[int, tuple[bool, ...]] = {
    NavState.STAB: (True, False, True, True, False, False, False, False, False),
    NavState.ALTCTL: (True, False, True, True, False, False, False, True, True),
    NavState.POSCTL: (True, False, True, True, True, True, True, True, True),
    NavState.POSITION_SLOW: (True, False, True, True, True, True, True, True, True),
    NavState.ACRO: (True, False, True, False, False, False, False, False, False),
    NavState.DESCEND: (False, True, True, True, True, False, False, False, True),
    NavState.AUTO_FOLLOW_TARGET: (False, False, True, True, True, True, True, True, True),
    NavState.ORBIT: (False, False, True, True, True, True, True, True, True),
}
_AUTO_ROW = (False, True, True, True, True, True, True, True, True)


def vehicle_control_mode(
    now_us: int,
    nav_state: int,
    armed: bool,
    ocm: OffboardControlMode | None,
    vehicle_type: int = VEHICLE_TYPE_ROTARY_WING,
) -> VehicleControlMode:
    """The control mode PX4 publishes for ``nav_state``."""
    vcm = VehicleControlMode(timestamp_us=now_us, flag_armed=armed)
    if nav_state == NavState.OFFBOARD:
        apply_offboard_control_mode(vcm, ocm)
    elif nav_state == NavState.TERMINATION:
        vcm.flag_control_termination_enabled = True
        vcm.flag_control_allocation_enabled = False
    else:
        if nav_state == NavState.MANUAL:
            stab = vehicle_type == VEHICLE_TYPE_ROTARY_WING
            row = (True, False, stab, stab, False, False, False, False, False)
        else:
            row = _AUTO_ROW if nav_state in _AUTO else _TABLE.get(nav_state)
        if row is not None:
            (
                vcm.flag_control_manual_enabled,
                vcm.flag_control_auto_enabled,
                vcm.flag_control_rates_enabled,
                vcm.flag_control_attitude_enabled,
                vcm.flag_control_acceleration_enabled,
                vcm.flag_control_velocity_enabled,
                vcm.flag_control_position_enabled,
                vcm.flag_control_altitude_enabled,
                vcm.flag_control_climb_rate_enabled,
            ) = row
    vcm.flag_multicopter_position_control_enabled = vehicle_type == VEHICLE_TYPE_ROTARY_WING and (
        vcm.flag_control_altitude_enabled
        or vcm.flag_control_climb_rate_enabled
        or vcm.flag_control_position_enabled
        or vcm.flag_control_velocity_enabled
        or vcm.flag_control_acceleration_enabled
    )
    return vcm
