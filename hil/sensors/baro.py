"""Simulated barometer on ``sensor_baro`` (PX4 ``sensor_baro_sim``).

Static pressure of the ISA troposphere at the true altitude AMSL (home_alt − z), plus white
noise of 1 Pa (σ, as PX4's ``SensorBaroSim.cpp``), at :data:`BARO_RATE_HZ` (50 Hz, the x500's
gz air-pressure sensor rate; PX4's own baro sim runs at 20 Hz). 1 Pa ≈ 8.5 cm at 500 m.
Temperature °C from the same ISA. Failures: :meth:`BaroSimModule.inject_failure`.

ISA (troposphere): T = T0 − L·h, p = p0·(T/T0)^(g/(R·L)) with p0 101325 Pa, T0 288.15 K,
L 0.0065 K/m, g/(R·L) = 5.25588; :func:`isa_altitude_m` is the inverse (what PX4's
``sensors`` module computes as baro altitude with SENS_BARO_QNH 1013.25).
"""

from __future__ import annotations

import random

from fcu.bus import Bus
from fcu.msg.sensors import SensorBaro
from fcu.msg.topics import sensor_baro
from fcu.params import Parameters
from hil.dynamics.base import VehicleModel
from hil.sensors.noise import FAILURE_OFF, FAILURE_OK, FAILURE_STUCK, Gauss, check_failure_mode

BARO_RATE_HZ = 50.0
BARO_NOISE_PA = 1.0
DEVICE_ID_BARO = 6620172
"""PX4's simulated barometer device id (DRV_BARO_DEVTYPE_BAROSIM, bus 1, address 4)."""
ISA_P0_PA = 101325.0
ISA_T0_K = 288.15
ISA_LAPSE_K_PER_M = 0.0065
ISA_EXPONENT = 5.25588
ABSOLUTE_ZERO_C = -273.15


def isa_pressure_pa(alt_amsl_m: float) -> float:
    """Static pressure (Pa) at ``alt_amsl_m`` in the ISA troposphere."""
    return ISA_P0_PA * ((ISA_T0_K - ISA_LAPSE_K_PER_M * alt_amsl_m) / ISA_T0_K) ** ISA_EXPONENT


def isa_altitude_m(pressure_pa: float) -> float:
    """Altitude AMSL (m) of a static pressure in the ISA troposphere (inverse of the above)."""
    return (ISA_T0_K / ISA_LAPSE_K_PER_M) * (1.0 - (pressure_pa / ISA_P0_PA) ** (1.0 / ISA_EXPONENT))


class BaroSimModule:
    """Publishes ``sensor_baro`` at 50 Hz from ``model``'s height.

    Args:
        bus, params: bus and parameters.
        model: the simulated vehicle.
        rng: the run's random source.
        home_alt_m: altitude AMSL of the local origin (z = 0), m.
        noise_pa: white noise σ, Pa.
    """

    name = "baro_sim"
    rate_hz = BARO_RATE_HZ

    def __init__(self, bus: Bus, params: Parameters, model: VehicleModel, rng: random.Random,
                 home_alt_m: float = 488.0, noise_pa: float = BARO_NOISE_PA) -> None:
        self.model = model
        self.home_alt_m = float(home_alt_m)
        self.noise_pa = noise_pa
        self._gauss = Gauss(rng)
        self._pub = bus.advertise(sensor_baro)
        self.failure = FAILURE_OK
        self._last = (ISA_P0_PA, 15.0)

    def inject_failure(self, sensor: str, mode: str) -> None:
        """``sensor`` must be "baro" (KeyError otherwise); ``mode`` "ok" | "off" | "stuck"."""
        if sensor != "baro":
            raise KeyError(f"the barometer model has no sensor {sensor!r}")
        self.failure = check_failure_mode(mode)

    def update(self, now_us: int) -> None:
        mode = self.failure
        if mode == FAILURE_OFF:
            return
        if mode == FAILURE_STUCK:
            pressure, temperature = self._last
        else:
            alt = self.home_alt_m - self.model.position_ned[2]
            pressure = isa_pressure_pa(alt) + self.noise_pa * self._gauss()
            temperature = ISA_T0_K - ISA_LAPSE_K_PER_M * alt + ABSOLUTE_ZERO_C
            self._last = (pressure, temperature)
        self._pub.publish(SensorBaro(now_us, now_us, DEVICE_ID_BARO, pressure, temperature, 0))
