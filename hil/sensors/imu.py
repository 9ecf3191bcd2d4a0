"""Simulated IMU: accelerometer and gyroscope on ``sensor_accel`` / ``sensor_gyro``.

Each sample, per axis: reading = truth + bias + white noise, where

* accelerometer truth is the model's specific force in body FRD (m/s², ``specific_force_frd()``;
  at rest level (0, 0, −g)), gyroscope truth its body rates (rad/s FRD, ``rates_frd``);
* white noise has σ = noise density · √(sample rate);
* bias = a turn-on bias drawn once + a Gauss–Markov drift (σ, correlation time τ), stepped at
  :data:`BIAS_STEP_HZ`.

Default magnitudes (:class:`ImuNoise`) are those of PX4's Gazebo-classic IMU plugin
(``gazebo_imu_plugin``: gyro 0.0003394 rad/s/√Hz, bias random walk 3.8785e-5 rad/s²/√Hz with
τ 1000 s; accel 0.004 m/s²/√Hz with τ 300 s), except the accelerometer's bias (plugin: turn-on
σ 0.196 m/s², random walk 0.006 m/s³/√Hz, i.e. 0.07 m/s² stationary; here 0 and 0.01 m/s²) and
the gyro's turn-on bias (plugin 0.5 °/s, here 0.1 °/s): a horizontal accelerometer bias is not
observable in hover (it reads as tilt, 0.1 m/s² ≈ 0.6°, for PX4's EKF2 as for this estimator)
and the tests arm within a second of boot, before a large gyro bias could be learnt. PX4's SIH
noise (0.5–1.7 m/s², 0.03–0.14 rad/s with thrust) models vibration and is much larger; PX4's gz
x500 IMU has no noise at all.

The gyro samples at IMU_GYRO_RATEMAX (400 Hz default, one sample per tick: the rate loop's input),
the accelerometer at IMU_INTEG_RATE (200 Hz default, every second tick: the rate at which PX4's
estimator receives it, as ``vehicle_imu``, and at which this one uses it); timestamp_sample =
the tick's time. Earth rate (7.3e-5 rad/s) is not added (SIH adds it).
Failures per sensor: :meth:`ImuSimModule.inject_failure` ("accel" | "gyro", "off" | "stuck" |
"ok").
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from fcu.bus import Bus
from fcu.msg.sensors import SensorAccel, SensorGyro
from fcu.msg.topics import sensor_accel, sensor_gyro
from fcu.params import Parameters
from hil.dynamics.base import VehicleModel
from hil.sensors.noise import FAILURE_OK, FAILURE_STUCK, Gauss, GaussMarkov, GaussTable, check_failure_mode

BIAS_STEP_HZ = 10.0
"""Rate at which the bias drift is stepped (it changes over minutes)."""
DEVICE_ID_ACCEL = 1310988
"""PX4 SITL's simulated accelerometer device id (DRV_IMU_DEVTYPE_SIM, bus 1, address 1)."""
DEVICE_ID_GYRO = 1310988
IMU_TEMPERATURE_C = 25.0


@dataclass(frozen=True, slots=True)
class ImuNoise:
    """Noise of one IMU (all per axis): ``*_density`` white noise (rad/s/√Hz, m/s²/√Hz),
    ``*_bias_sigma`` / ``*_bias_tau_s`` the bias drift's stationary σ and correlation time,
    ``*_turn_on_sigma`` the turn-on bias σ (drawn once at start)."""

    gyro_density: float = 0.0003394
    gyro_bias_sigma: float = 3.8785e-05 * math.sqrt(1000.0 / 2.0)
    gyro_bias_tau_s: float = 1000.0
    gyro_turn_on_sigma: float = math.radians(0.1)
    accel_density: float = 0.004
    accel_bias_sigma: float = 0.01
    accel_bias_tau_s: float = 300.0
    accel_turn_on_sigma: float = 0.0


NO_NOISE = ImuNoise(0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0)
"""An ideal IMU."""


