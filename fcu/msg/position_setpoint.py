"""Navigator → position controllers (PX4 ``msg/PositionSetpoint.msg`` and
``msg/PositionSetpointTriplet.msg``): what the fixed-wing and rover position controllers fly in
the auto modes (PX4's navigator publishes it; a multicopter's flight tasks read it too).

Positions are global (lat/lon deg, alt m AMSL) as in PX4; a controller projects them with its
local reference. NaN = not set.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

NAN = math.nan

SETPOINT_TYPE_POSITION = 0
"""Fly to (fixed wing: towards and past) ``lat``/``lon``/``alt``."""
SETPOINT_TYPE_VELOCITY = 1
"""Follow ``vx``/``vy``/``vz``."""
SETPOINT_TYPE_LOITER = 2
"""Circle ``lat``/``lon`` at ``alt`` with ``loiter_radius`` and ``loiter_direction_counter_clockwise``."""
SETPOINT_TYPE_TAKEOFF = 3
"""Take off (fixed wing: runway roll or launch) and climb to ``alt``."""
SETPOINT_TYPE_LAND = 4
"""Land at ``lat``/``lon`` (fixed wing: approach from ``previous``, flare)."""
SETPOINT_TYPE_IDLE = 5
"""Do nothing: zero throttle, wings level (PX4: "idle")."""

SETPOINT_TYPE_NAMES = {SETPOINT_TYPE_POSITION: "position", SETPOINT_TYPE_VELOCITY: "velocity",
                       SETPOINT_TYPE_LOITER: "loiter", SETPOINT_TYPE_TAKEOFF: "takeoff",
                       SETPOINT_TYPE_LAND: "land", SETPOINT_TYPE_IDLE: "idle"}


@dataclass(slots=True)
class PositionSetpoint:
    """One navigator setpoint (PX4 ``position_setpoint``).

    Attributes:
        valid: the setpoint is in use.
        type: SETPOINT_TYPE_*.
        lat, lon: deg; alt: m AMSL.
        vx, vy, vz: m/s NED (SETPOINT_TYPE_VELOCITY, or a velocity feed-forward); NaN = none.
        yaw: rad NED; NaN = not controlled.
        loiter_radius: m (> 0); NaN = the controller's default (NAV_LOITER_RAD).
        loiter_direction_counter_clockwise: circle direction seen from above.
        acceptance_radius: m, horizontal; NaN = the controller's default.
        cruising_speed: m/s (fixed wing: equivalent airspeed; rover: ground speed); NaN = default.
        cruising_throttle: [0, 1]; NaN = default.
        gliding_enabled: fixed wing: TECS may trade altitude for airspeed (no thrust).
    """

    valid: bool = False
    type: int = SETPOINT_TYPE_IDLE
    lat: float = NAN
    lon: float = NAN
    alt: float = NAN
    vx: float = NAN
    vy: float = NAN
    vz: float = NAN
    yaw: float = NAN
    loiter_radius: float = NAN
    loiter_direction_counter_clockwise: bool = False
    acceptance_radius: float = NAN
    cruising_speed: float = NAN
    cruising_throttle: float = NAN
    gliding_enabled: bool = False


@dataclass(slots=True)
class PositionSetpointTriplet:
    """The navigator's previous / current / next setpoints (topic ``position_setpoint_triplet``).
    ``previous`` defines the track to the current one (fixed-wing path following, rover line
    following); ``next`` lets a controller turn early."""

    timestamp_us: int
    previous: PositionSetpoint = field(default_factory=PositionSetpoint)
    current: PositionSetpoint = field(default_factory=PositionSetpoint)
    next: PositionSetpoint = field(default_factory=PositionSetpoint)
