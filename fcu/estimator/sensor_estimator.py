"""The estimate from raw sensors (``sensor_gyro``/``accel``/``mag``/``baro``/``gps``), as ekf2.

Fed sample by sample by :class:`fcu.estimator.module.EstimatorModule`, whoever published the
samples (the built-in world's sensor models or the external-simulator bridge):

* **Rates** (every gyro sample, IMU_GYRO_RATEMAX): gyro − estimated bias; the derivative is
  the sample difference low-passed at IMU_DGYRO_CUTOFF (30 Hz, PX4 ``vehicle_angular_velocity``).
* **Attitude** (every 1/IMU_INTEG_RATE s, from the mean of the gyro samples since the last step
  and of the accel samples given, the module gives the newest one per step):
  :class:`fcu.estimator.attitude_filter.AttitudeFilter` (Mahony) with the newest mag sample,
  tilt-aided by the velocity fusion once GNSS is fused. Needs both gyro and accel: with
  either missing for :data:`IMU_TIMEOUT_US` nothing is published (PX4's ekf2 runs on the IMU).
* **Position** (predicted every second attitude step, i.e. EKF2_PREDICT_US's 100 Hz, with the
  mean specific force of both; published every :data:`POSITION_PERIOD_US`):
  :class:`fcu.estimator.position_filter.PositionFilter`. The attitude filter's tilt correction is
  recomputed every second step too (see its ``correct``). A GNSS sample is fused when it passes
  PX4's EKF2_REQ_* defaults (3D fix, eph ≤ 3 m, epv ≤ 5 m, ≥ 6 satellites, speed accuracy
  ≤ 0.5 m/s; PX4's 10 s of good data before the first use, EKF2_REQ_GPS_H, is not modelled).
  The first one sets the local origin (ref_lat/ref_lon there, ref_alt so that the current height
  estimate is kept), as ekf2.
* **Validity** (PX4 ``vehicle_local_position`` flags): horizontal position/velocity valid while
  GNSS was fused within EKF2_NOAID_TOUT (5 s; dead reckoning in between), vertical while GNSS
  height or baro was fused within the same time; xy_global/z_global once the origin is set;
  heading_good_for_control once the heading was aligned from the magnetometer and while mag
  samples arrive (within the same 5 s). eph/epv: see the position filter.
"""

from __future__ import annotations

import math

from fcu.estimator.attitude_filter import AttitudeFilter
from fcu.estimator.geomag import earth_field
from fcu.estimator.position_filter import HGT_REF_GPS, PositionFilter
from fcu.geo import MapProjection
from fcu.msg.estimate import (
    VehicleAngularVelocity,
    VehicleAttitude,
    VehicleGlobalPosition,
    VehicleLocalPosition,
)
from fcu.msg.sensors import SensorAccel, SensorBaro, SensorGps, SensorGyro, SensorMag

POSITION_PERIOD_US = 10_000
"""EKF2_PREDICT_US default: vehicle_local_position at 100 Hz."""
IMU_TIMEOUT_US = 50_000
NOAID_TIMEOUT_US = 5_000_000
"""EKF2_NOAID_TOUT default."""
DGYRO_CUTOFF_HZ = 30.0
"""IMU_DGYRO_CUTOFF default."""
REQ_EPH_M, REQ_EPV_M, REQ_NSATS, REQ_SACC_M_S = 3.0, 5.0, 6, 0.5
"""EKF2_REQ_EPH / _EPV / _NSATS / _SACC defaults."""
EPH_SCALE = 0.5
"""Steady-state noise reduction of the fused position against the receiver's eph/epv."""
DEAD_RECKONING_GROWTH_M_S = 1.0
GRAVITY_REFERENCE_ACC = 0.1
"""m/s²: below this estimated horizontal acceleration (low-passed, :data:`ACC_H_TAU_S`) the
tilt reference blends towards plain gravity (quieter than the GNSS-aided one in hover)."""
ACC_H_TAU_S = 0.3
_BARO_T0, _BARO_L, _BARO_P0, _BARO_INV_EXP = 288.15, 0.0065, 101325.0, 1.0 / 5.25588