class ImuSimModule:
    """Publishes ``sensor_accel`` and ``sensor_gyro`` every tick from ``model``.

    Args:
        bus, params: bus and parameters (IMU_GYRO_RATEMAX sets the sample rate).
        model: the simulated vehicle.
        rng: the run's random source.
        noise: noise magnitudes (default :class:`ImuNoise`).
    """

    name = "imu_sim"

    def __init__(self, bus: Bus, params: Parameters, model: VehicleModel, rng: random.Random,
                 noise: ImuNoise | None = None) -> None:
        self.model = model
        self.noise = noise = noise if noise is not None else ImuNoise()
        self.rate_hz = float(params["IMU_GYRO_RATEMAX"]) if "IMU_GYRO_RATEMAX" in params else 400.0
        integ = float(params["IMU_INTEG_RATE"]) if "IMU_INTEG_RATE" in params else 200.0
        self._accel_every = max(1, round(self.rate_hz / min(integ, self.rate_hz)))
        self.accel_rate_hz = self.rate_hz / self._accel_every
        self._accel_count = 1
        root_rate = math.sqrt(self.rate_hz)
        self._gauss = Gauss(rng)
        g = self._gauss
        self._sg = noise.gyro_density * root_rate
        self._sa = noise.accel_density * math.sqrt(self.accel_rate_hz)
        table = GaussTable(rng)
        self._bits = table.bits
        self._ta = tuple(self._sa * x for x in table.table)
        """The normal table scaled to each sensor's white-noise σ."""
        self._tg = tuple(self._sg * x for x in table.table)
        dt = 1.0 / BIAS_STEP_HZ
        self._gyro_bias = [GaussMarkov(noise.gyro_bias_sigma, noise.gyro_bias_tau_s, dt,
                                       noise.gyro_turn_on_sigma * g()) for _ in range(3)]
        self._accel_bias = [GaussMarkov(noise.accel_bias_sigma, noise.accel_bias_tau_s, dt,
                                        noise.accel_turn_on_sigma * g()) for _ in range(3)]
        self._bg = tuple(b.x for b in self._gyro_bias)
        self._ba = tuple(b.x for b in self._accel_bias)
        self._bias_every = max(1, round(self.rate_hz / BIAS_STEP_HZ))
        self._count = self._bias_every
        force = getattr(model, "specific_force_frd", None)
        self._force = force if callable(force) else (lambda: _specific_force(model))
        self._accel_pub = bus.advertise(sensor_accel)
        self._gyro_pub = bus.advertise(sensor_gyro)
        self._accel_mode = self._gyro_mode = FAILURE_OK

    def inject_failure(self, sensor: str, mode: str) -> None:
        """``sensor`` "accel" or "gyro" (KeyError otherwise) goes ``mode`` ("ok" | "off" | "stuck")."""
        if sensor not in ("accel", "gyro"):
            raise KeyError(f"the IMU has no sensor {sensor!r}; it has: accel, gyro")
        mode = FAILURE_OK if mode == FAILURE_OK else check_failure_mode(mode)
        if sensor == "accel":
            self._accel_mode = mode
        else:
            self._gyro_mode = mode

    @property
    def failures(self) -> dict[str, str]:
        """The failure mode of each sensor."""
        return {"accel": self._accel_mode, "gyro": self._gyro_mode}

    @property
    def gyro_bias(self) -> tuple[float, float, float]:
        """The gyro's current true bias, rad/s FRD (for tests)."""
        return self._bg

    def _step_bias(self) -> None:
        g = self._gauss
        n0, n1 = g.pair()
        n2, n3 = g.pair()
        n4, n5 = g.pair()
        gb, ab = self._gyro_bias, self._accel_bias
        self._bg = (gb[0].step(n0), gb[1].step(n1), gb[2].step(n2))
        self._ba = (ab[0].step(n3), ab[1].step(n4), ab[2].step(n5))

    def update(self, now_us: int) -> None:
        self._count -= 1
        if self._count <= 0:
            self._count = self._bias_every
            self._step_bias()
        r = self._bits(72)
        self._accel_count -= 1
        if self._accel_count > 0:
            pass
        elif self._accel_mode is FAILURE_OK:
            self._accel_count = self._accel_every
            t = self._ta
            fx, fy, fz = self._force()
            bx, by, bz = self._ba
            self._accel_pub.publish(SensorAccel(
                now_us, now_us, DEVICE_ID_ACCEL, fx + bx + t[r & 4095], fy + by + t[(r >> 12) & 4095],
                fz + bz + t[(r >> 24) & 4095], IMU_TEMPERATURE_C, 0))
        else:
            self._accel_count = self._accel_every
            if self._accel_mode == FAILURE_STUCK:
                self._republish(self._accel_pub, SensorAccel, DEVICE_ID_ACCEL, now_us)
        if self._gyro_mode is FAILURE_OK:
            t = self._tg
            wx, wy, wz = self.model.rates_frd
            bx, by, bz = self._bg
            self._gyro_pub.publish(SensorGyro(
                now_us, now_us, DEVICE_ID_GYRO, wx + bx + t[(r >> 36) & 4095], wy + by + t[(r >> 48) & 4095],
                wz + bz + t[(r >> 60) & 4095], IMU_TEMPERATURE_C, 0))
        elif self._gyro_mode == FAILURE_STUCK:
            self._republish(self._gyro_pub, SensorGyro, DEVICE_ID_GYRO, now_us)

    @staticmethod
    def _republish(pub, msg_type, device_id: int, now_us: int) -> None:
        last = pub._ch.latest
        x, y, z = (last.x, last.y, last.z) if last is not None else (0.0, 0.0, 0.0)
        pub.publish(msg_type(now_us, now_us, device_id, x, y, z, IMU_TEMPERATURE_C, 0))


def _specific_force(model: VehicleModel) -> tuple[float, float, float]:
    """R(q)ᵀ·(accel_ned − (0, 0, g)) for a model without ``specific_force_frd``."""
    qw, qx, qy, qz = model.q
    ax, ay, az = model.accel_ned
    az -= 9.80665
    xx, yy, zz = qx * qx, qy * qy, qz * qz
    return (
        (1.0 - 2.0 * (yy + zz)) * ax + 2.0 * (qx * qy + qw * qz) * ay + 2.0 * (qx * qz - qw * qy) * az,
        2.0 * (qx * qy - qw * qz) * ax + (1.0 - 2.0 * (xx + zz)) * ay + 2.0 * (qy * qz + qw * qx) * az,
        2.0 * (qx * qz + qw * qy) * ax + 2.0 * (qy * qz - qw * qx) * ay + (1.0 - 2.0 * (xx + yy)) * az,
    )
