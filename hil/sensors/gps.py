"""Simulated GNSS receiver on ``sensor_gps`` (PX4 ``sensor_gps_sim``).

At :data:`GPS_RATE_HZ` (10 Hz; PX4's sim runs at 8 Hz, receivers at 5–10 Hz) from the true
state: position = truth + a Gauss–Markov error per axis, velocity NED = truth + a Gauss–Markov
error, with PX4's magnitudes (``SensorGpsSim.hpp``, re-expressed as correlation time and
stationary σ so they do not depend on the rate): position τ 0.46 s, σ 2.5 cm north/east and
3.7 cm down; velocity τ 0.20 s, σ 2.4 cm/s north/east and 2.9 cm/s down. No latency
(timestamp_sample = the truth's time), as PX4's sim.

Fix as PX4's sim: with SIM_GPS_USED ≥ 4 satellites a 3D fix (fix_type 3, eph 0.9 m, epv 1.78 m,
hdop 0.7, vdop 1.1, s_variance 0.4 m/s), else no fix (0; eph/epv/hdop/vdop 100). Latitude and
longitude project the local position around home (:class:`fcu.geo.MapProjection`), altitude
AMSL = home_alt − z (ellipsoid altitude = AMSL, as PX4's sim). One receiver: PX4's second
instance (SENS_GPS1_OFFX/Y ≠ 0) is not modelled, so no GPS2_RAW is sent.
Failures: :meth:`GpsSimModule.inject_failure` ("off" | "stuck" | "ok").
"""

from __future__ import annotations

import math
import random

from fcu.bus import Bus
from fcu.geo import MapProjection
from fcu.msg.sensors import SensorGps
from fcu.msg.topics import sensor_gps
from fcu.params import Parameters
from hil.dynamics.base import VehicleModel
from hil.sensors.noise import FAILURE_OFF, FAILURE_OK, FAILURE_STUCK, Gauss, GaussMarkov, check_failure_mode

GPS_RATE_HZ = 10.0
POS_TAU_S = 0.455
POS_SIGMA_M = (0.0246, 0.0246, 0.0369)
VEL_TAU_S = 0.203
VEL_SIGMA_M_S = (0.0238, 0.0238, 0.0285)
DEVICE_ID_GPS = 11469064
"""PX4's simulated GPS device id (DRV_GPS_DEVTYPE_SIM, simulation bus)."""


class GpsSimModule:
    """Publishes ``sensor_gps`` at 10 Hz from ``model``.

    Args:
        bus, params: bus and parameters (SIM_GPS_USED, read each sample).
        model: the simulated vehicle.
        rng: the run's random source.
        home_lat_deg, home_lon_deg, home_alt_m: the local origin.
        noise: False = exact truth (tests).
    """

    name = "gps_sim"
    rate_hz = GPS_RATE_HZ

    def __init__(self, bus: Bus, params: Parameters, model: VehicleModel, rng: random.Random,
                 home_lat_deg: float = 47.397742, home_lon_deg: float = 8.545594,
                 home_alt_m: float = 488.0, noise: bool = True) -> None:
        self.params = params
        self.model = model
        self.projection = MapProjection(home_lat_deg, home_lon_deg)
        self.home_alt_m = float(home_alt_m)
        self._gauss = Gauss(rng)
        dt = 1.0 / GPS_RATE_HZ
        k = 1.0 if noise else 0.0
        self._pos = [GaussMarkov(k * s, POS_TAU_S, dt) for s in POS_SIGMA_M]
        self._vel = [GaussMarkov(k * s, VEL_TAU_S, dt) for s in VEL_SIGMA_M_S]
        self._pub = bus.advertise(sensor_gps)
        self.failure = FAILURE_OK
        self._last: SensorGps | None = None

    def inject_failure(self, sensor: str, mode: str) -> None:
        """``sensor`` must be "gps" (KeyError otherwise); ``mode`` "ok" | "off" | "stuck"."""
        if sensor != "gps":
            raise KeyError(f"the GPS model has no sensor {sensor!r}")
        self.failure = check_failure_mode(mode)

    def update(self, now_us: int) -> None:
        mode = self.failure
        if mode == FAILURE_OFF:
            return
        last = self._last
        if mode == FAILURE_STUCK and last is not None:
            self._pub.publish(SensorGps(
                now_us, now_us, last.device_id, last.latitude_deg, last.longitude_deg,
                last.altitude_msl_m, last.altitude_ellipsoid_m, last.fix_type, last.eph, last.epv,
                last.hdop, last.vdop, last.vel_m_s, last.vel_n_m_s, last.vel_e_m_s, last.vel_d_m_s,
                last.cog_rad, last.vel_ned_valid, last.s_variance_m_s, last.satellites_used, 0))
            return
        g = self._gauss
        n0, n1 = g.pair()
        n2, n3 = g.pair()
        n4, n5 = g.pair()
        pn, pe, pd = self._pos
        vn_, ve_, vd_ = self._vel
        x, y, z = self.model.position_ned
        vx, vy, vz = self.model.velocity_ned
        lat, lon = self.projection.reproject(x + pn.step(n0), y + pe.step(n1))
        alt = self.home_alt_m - z - pd.step(n2)
        vn, ve, vd = vx + vn_.step(n3), vy + ve_.step(n4), vz + vd_.step(n5)
        sats = int(self.params["SIM_GPS_USED"]) if "SIM_GPS_USED" in self.params else 10
        if sats >= 4:
            fix, eph, epv, hdop, vdop, s_var = 3, 0.9, 1.78, 0.7, 1.1, 0.4
        else:
            fix, eph, epv, hdop, vdop, s_var = 0, 100.0, 100.0, 100.0, 100.0, 100.0
        msg = SensorGps(now_us, now_us, DEVICE_ID_GPS, lat, lon, alt, alt, fix, eph, epv, hdop, vdop,
                        math.hypot(vn, ve), vn, ve, vd, math.atan2(ve, vn), True, s_var, sats, 0)
        self._last = msg
        self._pub.publish(msg)
