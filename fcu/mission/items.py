"""Mission items as PX4 stores them, and PX4's conversions to and from MAVLink.

PX4 (``mavlink_mission.cpp``) does not keep the MAVLink item: it parses it into its own
``mission_item_s`` (lat/lon as doubles, seven float32 slots that double as named fields, a
navigation command, a few flags) and formats a new MAVLink item from that on download. The
round trip is therefore not always the identity, and the differences are PX4's: a waypoint's
param3 and a takeoff's param1 are dropped, yaw goes through radians wrapped to [0, 2π) (−90°
comes back as 270°), a relative-altitude global item comes back in the frame of the current
encoding (GLOBAL_RELATIVE_ALT_INT when the download uses MISSION_ITEM_INT), MAV_FRAME_MISSION
items keep x/y as float32 and so on. This module reproduces those conversions.

Units: lat/lon degrees, altitude m (AMSL or relative per frame), yaw rad in storage, deg on
the wire.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field, replace

# MAV_MISSION_TYPE
MISSION_TYPE_MISSION = 0
MISSION_TYPE_FENCE = 1
MISSION_TYPE_RALLY = 2
MISSION_TYPE_ALL = 255

# MAV_MISSION_RESULT
MAV_MISSION_ACCEPTED = 0
MAV_MISSION_ERROR = 1
MAV_MISSION_UNSUPPORTED_FRAME = 2
MAV_MISSION_UNSUPPORTED = 3
MAV_MISSION_NO_SPACE = 4
MAV_MISSION_INVALID = 5
MAV_MISSION_INVALID_PARAM1 = 6
MAV_MISSION_INVALID_PARAM2 = 7
MAV_MISSION_INVALID_PARAM3 = 8
MAV_MISSION_INVALID_PARAM4 = 9
MAV_MISSION_INVALID_PARAM5_X = 10
MAV_MISSION_INVALID_PARAM6_Y = 11
MAV_MISSION_INVALID_PARAM7 = 12
MAV_MISSION_INVALID_SEQUENCE = 13
MAV_MISSION_DENIED = 14
MAV_MISSION_OPERATION_CANCELLED = 15

# MAV_FRAME
FRAME_GLOBAL = 0
FRAME_MISSION = 2
FRAME_GLOBAL_RELATIVE_ALT = 3
FRAME_GLOBAL_INT = 5
FRAME_GLOBAL_RELATIVE_ALT_INT = 6

# MAV_CMD values PX4's parser treats specially
CMD_NAV_WAYPOINT = 16
CMD_NAV_LOITER_UNLIM = 17
CMD_NAV_LOITER_TIME = 19
CMD_NAV_RETURN_TO_LAUNCH = 20
CMD_NAV_LAND = 21
CMD_NAV_TAKEOFF = 22
CMD_NAV_LOITER_TO_ALT = 31
CMD_NAV_ROI = 80
CMD_NAV_VTOL_TAKEOFF = 84
CMD_NAV_VTOL_LAND = 85
CMD_DO_JUMP = 177
CMD_DO_LAND_START = 189
CMD_DO_SET_ROI_LOCATION = 195
CMD_DO_SET_ROI = 201
CMD_DO_GRIPPER = 211
CMD_DO_AUTOTUNE_ENABLE = 212
CMD_COMPONENT_ARM_DISARM = 400
CMD_CONDITION_GATE = 4501
CMD_NAV_FENCE_RETURN_POINT = 5000
CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION = 5001
CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION = 5002
CMD_NAV_FENCE_CIRCLE_INCLUSION = 5003
CMD_NAV_FENCE_CIRCLE_EXCLUSION = 5004
CMD_NAV_RALLY_POINT = 5100
CMD_DO_WINCH = 42600

MAV_ROI_NONE, MAV_ROI_WPNEXT, MAV_ROI_WPINDEX, MAV_ROI_LOCATION = 0, 1, 2, 3

FENCE_COMMANDS = frozenset((CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION, CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
                            CMD_NAV_FENCE_CIRCLE_INCLUSION, CMD_NAV_FENCE_CIRCLE_EXCLUSION))
POLYGON_COMMANDS = frozenset((CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION, CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION))
CIRCLE_COMMANDS = frozenset((CMD_NAV_FENCE_CIRCLE_INCLUSION, CMD_NAV_FENCE_CIRCLE_EXCLUSION))

_GLOBAL_COMMANDS_PLAIN = frozenset((CMD_CONDITION_GATE, CMD_NAV_FENCE_RETURN_POINT, CMD_NAV_RALLY_POINT))
"""Global-frame commands PX4 stores with position only."""

MISSION_FRAME_COMMANDS = frozenset((
    178, 179, CMD_DO_LAND_START, 2003, 203, 204, 205, 1000, 532, 1001, 2000, 2001, 2500, 2501, 200, 206,
    260, 214, 530, 534, 3000, 93, CMD_NAV_RETURN_TO_LAUNCH, 196, 197, 112, 114, 187, CMD_DO_AUTOTUNE_ENABLE,
    CMD_COMPONENT_ARM_DISARM,
))
"""MAV_FRAME_MISSION commands PX4 accepts as they are (besides DO_JUMP, ROI, winch, gripper)."""

_F32 = struct.Struct("<f")
_I32 = struct.Struct("<i")
_CRC_HEAD = struct.Struct("<BHB")


def f32(x: float) -> float:
    """``x`` rounded to float32 (NaN/inf kept; beyond range → ±inf)."""
    try:
        return _F32.unpack(_F32.pack(x))[0]
    except OverflowError:
        return math.copysign(math.inf, x)


_PI_F = f32(math.pi)
_TWO_PI_F = f32(2.0 * math.pi)
_DEG_TO_RAD_F = f32(_PI_F / 180.0)
_RAD_TO_DEG_F = f32(180.0 / _PI_F)


def _radians(deg: float) -> float:
    return f32(f32(deg) * _DEG_TO_RAD_F)


def _degrees(rad: float) -> float:
    return f32(rad * _RAD_TO_DEG_F)


def _wrap_2pi(x: float) -> float:
    if 0.0 <= x < _TWO_PI_F or not math.isfinite(x):
        return x
    return f32(x - _TWO_PI_F * math.floor(f32(x / _TWO_PI_F)))


def _c_u16(x: float) -> int:
    """C float → uint16_t conversion (truncation; out of range / NaN → 0 here)."""
    if not math.isfinite(x) or x <= -1.0 or x >= 65536.0:
        return 0
    return int(x) & 0xFFFF


def _c_i16(x: float) -> int:
    if not math.isfinite(x) or x <= -32769.0 or x >= 32768.0:
        return 0
    return int(x)


def _c_round(x: float) -> int:
    """C ``round`` (half away from zero) to int32."""
    if not math.isfinite(x):
        return 0
    r = math.floor(abs(x) + 0.5)
    v = int(math.copysign(r, x))
    return max(-(2**31), min(2**31 - 1, v))


@dataclass(slots=True)
class WireItem:
    """A MISSION_ITEM / MISSION_ITEM_INT as on the wire (without target ids).

    ``x``/``y`` are int32 (degE7, or raw for MAV_FRAME_MISSION) in MISSION_ITEM_INT and float32
    in MISSION_ITEM; ``is_int`` says which.
    """

    seq: int
    frame: int
    command: int
    current: int = 0
    autocontinue: int = 1
    param1: float = 0.0
    param2: float = 0.0
    param3: float = 0.0
    param4: float = 0.0
    x: float | int = 0
    y: float | int = 0
    z: float = 0.0
    mission_type: int = MISSION_TYPE_MISSION
    is_int: bool = True

    def crc_bytes(self) -> bytes:
        """The bytes PX4 folds into the plan's CRC32: frame, command, autocontinue, param1-4,
        x, y (raw 4 bytes as received), z."""
        xy = _I32.pack(int(self.x)) + _I32.pack(int(self.y)) if self.is_int else \
            _F32.pack(f32(float(self.x))) + _F32.pack(f32(float(self.y)))
        return (_CRC_HEAD.pack(self.frame & 0xFF, self.command & 0xFFFF, self.autocontinue & 0xFF)
                + b"".join(_F32.pack(f32(p)) for p in (self.param1, self.param2, self.param3, self.param4))
                + xy + _F32.pack(f32(self.z)))


@dataclass(slots=True)
class StoredItem:
    """PX4's ``mission_item_s``.

    ``params`` are the seven float32 slots; for global items they alias time_inside /
    circle_radius (0), acceptance_radius (1), loiter_radius (2), yaw rad (3) and altitude (6).
    ``u16`` is the union do_jump_current_count / vertex_count / land_precision.
    """

    nav_cmd: int
    frame: int
    lat: float = 0.0
    lon: float = 0.0
    params: list[float] = field(default_factory=lambda: [0.0] * 7)
    do_jump_mission_index: int = 0
    do_jump_repeat_count: int = 0
    u16: int = 0
    loiter_exit_xtrack: bool = False
    force_heading: bool = False
    altitude_is_relative: bool = False
    autocontinue: bool = False

    @property
    def altitude(self) -> float:
        return self.params[6]

    @property
    def yaw(self) -> float:
        return self.params[3]


def parse_item(w: WireItem, int_mode: bool) -> tuple[int, StoredItem | None]:
    """PX4 ``parse_mavlink_mission_item``: (MAV_MISSION_RESULT, stored item or None)."""
    p1, p2, p3, p4, z = f32(w.param1), f32(w.param2), f32(w.param3), f32(w.param4), f32(w.z)
    frame = w.frame
    if frame in (FRAME_GLOBAL, FRAME_GLOBAL_RELATIVE_ALT) or (
            int_mode and frame in (FRAME_GLOBAL_INT, FRAME_GLOBAL_RELATIVE_ALT_INT)):
        it = StoredItem(0, frame)
        if int_mode:
            it.lat, it.lon = int(w.x) * 1e-7, int(w.y) * 1e-7
        else:
            it.lat, it.lon = f32(float(w.x)), f32(float(w.y))
        it.params[6] = z
        it.altitude_is_relative = frame in (FRAME_GLOBAL_RELATIVE_ALT, FRAME_GLOBAL_RELATIVE_ALT_INT)
        cmd = w.command
        yaw = _wrap_2pi(_radians(p4))
        if cmd == CMD_NAV_WAYPOINT:
            it.params[0], it.params[1], it.params[3] = p1, p2, yaw
        elif cmd == CMD_NAV_LOITER_UNLIM:
            it.params[2], it.params[3] = p3, yaw
        elif cmd == CMD_NAV_LOITER_TIME:
            it.params[0], it.params[2], it.params[3] = p1, p3, yaw
            it.force_heading, it.loiter_exit_xtrack = p2 > 0, p4 > 0
        elif cmd == CMD_NAV_LAND:
            it.params[3], it.u16 = yaw, _c_u16(p2)
        elif cmd in (CMD_NAV_TAKEOFF, CMD_NAV_VTOL_TAKEOFF, CMD_NAV_VTOL_LAND):
            it.params[3] = yaw
        elif cmd == CMD_NAV_LOITER_TO_ALT:
            it.force_heading, it.params[2], it.loiter_exit_xtrack = p1 > 0, p2, p4 > 0
        elif cmd in (CMD_NAV_ROI, CMD_DO_SET_ROI):
            roi = int(p1) if math.isfinite(p1) else -1
            if roi == MAV_ROI_LOCATION:
                it.params[0], it.params[6] = float(MAV_ROI_LOCATION), z
            elif roi == MAV_ROI_NONE:
                it.params[0] = float(MAV_ROI_NONE)
            else:
                return MAV_MISSION_INVALID_PARAM1, None
            cmd = CMD_DO_SET_ROI
        elif cmd == CMD_DO_SET_ROI_LOCATION:
            it.params[6] = z
        elif cmd in POLYGON_COMMANDS:
            it.u16 = _c_u16(p1 + 0.5)
        elif cmd in CIRCLE_COMMANDS:
            it.params[0] = p1
        elif cmd == CMD_COMPONENT_ARM_DISARM:
            it.params[0] = float(_c_u16(p1))
        elif cmd == CMD_DO_AUTOTUNE_ENABLE:
            it.params[0], it.params[1] = float(_c_u16(p1)), float(_c_u16(p2))
        elif cmd not in _GLOBAL_COMMANDS_PLAIN:
            return MAV_MISSION_UNSUPPORTED, None
        it.nav_cmd = cmd
    elif frame == FRAME_MISSION:
        it = StoredItem(0, FRAME_MISSION)
        it.params = [p1, p2, p3, p4, f32(float(w.x)), f32(float(w.y)), z]
        cmd = w.command
        if cmd == CMD_DO_JUMP:
            it.do_jump_mission_index = _c_i16(p1)
            it.u16 = 0
            it.do_jump_repeat_count = _c_u16(p2)
        elif cmd in (CMD_NAV_ROI, CMD_DO_SET_ROI):
            roi = int(p1) if math.isfinite(p1) else -1
            if roi not in (MAV_ROI_NONE, MAV_ROI_WPNEXT, MAV_ROI_WPINDEX):
                return MAV_MISSION_INVALID_PARAM1, None
            cmd = CMD_DO_SET_ROI
        elif cmd not in MISSION_FRAME_COMMANDS and cmd not in (CMD_DO_WINCH, CMD_DO_GRIPPER):
            return MAV_MISSION_UNSUPPORTED, None
        it.nav_cmd = cmd
    else:
        return MAV_MISSION_UNSUPPORTED_FRAME, None
    it.autocontinue = bool(w.autocontinue & 1)
    return MAV_MISSION_ACCEPTED, it


def format_item(it: StoredItem, seq: int, int_mode: bool, mission_type: int, current: bool) -> WireItem:
    """PX4 ``format_mavlink_mission_item``: the MAVLink item PX4 sends for a stored item."""
    w = WireItem(seq, it.frame, it.nav_cmd, int(current), int(it.autocontinue), mission_type=mission_type,
                 is_int=int_mode)
    p = it.params
    if it.frame == FRAME_MISSION:
        w.param1, w.param2, w.param3, w.param4 = p[0], p[1], p[2], p[3]
        if int_mode:
            w.x, w.y = _c_round(p[4]), _c_round(p[5])
        else:
            w.x, w.y = f32(p[4]), f32(p[5])
        w.z = p[6]
        if it.nav_cmd == CMD_DO_JUMP:
            w.param1, w.param2 = float(it.do_jump_mission_index), float(it.do_jump_repeat_count)
        return w
    if int_mode:
        w.x, w.y = _c_round(it.lat * 1e7), _c_round(it.lon * 1e7)
        w.frame = FRAME_GLOBAL_RELATIVE_ALT_INT if it.altitude_is_relative else FRAME_GLOBAL_INT
    else:
        w.x, w.y = f32(it.lat), f32(it.lon)
        w.frame = FRAME_GLOBAL_RELATIVE_ALT if it.altitude_is_relative else FRAME_GLOBAL
    w.z = p[6]
    cmd = it.nav_cmd
    if cmd == CMD_NAV_WAYPOINT:
        w.param1, w.param2, w.param4 = p[0], p[1], _degrees(p[3])
    elif cmd == CMD_NAV_LOITER_UNLIM:
        w.param3, w.param4 = p[2], _degrees(p[3])
    elif cmd == CMD_NAV_LOITER_TIME:
        w.param1, w.param2 = p[0], float(it.force_heading)
        w.param3, w.param4 = p[2], float(it.loiter_exit_xtrack)
    elif cmd == CMD_NAV_LAND:
        w.param2, w.param4 = float(it.u16), _degrees(p[3])
    elif cmd in (CMD_NAV_TAKEOFF, CMD_NAV_VTOL_TAKEOFF, CMD_NAV_VTOL_LAND):
        w.param4 = _degrees(p[3])
    elif cmd == CMD_NAV_LOITER_TO_ALT:
        w.param1, w.param2, w.param4 = float(it.force_heading), p[2], float(it.loiter_exit_xtrack)
    elif cmd in POLYGON_COMMANDS:
        w.param1 = float(it.u16)
    elif cmd in CIRCLE_COMMANDS:
        w.param1 = p[0]
    return w


def as_fence_point(it: StoredItem) -> StoredItem:
    """What PX4 keeps of a geofence item (``mission_fence_point_s``) and gives back on download:
    command, frame, position, altitude and the vertex count or circle radius; nothing else."""
    out = StoredItem(it.nav_cmd, it.frame, it.lat, it.lon)
    out.params[6] = it.params[6]
    if it.nav_cmd in POLYGON_COMMANDS:
        out.u16 = it.u16
    else:
        out.params[0] = it.params[0]
    return out


def copy_item(it: StoredItem) -> StoredItem:
    return replace(it, params=list(it.params))
