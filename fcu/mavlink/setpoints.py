"""Decoding of MAVLink setpoint messages into PX4 setpoints (``mavlink_receiver.cpp``).

Pure functions, no bus. Each returns either a decoded setpoint, a ``Rejected`` carrying the
STATUSTEXT PX4 sends (CRITICAL), or None for a silent drop. NaN means "not controlled"; a NaN
the sender put into a used field stays NaN (PX4 copies fields as they are).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fcu.msg._types import NAN, Quat, Vec3

FRAME_GLOBAL_INT = 5
FRAME_GLOBAL_RELATIVE_ALT_INT = 6
FRAME_LOCAL_NED = 1
FRAME_BODY_NED = 8
FRAME_GLOBAL_TERRAIN_ALT_INT = 11

IGNORE_X, IGNORE_Y, IGNORE_Z = 1, 2, 4
IGNORE_VX, IGNORE_VY, IGNORE_VZ = 8, 16, 32
IGNORE_AX, IGNORE_AY, IGNORE_AZ = 64, 128, 256
FORCE_SET = 512
IGNORE_YAW, IGNORE_YAW_RATE = 1024, 2048
IGNORE_POSITION = IGNORE_X | IGNORE_Y | IGNORE_Z
IGNORE_VELOCITY = IGNORE_VX | IGNORE_VY | IGNORE_VZ
IGNORE_ACCELERATION = IGNORE_AX | IGNORE_AY | IGNORE_AZ

ATT_IGNORE_ROLL_RATE, ATT_IGNORE_PITCH_RATE, ATT_IGNORE_YAW_RATE = 1, 2, 4
ATT_THRUST_BODY_SET, ATT_IGNORE_THROTTLE, ATT_IGNORE_ATTITUDE = 32, 64, 128

_MC_TYPES = frozenset({2, 3, 4, 13, 14, 15})
"""MAV_TYPEs whose scalar thrust is −z: quad/hexa/octo/tri-rotor, helicopter, coaxial."""
_FORWARD_THRUST_TYPES = frozenset({1, 10, 12})
"""Fixed wing, ground rover, submarine: scalar thrust is +x."""
_VTOL_TYPES = frozenset({19, 20, 21, 22, 23, 24, 25})
"""VTOLs: −z while rotary wing, +x while fixed wing (vehicle_status.vehicle_type)."""
VEHICLE_TYPE_ROTARY_WING, VEHICLE_TYPE_FIXED_WING = 1, 2


@dataclass(slots=True)
class Rejected:
    """Dropped with a STATUSTEXT (severity CRITICAL)."""

    text: str


@dataclass(slots=True)
class LocalSetpoint:
    """A trajectory setpoint in local NED: m, m/s, m/s², rad, rad/s; NaN = not controlled."""

    position_ned: Vec3
    velocity_ned: Vec3
    acceleration_ned: Vec3
    yaw: float
    yawspeed: float

    @property
    def flags(self) -> tuple[bool, bool, bool]:
        """(position, velocity, acceleration): any component of the group not NaN."""
        return (_any_finite(self.position_ned), _any_finite(self.velocity_ned),
                _any_finite(self.acceleration_ned))


@dataclass(slots=True)
class AttitudeTarget:
    """Decoded SET_ATTITUDE_TARGET: which parts are used, the quaternion (body FRD → NED),
    body rates rad/s (NaN where ignored), normalised body thrust."""

    use_attitude: bool
    use_rates: bool
    q_d: Quat
    rates_frd: Vec3
    thrust_body: Vec3
    yaw_sp_move_rate: float


def _any_finite(v: Vec3) -> bool:
    """Any component not NaN (PX4's ``!isAllNan``; an infinity counts as set)."""
    return v[0] == v[0] or v[1] == v[1] or v[2] == v[2]


def _axis(mask: int, bit: int, value: float) -> float:
    return NAN if mask & bit else value


def yaw_of(q: Quat) -> float:
    """Heading (rad) of a body FRD → NED quaternion."""
    w, x, y, z = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def rotate_body_to_ned(q: Quat, v: Vec3) -> Vec3:
    """Rotate a body FRD vector into NED by the full attitude ``q``."""
    w, x, y, z = q
    vx, vy, vz = v
    return (
        (1 - 2 * (y * y + z * z)) * vx + 2 * (x * y - w * z) * vy + 2 * (x * z + w * y) * vz,
        2 * (x * y + w * z) * vx + (1 - 2 * (x * x + z * z)) * vy + 2 * (y * z - w * x) * vz,
        2 * (x * z - w * y) * vx + 2 * (y * z + w * x) * vy + (1 - 2 * (x * x + y * y)) * vz,
    )


def _finish(sp: LocalSetpoint, type_mask: int, msg_name: str,
            invalid_text: bool) -> LocalSetpoint | Rejected | None:
    pos, vel, acc = sp.flags
    if acc and type_mask & FORCE_SET:
        return Rejected(f"{msg_name} force not supported")
    if not (pos or vel or acc):
        return Rejected(f"{msg_name} invalid") if invalid_text else None
    return sp


def decode_local_ned(frame: int, type_mask: int, position: Vec3, velocity: Vec3,
                     acceleration: Vec3, yaw: float, yaw_rate: float,
                     attitude_q: Quat) -> LocalSetpoint | Rejected:
    """SET_POSITION_TARGET_LOCAL_NED.

    LOCAL_NED: every component by its own ignore bit. BODY_NED: position discarded; velocity
    all-or-nothing, rotated by the heading of ``attitude_q`` only; acceleration all-or-nothing,
    rotated by the full attitude. Other frames are rejected with PX4's text.
    """
    name = "SET_POSITION_TARGET_LOCAL_NED"
    m = type_mask
    if frame == FRAME_LOCAL_NED:
        pos = (_axis(m, IGNORE_X, position[0]), _axis(m, IGNORE_Y, position[1]),
               _axis(m, IGNORE_Z, position[2]))
        vel = (_axis(m, IGNORE_VX, velocity[0]), _axis(m, IGNORE_VY, velocity[1]),
               _axis(m, IGNORE_VZ, velocity[2]))
        acc = (_axis(m, IGNORE_AX, acceleration[0]), _axis(m, IGNORE_AY, acceleration[1]),
               _axis(m, IGNORE_AZ, acceleration[2]))
    elif frame == FRAME_BODY_NED:
        pos = (NAN, NAN, NAN)
        if m & IGNORE_VELOCITY:
            vel = (NAN, NAN, NAN)
        else:
            psi = yaw_of(attitude_q)
            c, s = math.cos(psi), math.sin(psi)
            vel = (c * velocity[0] - s * velocity[1], s * velocity[0] + c * velocity[1], velocity[2])
        acc = (NAN, NAN, NAN) if m & IGNORE_ACCELERATION else rotate_body_to_ned(attitude_q, acceleration)
    else:
        return Rejected(f"{name} coordinate frame {frame} unsupported")
    sp = LocalSetpoint(pos, vel, acc, _axis(m, IGNORE_YAW, yaw), _axis(m, IGNORE_YAW_RATE, yaw_rate))
    return _finish(sp, m, name, invalid_text=True)  # type: ignore[return-value]


@dataclass(slots=True)
class GlobalReference:
    """What SET_POSITION_TARGET_GLOBAL_INT needs: the local origin and home/terrain altitudes.

    Attributes:
        project: (lat_deg, lon_deg) -> (north_m, east_m) around the EKF origin, None if the
            local position has no global reference (xy_global and z_global).
        origin_alt: m AMSL of the local origin.
        home_alt: m AMSL, None if home altitude is not valid.
        terrain_alt: m, None if unknown.
    """

    project: object | None
    origin_alt: float
    home_alt: float | None = None
    terrain_alt: float | None = None


def decode_global_int(frame: int, type_mask: int, lat_int: int, lon_int: int, alt: float,
                      velocity: Vec3, acceleration: Vec3, yaw: float, yaw_rate: float,
                      ref: GlobalReference) -> LocalSetpoint | Rejected | None:
    """SET_POSITION_TARGET_GLOBAL_INT (§3.3): position all-or-nothing and projected to local
    NED (silently dropped without a global reference / home / terrain); velocity and
    acceleration per axis, NED, no rotation; no "invalid" text when nothing is set."""
    name = "SET_POSITION_TARGET_GLOBAL_INT"
    m = type_mask
    pos: Vec3 = (NAN, NAN, NAN)
    if not m & IGNORE_POSITION:
        if ref.project is None:
            return None
        if frame == FRAME_GLOBAL_INT:
            z = ref.origin_alt - alt
        elif frame == FRAME_GLOBAL_RELATIVE_ALT_INT:
            if ref.home_alt is None:
                return None
            z = (ref.home_alt - alt) - ref.origin_alt
        elif frame == FRAME_GLOBAL_TERRAIN_ALT_INT:
            if ref.terrain_alt is None:
                return None
            z = ref.origin_alt - (alt + ref.terrain_alt)
        else:
            return Rejected(f"{name} invalid coordinate frame {frame}")
        north, east = ref.project.project(lat_int / 1e7, lon_int / 1e7)  # type: ignore[attr-defined]
        pos = (north, east, z)
    vel = (_axis(m, IGNORE_VX, velocity[0]), _axis(m, IGNORE_VY, velocity[1]),
           _axis(m, IGNORE_VZ, velocity[2]))
    acc = (_axis(m, IGNORE_AX, acceleration[0]), _axis(m, IGNORE_AY, acceleration[1]),
           _axis(m, IGNORE_AZ, acceleration[2]))
    sp = LocalSetpoint(pos, vel, acc, _axis(m, IGNORE_YAW, yaw), _axis(m, IGNORE_YAW_RATE, yaw_rate))
    return _finish(sp, m, name, invalid_text=False)


def thrust_from_scalar(mav_type: int, thrust: float, vehicle_type: int = VEHICLE_TYPE_ROTARY_WING) -> Vec3:
    """Map SET_ATTITUDE_TARGET's scalar thrust to body thrust by MAV_TYPE (multirotor −z;
    fixed wing / rover / submarine +x; VTOL by its current phase; generic, boat and others:
    not set)."""
    if mav_type in _VTOL_TYPES:
        if vehicle_type == VEHICLE_TYPE_ROTARY_WING:
            return (0.0, 0.0, -thrust)
        return (thrust, 0.0, 0.0) if vehicle_type == VEHICLE_TYPE_FIXED_WING else (0.0, 0.0, 0.0)
    if mav_type in _MC_TYPES:
        return (0.0, 0.0, -thrust)
    if mav_type in _FORWARD_THRUST_TYPES:
        return (thrust, 0.0, 0.0)
    return (0.0, 0.0, 0.0)


def decode_attitude_target(type_mask: int, q: Quat, body_rates: Vec3, thrust: float,
                           thrust_body: Vec3, mav_type: int,
                           vehicle_type: int = VEHICLE_TYPE_ROTARY_WING) -> AttitudeTarget | None:
    """SET_ATTITUDE_TARGET (§3.4). None if neither attitude nor body rates are used.
    yaw_sp_move_rate is NaN when the yaw rate is ignored."""
    m = type_mask
    use_att = not m & ATT_IGNORE_ATTITUDE
    use_rates = not m & (ATT_IGNORE_ROLL_RATE | ATT_IGNORE_PITCH_RATE)
    if not (use_att or use_rates):
        return None
    if m & ATT_THRUST_BODY_SET:
        tb = (float(thrust_body[0]), float(thrust_body[1]), float(thrust_body[2]))
    elif not m & ATT_IGNORE_THROTTLE:
        tb = thrust_from_scalar(mav_type, thrust, vehicle_type)
    else:
        tb = (0.0, 0.0, 0.0)
    rates = (_axis(m, ATT_IGNORE_ROLL_RATE, body_rates[0]), _axis(m, ATT_IGNORE_PITCH_RATE, body_rates[1]),
             _axis(m, ATT_IGNORE_YAW_RATE, body_rates[2]))
    move_rate = NAN if m & ATT_IGNORE_YAW_RATE else body_rates[2]
    return AttitudeTarget(use_att, use_rates, (q[0], q[1], q[2], q[3]), rates, tb, move_rate)
