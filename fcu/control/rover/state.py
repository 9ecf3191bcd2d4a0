"""What every rover controller stage reads about the vehicle, refreshed once per module tick."""

from __future__ import annotations

import math

from fcu.geo import MapProjection
from fcu.msg.estimate import VehicleAngularVelocity, VehicleAttitude, VehicleLocalPosition

_NAN = math.nan


class RoverState:
    """The vehicle as the rover modules see it (PX4 updateSubscriptions of each controller).

    Attributes:
        yaw: rad NED from ``vehicle_attitude``.
        yaw_rate: rad/s about body z from ``vehicle_angular_velocity`` (unthresholded).
        pos_ned: (north, east) m; NaN before a valid local position.
        vel_ned: (vn, ve, vd) m/s.
        vel_body: (forward, right) m/s, the NED velocity rotated into body axes by the attitude.
        projection: local frame ↔ lat/lon (from the local position's reference), None until set.
    """

    __slots__ = ("yaw", "yaw_rate", "pos_ned", "vel_ned", "vel_body", "q", "projection", "_ref")

    def __init__(self) -> None:
        self.yaw = 0.0
        self.yaw_rate = 0.0
        self.pos_ned: tuple[float, float] = (_NAN, _NAN)
        self.vel_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self.vel_body: tuple[float, float] = (0.0, 0.0)
        self.q: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
        self.projection: MapProjection | None = None
        self._ref: tuple[float, float, int] | None = None

    def set_attitude(self, att: VehicleAttitude) -> None:
        w, x, y, z = att.q
        self.q = att.q
        self.yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))

    def set_rates(self, rates: VehicleAngularVelocity) -> None:
        self.yaw_rate = rates.xyz[2]

    def set_local_position(self, lp: VehicleLocalPosition) -> None:
        self.pos_ned = (lp.x, lp.y) if lp.xy_valid else (_NAN, _NAN)
        vn, ve, vd = self.vel_ned = (lp.vx, lp.vy, lp.vz)
        w, x, y, z = self.q
        # body = Rᵀ·v_ned (first two rows of the transposed rotation matrix)
        fwd = (1 - 2 * (y * y + z * z)) * vn + 2 * (x * y + w * z) * ve + 2 * (x * z - w * y) * vd
        right = 2 * (x * y - w * z) * vn + (1 - 2 * (x * x + z * z)) * ve + 2 * (y * z + w * x) * vd
        self.vel_body = (fwd, right)
        ref = (lp.ref_lat, lp.ref_lon, lp.ref_timestamp_us)
        if lp.xy_global and ref != self._ref:
            self._ref = ref
            self.projection = MapProjection(lp.ref_lat, lp.ref_lon)

    def body_from_ned(self, vn: float, ve: float) -> tuple[float, float]:
        """A horizontal NED vector in body (forward, right) axes, by the full attitude."""
        w, x, y, z = self.q
        return ((1 - 2 * (y * y + z * z)) * vn + 2 * (x * y + w * z) * ve,
                2 * (x * y - w * z) * vn + (1 - 2 * (x * x + z * z)) * ve)

    def ned_from_body(self, fwd: float, right: float) -> tuple[float, float]:
        """A horizontal body (forward, right) vector in NED (north, east), by the attitude."""
        w, x, y, z = self.q
        return ((1 - 2 * (y * y + z * z)) * fwd + 2 * (x * y - w * z) * right,
                2 * (x * y + w * z) * fwd + (1 - 2 * (x * x + z * z)) * right)