def baro_altitude_m(pressure_pa: float) -> float:
    """ISA altitude AMSL of a static pressure (PX4 ``sensors``' baro altitude, QNH 1013.25)."""
    return (_BARO_T0 / _BARO_L) * (1.0 - (pressure_pa / _BARO_P0) ** _BARO_INV_EXP)


class SensorEstimator:
    """Sensor samples in, estimate messages out (see the module docstring).

    Args:
        gyro_rate_hz: IMU_GYRO_RATEMAX; integ_rate_hz: IMU_INTEG_RATE.
        hgt_ref: EKF2_HGT_REF (0 baro, 1 GNSS).
        home_lat_deg, home_lon_deg: where the declination is looked up before a GNSS fix.
    """

    def __init__(self, gyro_rate_hz: float = 400.0, integ_rate_hz: float = 200.0,
                 hgt_ref: int = HGT_REF_GPS, home_lat_deg: float = 47.397742,
                 home_lon_deg: float = 8.545594) -> None:
        self.att = AttitudeFilter(math.radians(earth_field(home_lat_deg, home_lon_deg).declination_deg))
        self.pos = PositionFilter(hgt_ref)
        self.attitude_period_us = round(1e6 / integ_rate_hz)
        self._d_alpha_dt = 1.0 / (2.0 * math.pi * DGYRO_CUTOFF_HZ)
        self._sgx = self._sgy = self._sgz = 0.0
        self._sax = self._say = self._saz = 0.0
        self._n_g = 0
        self._n_a = 0
        self._mag: tuple[float, float, float] | None = None
        self._last_step_us: int | None = None
        self.next_step_us = 0
        """When the next attitude step is due (µs; 0 = at the first sample)."""
        self._last_gyro_us = -(1 << 62)
        self._last_accel_us = -(1 << 62)
        self._prev_rates: tuple[float, float, float] | None = None
        self._prev_gyro_us = 0
        self._deriv = (0.0, 0.0, 0.0)
        self._d_dt_us = 0
        self._d_gain = self._d_inv = 0.0
        self.projection: MapProjection | None = None
        self.ref_alt = 0.0
        self.ref_timestamp_us = 0
        self.gps_fused_us = -(1 << 62)
        self.hgt_fused_us = -(1 << 62)
        self.mag_us = -(1 << 62)
        self._mag_interval_s = 0.0
        self._last_gps_us: int | None = None
        self._gps_eph = self._gps_epv = 1.0
        self._next_pos_us: int | None = None
        self._step_n = 0
        self._acc_h_lp = 0.0
        self._gravity_weight = 1.0
        self._pred_acc = (0.0, 0.0, 0.0)
        self._pred_dt = 0.0
        self.attitude_published_us = -(1 << 62)

    # -- IMU -------------------------------------------------------------------------------

    def add_accel(self, m: SensorAccel) -> None:
        self._sax += m.x
        self._say += m.y
        self._saz += m.z
        self._n_a += 1
        self._last_accel_us = m.timestamp_sample_us or m.timestamp_us

    def add_gyro(self, m: SensorGyro) -> VehicleAngularVelocity:
        """Accumulate a gyro sample; returns the ``vehicle_angular_velocity`` it gives."""
        gx, gy, gz = m.x, m.y, m.z
        self._sgx += gx
        self._sgy += gy
        self._sgz += gz
        self._n_g += 1
        t = m.timestamp_sample_us or m.timestamp_us
        self._last_gyro_us = t
        bx, by, bz = self.att.bias
        rx, ry, rz = r = (gx - bx, gy - by, gz - bz)
        prev = self._prev_rates
        t_prev = self._prev_gyro_us
        if prev is not None and t > t_prev:
            if t - t_prev != self._d_dt_us:
                self._d_dt_us = t - t_prev
                dt = (t - t_prev) * 1e-6
                self._d_gain = dt / (dt + self._d_alpha_dt)
                self._d_inv = 1.0 / dt
            a, inv = self._d_gain, self._d_inv
            px, py, pz = prev
            d0, d1, d2 = self._deriv
            self._deriv = d = (d0 + a * ((rx - px) * inv - d0), d1 + a * ((ry - py) * inv - d1),
                               d2 + a * ((rz - pz) * inv - d2))
        else:
            d = self._deriv
        self._prev_rates = r
        self._prev_gyro_us = t
        return VehicleAngularVelocity(m.timestamp_us, t, r, d, True)

    def add_mag(self, m: SensorMag) -> None:
        t = m.timestamp_sample_us or m.timestamp_us
        dt = (t - self.mag_us) * 1e-6
        self._mag_interval_s = dt if 0.0 < dt < 0.5 else 0.0
        self._mag = (m.x, m.y, m.z)
        self.mag_us = t

    def imu_alive(self, now_us: int) -> bool:
        return (now_us - self._last_gyro_us <= IMU_TIMEOUT_US
                and now_us - self._last_accel_us <= IMU_TIMEOUT_US)

    def attitude_step(self, now_us: int) -> VehicleAttitude | None:
        """Run the filters if an attitude step is due and both IMU sensors delivered; returns
        the ``vehicle_attitude`` to publish, or None."""
        nxt = self.next_step_us
        if now_us < nxt:
            return None
        if self._n_g == 0 or self._n_a == 0 or not self.imu_alive(now_us):
            return None
        nxt = (now_us if nxt == 0 else nxt) + self.attitude_period_us
        self.next_step_us = nxt if nxt > now_us else now_us + self.attitude_period_us
        ig, ia = 1.0 / self._n_g, 1.0 / self._n_a
        gyro = (self._sgx * ig, self._sgy * ig, self._sgz * ig)
        accel = (self._sax * ia, self._say * ia, self._saz * ia)
        self._sgx = self._sgy = self._sgz = self._sax = self._say = self._saz = 0.0
        self._n_g = self._n_a = 0
        last = self._last_step_us
        self._last_step_us = now_us
        att = self.att
        mag, self._mag = self._mag, None
        if not att.initialised:
            att.init(accel, mag)
            return VehicleAttitude(now_us, now_us, att.q, True)
        dt = (now_us - last) * 1e-6 if last is not None and now_us > last else self.attitude_period_us * 1e-6
        if dt > 0.1:
            dt = 0.1
        pos = self.pos
        self._step_n = n = self._step_n + 1
        first = n & 1
        aided = pos.acc_correction_ned if now_us - self.gps_fused_us <= 500_000 else None
        if first:
            ah = math.sqrt(pos.ax * pos.ax + pos.ay * pos.ay)
            self._acc_h_lp += (2.0 * dt / (2.0 * dt + ACC_H_TAU_S)) * (ah - self._acc_h_lp)
            w = 1.0 - self._acc_h_lp / GRAVITY_REFERENCE_ACC
            self._gravity_weight = 0.0 if w < 0.0 else w
        att.update(dt, gyro, accel, mag, aided, self._mag_interval_s, bool(first), 2, self._gravity_weight)
        ax, ay, az = accel
        if first:
            self._pred_acc = accel
            self._pred_dt = dt
        else:
            px, py, pz = self._pred_acc
            pos.predict(dt + self._pred_dt, att.q, (0.5 * (ax + px), 0.5 * (ay + py), 0.5 * (az + pz)))
        self.attitude_published_us = now_us
        return VehicleAttitude(now_us, now_us, att.q, True)

    # -- aiding ----------------------------------------------------------------------------

    def add_baro(self, m: SensorBaro) -> None:
        p = m.pressure
        if not p > 0.0 or p != p:
            return
        self.pos.fuse_baro(baro_altitude_m(p))
        self.hgt_fused_us = m.timestamp_sample_us or m.timestamp_us

    def add_gps(self, m: SensorGps) -> bool:
        """Fuse a GNSS sample if it passes the quality checks; returns whether it was fused."""
        if (m.fix_type < 3 or not m.eph <= REQ_EPH_M or not m.epv <= REQ_EPV_M
                or m.satellites_used < REQ_NSATS or (m.s_variance_m_s == m.s_variance_m_s
                                                     and m.s_variance_m_s > REQ_SACC_M_S)):
            return False
        lat, lon, alt = m.latitude_deg, m.longitude_deg, m.altitude_msl_m
        if not (math.isfinite(lat) and math.isfinite(lon) and math.isfinite(alt)):
            return False
        t = m.timestamp_sample_us or m.timestamp_us
        pos = self.pos
        if self.projection is None:
            self.projection = MapProjection(lat, lon)
            self.ref_alt = alt + (pos.z if pos.z_init else 0.0)
            self.ref_timestamp_us = t or 1
            self.att.declination_rad = math.radians(earth_field(lat, lon).declination_deg)
        x, y = self.projection.project(lat, lon)
        last = self._last_gps_us
        dt = (t - last) * 1e-6 if last is not None and t > last else 0.1
        self._last_gps_us = t
        vel = (m.vel_n_m_s, m.vel_e_m_s, m.vel_d_m_s) if m.vel_ned_valid else (pos.vx, pos.vy, pos.vz)
        pos.fuse_gps((x, y, self.ref_alt - alt), vel, min(dt, 1.0))
        self.gps_fused_us = t
        if pos.hgt_ref == HGT_REF_GPS:
            self.hgt_fused_us = t
        self._gps_eph, self._gps_epv = m.eph, m.epv
        return True

    # -- outputs ---------------------------------------------------------------------------

    def position_due(self, now_us: int) -> bool:
        nxt = self._next_pos_us
        if nxt is not None and now_us < nxt:
            return False
        nxt = (now_us if nxt is None else nxt) + POSITION_PERIOD_US
        self._next_pos_us = nxt if nxt > now_us else now_us + POSITION_PERIOD_US
        return True

    def local_position(self, now_us: int) -> VehicleLocalPosition | None:
        """The local position now, None while the IMU is not running."""
        if not self.imu_alive(now_us) or not self.att.initialised:
            return None
        pos = self.pos
        h_age = now_us - self.gps_fused_us
        v_age = now_us - self.hgt_fused_us
        xy_ok = pos.xy_init and h_age <= NOAID_TIMEOUT_US
        z_ok = pos.z_init and v_age <= NOAID_TIMEOUT_US
        origin = self.projection is not None
        grow = DEAD_RECKONING_GROWTH_M_S * 1e-6
        eph = EPH_SCALE * self._gps_eph + grow * max(0, h_age) if pos.xy_init else 1000.0
        epv = EPH_SCALE * self._gps_epv + grow * max(0, v_age) if pos.z_init else 1000.0
        att = self.att
        heading_ok = att.heading_aligned and now_us - self.mag_us <= NOAID_TIMEOUT_US
        proj = self.projection
        return VehicleLocalPosition(
            now_us, now_us, xy_ok, z_ok, xy_ok, z_ok, pos.x, pos.y, pos.z, pos.vx, pos.vy, pos.vz,
            pos.ax, pos.ay, pos.az, att.yaw, heading_ok, xy_ok and origin, z_ok and origin,
            self.ref_timestamp_us, proj.ref_lat_deg if proj else 0.0, proj.ref_lon_deg if proj else 0.0,
            self.ref_alt, -pos.z, True, eph, epv)

    def global_position(self, lpos: VehicleLocalPosition) -> VehicleGlobalPosition | None:
        """The global position matching ``lpos``; None before the origin is set."""
        proj = self.projection
        if proj is None:
            return None
        lat, lon = proj.reproject(lpos.x, lpos.y)
        alt = self.ref_alt - lpos.z
        return VehicleGlobalPosition(lpos.timestamp_us, lpos.timestamp_sample_us, lat, lon, alt, alt,
                                     lpos.eph, lpos.epv, lpos.xy_valid, lpos.z_valid)
