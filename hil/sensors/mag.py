"""Simulated magnetometer on ``sensor_mag`` (PX4 ``sensor_mag_sim``).

The Earth field at home (:func:`fcu.estimator.geomag.earth_field`, gauss NED) rotated into body
FRD by the true attitude, plus white noise, at :data:`MAG_RATE_HZ` (50 Hz as PX4's
``SensorMagSim.cpp``). No hard/soft iron.

Noise σ = (5, 5, 7.5) mgauss per sample: a quarter of PX4's sensor_mag_sim (20, 20, 30 mgauss),
closer to the magnetometers PX4 flies (IST8310 ≈ 3 mG rms, RM3100 ≈ 1.5 mG). PX4's sim value
gives 5° of heading noise per sample, which the emulator's light heading fusion would need
seconds to average down — and tests (like users' scripts) arm within a second of boot.
Failures: :meth:`MagSimModule.inject_failure` ("off" | "stuck" | "ok").
"""

from __future__ import annotations

import random

from fcu.bus import Bus
from fcu.estimator.geomag import earth_field
from fcu.msg.sensors import SensorMag
from fcu.msg.topics import sensor_mag
from fcu.params import Parameters
from hil.dynamics.base import VehicleModel
from hil.sensors.noise import FAILURE_OFF, FAILURE_OK, FAILURE_STUCK, Gauss, check_failure_mode

MAG_RATE_HZ = 50.0
MAG_NOISE_GAUSS = (0.005, 0.005, 0.0075)
DEVICE_ID_MAG = 197388
"""PX4 SITL's simulated magnetometer device id (DRV_MAG_DEVTYPE_MAGSIM)."""


class MagSimModule:
    """Publishes ``sensor_mag`` at 50 Hz from ``model``'s attitude.

    Args:
        bus, params: bus and parameters.
        model: the simulated vehicle.
        rng: the run's random source.
        home_lat_deg, home_lon_deg: where the field is looked up.
        noise_gauss: per-axis white noise σ (gauss).
    """

    name = "mag_sim"
    rate_hz = MAG_RATE_HZ

    def __init__(self, bus: Bus, params: Parameters, model: VehicleModel, rng: random.Random,
                 home_lat_deg: float = 47.397742, home_lon_deg: float = 8.545594,
                 noise_gauss: tuple[float, float, float] = MAG_NOISE_GAUSS) -> None:
        self.model = model
        self.field_ned = earth_field(home_lat_deg, home_lon_deg).ned()
        self.noise_gauss = noise_gauss
        self._gauss = Gauss(rng)
        self._pub = bus.advertise(sensor_mag)
        self.failure = FAILURE_OK
        self._last = (0.0, 0.0, 0.0)

    def inject_failure(self, sensor: str, mode: str) -> None:
        """``sensor`` must be "mag" (KeyError otherwise); ``mode`` "ok" | "off" | "stuck"."""
        if sensor != "mag":
            raise KeyError(f"the magnetometer model has no sensor {sensor!r}")
        self.failure = check_failure_mode(mode)

    def update(self, now_us: int) -> None:
        mode = self.failure
        if mode == FAILURE_OFF:
            return
        if mode == FAILURE_STUCK:
            x, y, z = self._last
        else:
            qw, qx, qy, qz = self.model.q
            mn, me, md = self.field_ned
            sx, sy, sz = self.noise_gauss
            g = self._gauss
            n0, n1 = g.pair()
            n2 = g()
            x = ((1.0 - 2.0 * (qy * qy + qz * qz)) * mn + 2.0 * (qx * qy + qw * qz) * me
                 + 2.0 * (qx * qz - qw * qy) * md + sx * n0)
            y = (2.0 * (qx * qy - qw * qz) * mn + (1.0 - 2.0 * (qx * qx + qz * qz)) * me
                 + 2.0 * (qy * qz + qw * qx) * md + sy * n1)
            z = (2.0 * (qx * qz + qw * qy) * mn + 2.0 * (qy * qz - qw * qx) * me
                 + (1.0 - 2.0 * (qx * qx + qy * qy)) * md + sz * n2)
            self._last = (x, y, z)
        self._pub.publish(SensorMag(now_us, now_us, DEVICE_ID_MAG, x, y, z, float("nan"), 0))
