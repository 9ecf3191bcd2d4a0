"""Ground truth: the model's exact state on PX4's ``*_groundtruth`` topics."""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.geo import MapProjection
from fcu.msg.estimate import (
    VehicleAngularVelocity,
    VehicleAttitude,
    VehicleGlobalPosition,
    VehicleLocalPosition,
)
from fcu.msg.topics import (
    vehicle_angular_velocity_groundtruth,
    vehicle_attitude_groundtruth,
    vehicle_global_position_groundtruth,
    vehicle_local_position_groundtruth,
)
from fcu.params import Parameters
from hil.dynamics.base import VehicleModel

PX4_SITL_HOME = (47.397742, 8.545594, 488.0)
"""PX4 SITL's default home: lat deg, lon deg, alt m AMSL (PX4_HOME_LAT/LON/ALT)."""

POSITION_PERIOD_US = 10_000
"""Local/global position publication period (EKF2_PREDICT_US default, 100 Hz)."""


class GroundTruthModule:
    """Publishes the true state of ``model`` (runs every 400 Hz tick, before the estimator).

    * ``vehicle_angular_velocity_groundtruth`` every update: body rates (rad/s FRD) and their
      finite-difference derivative (rad/s²).
    * ``vehicle_attitude_groundtruth`` every 1/IMU_INTEG_RATE s (200 Hz default).
    * ``vehicle_local_position_groundtruth`` and ``vehicle_global_position_groundtruth`` every
      10 ms: local NED with the reference at home (the model's origin), heading, NED
      acceleration, dist_bottom = −z (the ground is z = 0), every valid flag set, eph = epv = 0;
      global position projected with :class:`fcu.geo.MapProjection`, alt = home_alt − z.

    Args:
        bus, params: bus and parameter store (IMU_INTEG_RATE read if declared).
        model: the simulated vehicle.
        home_lat_deg, home_lon_deg, home_alt_m: the local origin (deg, deg, m AMSL).
    """

    name = "groundtruth"
    rate_hz = 400.0

    def __init__(self, bus: Bus, params: Parameters, model: VehicleModel,
                 home_lat_deg: float = PX4_SITL_HOME[0], home_lon_deg: float = PX4_SITL_HOME[1],
                 home_alt_m: float = PX4_SITL_HOME[2]) -> None:
        self.bus = bus
        self.params = params
        self.model = model
        self.projection = MapProjection(home_lat_deg, home_lon_deg)
        self.home_lat_deg = float(home_lat_deg)
        self.home_lon_deg = float(home_lon_deg)
        self.home_alt_m = float(home_alt_m)
        rate = params["IMU_INTEG_RATE"] if "IMU_INTEG_RATE" in params else 200
        self.attitude_period_us = round(1e6 / rate)
        self._next_att_us: int | None = None
        self._next_pos_us: int | None = None
        self._ref_timestamp_us = 0
        self._last_rates = model.rates_frd
        self._last_us: int | None = None
        self._rates_pub = bus.advertise(vehicle_angular_velocity_groundtruth)
        self._att_pub = bus.advertise(vehicle_attitude_groundtruth)
        self._lpos_pub = bus.advertise(vehicle_local_position_groundtruth)
        self._gpos_pub = bus.advertise(vehicle_global_position_groundtruth)

    def update(self, now_us: int) -> None:
        model = self.model
        rates = model.rates_frd
        last = self._last_us
        if last is not None and now_us > last:
            inv = 1e6 / (now_us - last)
            w0, w1, w2 = rates
            p0, p1, p2 = self._last_rates
            deriv = ((w0 - p0) * inv, (w1 - p1) * inv, (w2 - p2) * inv)
        else:
            deriv = (0.0, 0.0, 0.0)
        self._last_us = now_us
        self._last_rates = rates
        self._rates_pub.publish(VehicleAngularVelocity(now_us, now_us, rates, deriv, True))

        nxt = self._next_att_us
        if nxt is None or now_us >= nxt:
            self._next_att_us = _next_due(nxt, now_us, self.attitude_period_us)
            self._att_pub.publish(VehicleAttitude(now_us, now_us, model.q, True))

        nxt = self._next_pos_us
        if nxt is None or now_us >= nxt:
            self._next_pos_us = _next_due(self._next_pos_us, now_us, POSITION_PERIOD_US)
            self._publish_position(now_us)

    def _publish_position(self, now_us: int) -> None:
        model = self.model
        if self._ref_timestamp_us == 0:
            self._ref_timestamp_us = now_us or 1
        x, y, z = model.position_ned
        vx, vy, vz = model.velocity_ned
        ax, ay, az = model.accel_ned
        w, qx, qy, qz = model.q
        heading = math.atan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        self._lpos_pub.publish(VehicleLocalPosition(
            now_us, now_us, True, True, True, True, x, y, z, vx, vy, vz, ax, ay, az,
            heading, True, True, True, self._ref_timestamp_us,
            self.home_lat_deg, self.home_lon_deg, self.home_alt_m, 0.0 - z, True, 0.0, 0.0))
        lat, lon = self.projection.reproject(x, y)
        alt = self.home_alt_m - z
        self._gpos_pub.publish(VehicleGlobalPosition(
            now_us, now_us, lat, lon, alt, alt, 0.0, 0.0, True, True))


def _next_due(prev_due: int | None, now_us: int, period_us: int) -> int:
    nxt = (now_us if prev_due is None else prev_due) + period_us
    return nxt if nxt > now_us else now_us + period_us
