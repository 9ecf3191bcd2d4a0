"""Simulated pitot-static airspeed sensor on ``differential_pressure`` (PX4 SIH's airspeed with
``sensor_airspeed_sim``'s output message).

The pitot sees the air-relative velocity along body x (wind SIH_WIND_N/E taken from the model's
config when it has one): v = x-component of Rᵀ(v_ned − wind) plus white noise of 0.2 m/s σ, as
PX4 SIH's ``send_airspeed``; the message carries what a sensor measures, the dynamic pressure
sign(v)·½·ρ·v² in Pa (PX4 ``sensor_airspeed_sim``: ρ of the ISA at the true altitude AMSL),
and the ISA temperature in °C. Published at 20 Hz (SIH's 50 ms airspeed period), only for a
``vehicle_type == "fixedwing"`` model: like SIH, a multicopter or rover gets no airspeed (and
draws no noise, so its other sensors' random streams are unchanged). Failures:
:meth:`AirspeedSimModule.inject_failure`.
"""

from __future__ import annotations

import math
import random

from fcu.bus import Bus
from fcu.msg.sensors import DifferentialPressure
from fcu.msg.topics import differential_pressure
from fcu.params import Parameters
from hil.dynamics.base import VehicleModel
from hil.sensors.noise import FAILURE_OFF, FAILURE_OK, FAILURE_STUCK, Gauss, check_failure_mode

AIRSPEED_RATE_HZ = 20.0
AIRSPEED_NOISE_MPS = 0.2
"""σ of the pitot speed noise, m/s (PX4 SIH)."""
DEVICE_ID_AIRSPEED = 1377548
"""PX4's simulated differential-pressure sensor (DRV_DIFF_PRESS_DEVTYPE_SIM, bus 1, address 5)."""
ISA_T0_K = 288.15
ISA_LAPSE_K_PER_M = 0.0065
ISA_RHO0 = 1.225
ABSOLUTE_ZERO_C = -273.15


def isa_air_density(alt_amsl_m: float) -> float:
    """kg/m³ at ``alt_amsl_m`` in the ISA troposphere (as PX4's sensor_airspeed_sim:
    ρ0·(T/T0)^4.256)."""
    t = ISA_T0_K - ISA_LAPSE_K_PER_M * min(max(alt_amsl_m, -1000.0), 11000.0)
    return ISA_RHO0 * (t / ISA_T0_K) ** 4.256


def airspeed_sensor_for(bus: Bus, params: Parameters, model: VehicleModel, rng: random.Random,
                        home_alt_m: float) -> AirspeedSimModule:
    """The built-in world's airspeed sensor for ``model``; a model with
    ``set_origin_altitude`` (the airplane) is first told the home altitude, so its
    aerodynamics and the pitot see the same air."""
    set_origin = getattr(model, "set_origin_altitude", None)
    if set_origin is not None:
        set_origin(home_alt_m)
    return AirspeedSimModule(bus, params, model, rng, home_alt_m)


class AirspeedSimModule:
    """Publishes ``differential_pressure`` at 20 Hz from ``model``'s air-relative velocity.

    Args:
        bus, params: bus and parameters.
        model: the simulated vehicle (publishes only if its ``vehicle_type`` is "fixedwing").
        rng: the run's random source.
        home_alt_m: altitude AMSL of the local origin (z = 0), m.
        noise_mps: pitot speed noise σ, m/s.
    """

    name = "airspeed_sim"
    rate_hz = AIRSPEED_RATE_HZ

    def __init__(self, bus: Bus, params: Parameters, model: VehicleModel, rng: random.Random,
                 home_alt_m: float = 488.0, noise_mps: float = AIRSPEED_NOISE_MPS) -> None:
        self.model = model
        self.enabled = getattr(model, "vehicle_type", "") == "fixedwing"
        self.home_alt_m = float(home_alt_m)
        self.noise_mps = noise_mps
        self._gauss = Gauss(rng)
        self._pub = bus.advertise(differential_pressure)
        self.failure = FAILURE_OK
        self._last = (0.0, 15.0)

    def inject_failure(self, sensor: str, mode: str) -> None:
        """``sensor`` must be "airspeed" (KeyError otherwise); ``mode`` "ok" | "off" | "stuck"."""
        if sensor != "airspeed":
            raise KeyError(f"the airspeed model has no sensor {sensor!r}")
        self.failure = check_failure_mode(mode)

    def pitot_speed(self) -> float:
        """True air-relative speed along body x, m/s (no noise)."""
        m = self.model
        wn, we = getattr(getattr(m, "config", None), "wind_ne", (0.0, 0.0))
        vn, ve, vd = m.velocity_ned
        vn -= wn
        ve -= we
        qw, qx, qy, qz = m.q
        return ((1.0 - 2.0 * (qy * qy + qz * qz)) * vn + 2.0 * (qx * qy + qw * qz) * ve
                + 2.0 * (qx * qz - qw * qy) * vd)

    def update(self, now_us: int) -> None:
        mode = self.failure
        if not self.enabled or mode == FAILURE_OFF:
            return
        if mode == FAILURE_STUCK:
            dp, temperature = self._last
        else:
            alt = self.home_alt_m - self.model.position_ned[2]
            v = self.pitot_speed() + self.noise_mps * self._gauss()
            dp = math.copysign(0.5 * isa_air_density(alt) * v * v, v)
            temperature = ISA_T0_K - ISA_LAPSE_K_PER_M * alt + ABSOLUTE_ZERO_C
            self._last = (dp, temperature)
        self._pub.publish(DifferentialPressure(now_us, now_us, DEVICE_ID_AIRSPEED, dp, temperature, 0))
