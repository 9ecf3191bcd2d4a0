"""Logged topics that are not on the bus, derived from what is (the one place that does it).

PX4 logs ``sensor_combined`` (its ``sensors`` module: the selected gyro and accelerometer,
integrated over the IMU interval) and ``vehicle_gps_position`` (the GPS blending output, a
``SensorGps``). The emulator has neither topic, so the logger builds them here:

* ``sensor_combined`` from ``sensor_gyro`` + ``sensor_accel`` (the sensor models or the
  external simulator); when no sensor topic is published, from the estimate instead:
  ``vehicle_angular_velocity`` for the gyro and, for the accelerometer, the specific force
  ``Rᵀ(a_ned − g)`` from ``vehicle_attitude`` and ``vehicle_local_position`` (ax, ay, az).
  ``*_integral_dt`` is the time between the samples used (µs), as PX4 fills it.
* ``vehicle_gps_position`` = ``sensor_gps`` (one receiver: PX4's blending passes it through);
  without a GNSS topic, from ``vehicle_global_position`` and the local velocity (fix type 3 while
  lat/lon are valid).

Each :class:`Derived` is polled by the logger and returns a new sample or None.
"""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.msg import topics
from fcu.msg.sensors import SensorGps

G = 9.80665


SensorCombinedSample = tuple
"""A ``sensor_combined`` sample as the tuple its format packs (``raw`` derived topic): timestamp,
gyro_rad[3], gyro_integral_dt, accelerometer_timestamp_relative, accelerometer_m_s2[3],
accelerometer_integral_dt, accelerometer_clipping, gyro_clipping, accel/gyro_calibration_count."""


def _rotate_ned_to_body(q: tuple[float, float, float, float], v: tuple[float, float, float]):
    w, x, y, z = q
    vx, vy, vz = v
    # Rᵀ v with R the body → NED rotation of q
    r00, r01, r02 = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
    r10, r11, r12 = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
    r20, r21, r22 = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
    return (r00 * vx + r10 * vy + r20 * vz, r01 * vx + r11 * vy + r21 * vz, r02 * vx + r12 * vy + r22 * vz)


class Derived:
    """A derived topic: ``name`` and ``poll() -> sample | None``; a ``raw`` one returns the
    tuple its format packs (timestamp first) instead of a message."""

    name: str
    raw = False

    def poll(self) -> object | None:  # pragma: no cover - interface
        raise NotImplementedError


class SensorCombined(Derived):
    """``sensor_combined`` from the raw IMU topics, else from the estimate (see module doc)."""

    name = "sensor_combined"
    raw = True

    def __init__(self, bus: Bus) -> None:
        self._gyro = bus.channel(topics.sensor_gyro)
        self._accel = bus.channel(topics.sensor_accel)
        self._rates = bus.channel(topics.vehicle_angular_velocity)
        self._att = bus.channel(topics.vehicle_attitude)
        self._lpos = bus.channel(topics.vehicle_local_position)
        self._last_gen = 0
        self._last_gyro_us = 0
        self._last_accel_us = 0

    def poll(self) -> SensorCombinedSample | None:
        if self._gyro.generation:
            return self._from_sensors()
        return self._from_estimate()

    def _sample(self, t_gyro: int, gyro, t_accel: int, accel) -> SensorCombinedSample:
        gdt = t_gyro - self._last_gyro_us if self._last_gyro_us else 0
        adt = t_accel - self._last_accel_us if self._last_accel_us else 0
        self._last_gyro_us, self._last_accel_us = t_gyro, t_accel
        rel = max(-(2**31), min(2**31 - 1, t_accel - t_gyro))
        return (t_gyro, *gyro, max(0, gdt), rel, *accel, max(0, adt), 0, 0, 0, 0)

    def _from_sensors(self) -> SensorCombinedSample | None:
        gen = self._gyro.generation
        if gen == self._last_gen:
            return None
        self._last_gen = gen
        g = self._gyro.latest
        a = self._accel.latest
        accel = (a.x, a.y, a.z) if a is not None else (math.nan, math.nan, math.nan)
        t_accel = a.timestamp_us if a is not None else g.timestamp_us
        return self._sample(g.timestamp_us, (g.x, g.y, g.z), t_accel, accel)

    def _from_estimate(self) -> SensorCombinedSample | None:
        gen = self._rates.generation
        if gen == self._last_gen:
            return None
        self._last_gen = gen
        r = self._rates.latest
        att, lp = self._att.latest, self._lpos.latest
        if att is not None and lp is not None:
            accel = _rotate_ned_to_body(att.q, (lp.ax, lp.ay, lp.az - G))
            t_accel = lp.timestamp_us
        else:
            accel, t_accel = (0.0, 0.0, -G), r.timestamp_us
        return self._sample(r.timestamp_us, tuple(r.xyz), t_accel, accel)


class VehicleGpsPosition(Derived):
    """``vehicle_gps_position`` = ``sensor_gps``, else built from the global position estimate."""

    name = "vehicle_gps_position"

    def __init__(self, bus: Bus) -> None:
        self._gps = bus.channel(topics.sensor_gps)
        self._gpos = bus.channel(topics.vehicle_global_position)
        self._lpos = bus.channel(topics.vehicle_local_position)
        self._last_gen = 0

    def poll(self) -> SensorGps | None:
        if self._gps.generation:
            gen = self._gps.generation
            if gen == self._last_gen:
                return None
            self._last_gen = gen
            return self._gps.latest
        gen = self._gpos.generation
        if gen == self._last_gen:
            return None
        self._last_gen = gen
        gp = self._gpos.latest
        lp = self._lpos.latest
        vn, ve, vd = (lp.vx, lp.vy, lp.vz) if lp is not None else (0.0, 0.0, 0.0)
        return SensorGps(gp.timestamp_us, gp.timestamp_sample_us, 0, gp.lat, gp.lon, gp.alt,
                         gp.alt_ellipsoid, 3 if gp.lat_lon_valid else 0, gp.eph, gp.epv, math.nan,
                         math.nan, math.hypot(vn, ve), vn, ve, vd, math.atan2(ve, vn),
                         lp is not None, math.nan, 0, 0)


def derived_topics(bus: Bus) -> dict[str, Derived]:
    """Every derived topic of the logger, by PX4 name."""
    return {d.name: d for d in (SensorCombined(bus), VehicleGpsPosition(bus))}
