"""Position and velocity (local NED) from the IMU, GNSS and the barometer: a fixed-gain filter.

Per axis the state is position p (m) and velocity v (m/s), plus the vertical accelerometer bias
b_z (m/s²) and the barometer's offset to the height reference (m).

* :meth:`PositionFilter.predict` (each attitude step, 200 Hz): the specific force rotated to NED
  plus gravity is the kinematic acceleration a; v += (a − b)·dt, p += v·dt.
* :meth:`PositionFilter.fuse_gps` (10 Hz): position innovation i_p = p_gps − p and velocity
  innovation i_v = v_gps − v correct p += L_P·i_p, v += L_VP·i_p + L_V·i_v (horizontal, and
  vertical with EKF2_HGT_REF = GPS); b_z learns from the vertical velocity innovation. The
  velocity correction divided by the GNSS interval is kept as :attr:`acc_correction_ned` (m/s²):
  the attitude filter's tilt aiding.
* :meth:`PositionFilter.fuse_baro` (50 Hz): height innovation of the barometric altitude (less
  its offset) corrects z and v_z; with EKF2_HGT_REF = GPS the offset slowly follows GPS height
  (as PX4's baro bias estimator), with EKF2_HGT_REF = baro the barometer is the height reference.

The gains are a steady-state Kalman gain rounded for SITL's sensor noise (cm-level GNSS, 1 Pa
baro): per-update time constants ≈ 0.3–0.5 s. PX4's EKF2 is a 24-state delayed-horizon EKF;
this is not, and has no covariance: the accuracies it reports (eph/epv) are the receiver's
scaled by the filter's steady-state noise reduction, growing at 1 m/s while unaided.
"""

from __future__ import annotations

L_P = 0.25
L_VP = 0.3
L_V = 0.3
L_BZ = 0.02
L_BARO_Z = 0.05
L_BARO_V = 0.1
L_BARO_OFFSET = 0.002
L_BARO_BIAS = 0.002
BARO_OFFSET_FAST_SAMPLES = 250
"""With GNSS height as reference, the first samples average the baro offset (5 s at 50 Hz)."""
HGT_REF_BARO = 0
HGT_REF_GPS = 1
MAX_ACC_BIAS = 1.0
_G = 9.80665


class PositionFilter:
    """See the module docstring. ``xy_init`` / ``z_init`` say whether horizontal / vertical
    states were initialised from a measurement."""

    __slots__ = ("x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az", "bias_z", "baro_offset",
                 "xy_init", "z_init", "acc_correction_ned", "hgt_ref", "_baro_n")

    def __init__(self, hgt_ref: int = HGT_REF_GPS) -> None:
        self.x = self.y = self.z = 0.0
        self.vx = self.vy = self.vz = 0.0
        self.ax = self.ay = self.az = 0.0
        self.bias_z = 0.0
        self.baro_offset: float | None = None
        self.xy_init = False
        self.z_init = False
        self.acc_correction_ned: tuple[float, float, float] | None = None
        self.hgt_ref = hgt_ref
        self._baro_n = 0

    def predict(self, dt: float, q: tuple[float, float, float, float], f: tuple[float, float, float]) -> None:
        """Integrate the specific force ``f`` (m/s² FRD, mean over dt) with attitude ``q``."""
        qw, qx, qy, qz = q
        fx, fy, fz = f
        ax = ((1.0 - 2.0 * (qy * qy + qz * qz)) * fx + 2.0 * (qx * qy - qw * qz) * fy
              + 2.0 * (qx * qz + qw * qy) * fz)
        ay = (2.0 * (qx * qy + qw * qz) * fx + (1.0 - 2.0 * (qx * qx + qz * qz)) * fy
              + 2.0 * (qy * qz - qw * qx) * fz)
        az = (2.0 * (qx * qz - qw * qy) * fx
              + 2.0 * (qy * qz + qw * qx) * fy + (1.0 - 2.0 * (qx * qx + qy * qy)) * fz)
        az += _G - self.bias_z
        self.ax, self.ay, self.az = ax, ay, az
        vx = self.vx + ax * dt
        vy = self.vy + ay * dt
        vz = self.vz + az * dt
        self.x += 0.5 * (self.vx + vx) * dt
        self.y += 0.5 * (self.vy + vy) * dt
        self.z += 0.5 * (self.vz + vz) * dt
        self.vx, self.vy, self.vz = vx, vy, vz

    def fuse_gps(self, pos_ned: tuple[float, float, float], vel_ned: tuple[float, float, float],
                 dt_s: float) -> None:
        """A GNSS sample: position local NED m, velocity NED m/s; ``dt_s`` since the last one."""
        px, py, pz = pos_ned
        mvx, mvy, mvz = vel_ned
        use_z = self.hgt_ref == HGT_REF_GPS or not self.z_init
        if not self.xy_init:
            self.x, self.y, self.vx, self.vy = px, py, mvx, mvy
            self.xy_init = True
            if use_z:
                self.z, self.vz = pz, mvz
                self.z_init = True
            self.acc_correction_ned = (0.0, 0.0, 0.0)
            return
        ix, iy, iz = px - self.x, py - self.y, pz - self.z
        jx, jy, jz = mvx - self.vx, mvy - self.vy, mvz - self.vz
        self.x += L_P * ix
        self.y += L_P * iy
        dvx = L_VP * ix + L_V * jx
        dvy = L_VP * iy + L_V * jy
        dvz = L_V * jz
        if use_z:
            self.z += L_P * iz
            dvz += L_VP * iz
        self.vx += dvx
        self.vy += dvy
        self.vz += dvz
        b = self.bias_z - L_BZ * jz
        self.bias_z = MAX_ACC_BIAS if b > MAX_ACC_BIAS else -MAX_ACC_BIAS if b < -MAX_ACC_BIAS else b
        inv = 1.0 / dt_s if dt_s > 1e-3 else 0.0
        self.acc_correction_ned = (dvx * inv, dvy * inv, dvz * inv)

    def fuse_baro(self, baro_alt_m: float) -> None:
        """A barometric altitude (m AMSL, ISA). The first one sets the offset so the baro height
        equals the current height estimate (0 if there is none yet)."""
        off = self.baro_offset
        if off is None:
            if not self.z_init:
                self.z = self.vz = 0.0
                self.z_init = True
            off = self.baro_offset = baro_alt_m + self.z
        iz = (off - baro_alt_m) - self.z
        if self.hgt_ref == HGT_REF_GPS and self.xy_init:
            n = self._baro_n = self._baro_n + 1
            self.baro_offset = off - (L_BARO_OFFSET if n > BARO_OFFSET_FAST_SAMPLES else 1.0 / n) * iz
        else:
            b = self.bias_z - L_BARO_BIAS * iz
            self.bias_z = MAX_ACC_BIAS if b > MAX_ACC_BIAS else -MAX_ACC_BIAS if b < -MAX_ACC_BIAS else b
        self.z += L_BARO_Z * iz
        self.vz += L_BARO_V * iz
