"""Attitude from gyro + accelerometer (+ magnetometer): a Mahony complementary filter.

State: q (body FRD → NED, Hamilton w, x, y, z) and the gyro bias b (rad/s FRD). Per step of dt:

    ω = gyro − b + Kp·e_tilt + Km·e_mag
    b ← b − Ki·(e_tilt + e_mag)·dt
    q ← normalise(q + ½·q ⊗ (0, ω)·dt)

* e_tilt = f̂ × v̂: f̂ the measured specific force direction (body), v̂ the predicted one,
  R(q)ᵀ·r̂ with r the reference specific force in NED. Without aiding r = (0, 0, −g): the
  accelerometer is taken to read gravity (wrong while accelerating). With velocity aiding the
  caller passes the acceleration the velocity fusion had to add (``acc_correction_ned``, m/s²),
  and r = R·f + c: a tilt error shows up as a velocity drift, the fusion's correction c turns
  it back into a tilt correction, and accelerating does not tilt the estimate (PX4's
  attitude_estimator_q compensates the same acceleration with GNSS velocity, ATT_ACC_COMP).
* e_mag: the heading error of the measured field against the declination, about NED down,
  from the horizontal field only (mag noise does not tilt the estimate), rotated into body.
* For :data:`FAST_CONVERGENCE_S` after initialisation the gains are :data:`FAST_GAIN_FACTOR` ×
  higher and the tilt reference is gravity (initial alignment, at rest before take-off).

Initialisation from one accel sample (roll, pitch) and one mag sample (yaw, tilt-compensated).
Plain floats throughout (400/200 Hz path).
"""

from __future__ import annotations

import math

KP_ACC = 0.5
"""rad/s per unit tilt error."""
KI_GYRO_BIAS = 0.05
"""1/s² gyro bias learning gain."""
KP_MAG = 0.2
"""rad/s per rad of heading error."""
KI_MAG_BIAS = 0.04
"""1/s² gyro bias learning gain from the heading error (the yaw bias is seen only there)."""
FAST_CONVERGENCE_S = 3.0
FAST_GAIN_FACTOR = 10.0
MAX_BIAS_RAD_S = 0.1
"""Clamp of the gyro bias estimate (5.7 °/s)."""
_G = 9.80665


class AttitudeFilter:
    """Mahony filter (see the module docstring). ``initialised`` is False until :meth:`init`."""

    __slots__ = ("q", "bias", "initialised", "heading_aligned", "declination_rad", "_age_s", "_corr")

    def __init__(self, declination_rad: float = 0.0) -> None:
        self.q = (1.0, 0.0, 0.0, 0.0)
        self.bias = (0.0, 0.0, 0.0)
        self.initialised = False
        self.heading_aligned = False
        self.declination_rad = declination_rad
        self._age_s = 0.0
        self._corr = (0.0, 0.0, 0.0)

    def init(self, accel: tuple[float, float, float], mag: tuple[float, float, float] | None) -> None:
        """Level from the specific force ``accel`` (m/s² FRD), heading from ``mag`` (any unit,
        FRD; None = heading 0, not aligned)."""
        fx, fy, fz = accel
        roll = math.atan2(-fy, -fz)
        pitch = math.atan2(fx, math.sqrt(fy * fy + fz * fz))
        yaw = 0.0
        if mag is not None:
            mx, my, mz = mag
            cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
            mn = cp * mx + sp * sr * my + sp * cr * mz
            me = cr * my - sr * mz
            yaw = _wrap(self.declination_rad - math.atan2(me, mn))
            self.heading_aligned = True
        cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
        cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
        cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
        self.q = (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                  cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)
        self.initialised = True
        self._age_s = 0.0

    def update(self, dt: float, gyro: tuple[float, float, float], accel: tuple[float, float, float],
               mag: tuple[float, float, float] | None = None,
               acc_correction_ned: tuple[float, float, float] | None = None,
               mag_interval_s: float = 0.0, correct: bool = True, correct_every: int = 1,
               gravity_weight: float = 0.0) -> None:
        """One step: ``gyro`` rad/s, ``accel`` m/s² (body FRD, averaged over dt), ``mag`` a new
        field sample (FRD) or None, ``acc_correction_ned`` the velocity fusion's correction
        (m/s² NED) or None without velocity aiding, ``mag_interval_s`` the time since the
        previous mag sample (its correction is scaled to act over that interval).

        ``gravity_weight`` (0..1, with aiding): how much of the tilt reference is plain gravity
        (the caller raises it while the estimated acceleration is small, where gravity is the
        less noisy reference). With ``correct`` False the tilt correction of the last step is
        applied again without recomputing it (it changes slowly: the caller computes it every
        ``correct_every`` steps; the bias learning is scaled to match)."""
        qw, qx, qy, qz = self.q
        bx, by, bz = self.bias
        self._age_s += dt
        fast = FAST_GAIN_FACTOR if self._age_s < FAST_CONVERGENCE_S else 1.0
        if fast > 1.0 or acc_correction_ned is None:
            gravity_weight = 1.0
        if not correct:
            ex, ey, ez = self._corr
        else:
            ex = ey = ez = 0.0
            fx, fy, fz = accel
            fn = math.sqrt(fx * fx + fy * fy + fz * fz)
            if fn > 1e-3:
                inv = 1.0 / fn
                fx, fy, fz = fx * inv, fy * inv, fz * inv
                if gravity_weight > 0.0:
                    # predicted direction of the specific force (0, 0, -1) NED, in body
                    vx = -2.0 * (qx * qz - qw * qy)
                    vy = -2.0 * (qy * qz + qw * qx)
                    vz = -(1.0 - 2.0 * (qx * qx + qy * qy))
                    w = gravity_weight
                    ex = w * (fy * vz - fz * vy)
                    ey = w * (fz * vx - fx * vz)
                    ez = w * (fx * vy - fy * vx)
                if gravity_weight < 1.0:
                    cn, ce, cd = acc_correction_ned
                    # R^T c / |f|, added to the measured direction
                    vx = fx + ((1.0 - 2.0 * (qy * qy + qz * qz)) * cn + 2.0 * (qx * qy + qw * qz) * ce
                               + 2.0 * (qx * qz - qw * qy) * cd) * inv
                    vy = fy + (2.0 * (qx * qy - qw * qz) * cn + (1.0 - 2.0 * (qx * qx + qz * qz)) * ce
                               + 2.0 * (qy * qz + qw * qx) * cd) * inv
                    vz = fz + (2.0 * (qx * qz + qw * qy) * cn + 2.0 * (qy * qz - qw * qx) * ce
                               + (1.0 - 2.0 * (qx * qx + qy * qy)) * cd) * inv
                    vn = math.sqrt(vx * vx + vy * vy + vz * vz)
                    if vn > 1e-3:
                        w = (1.0 - gravity_weight) / vn
                        ex += w * (fy * vz - fz * vy)
                        ey += w * (fz * vx - fx * vz)
                        ez += w * (fx * vy - fy * vx)
                ki = KI_GYRO_BIAS * dt * correct_every
                bx = _clamp(bx - ki * ex)
                by = _clamp(by - ki * ey)
                bz = _clamp(bz - ki * ez)
                k = KP_ACC * fast
                ex, ey, ez = k * ex, k * ey, k * ez
            self._corr = (ex, ey, ez)
        if mag is not None:
            mx, my, mz = mag
            # the measured field in NED by the estimate
            mn = ((1.0 - 2.0 * (qy * qy + qz * qz)) * mx + 2.0 * (qx * qy - qw * qz) * my
                  + 2.0 * (qx * qz + qw * qy) * mz)
            me = (2.0 * (qx * qy + qw * qz) * mx + (1.0 - 2.0 * (qx * qx + qz * qz)) * my
                  + 2.0 * (qy * qz - qw * qx) * mz)
            if mn * mn + me * me > 1e-12:
                if not self.heading_aligned:
                    self._realign_heading(mn, me)
                    qw, qx, qy, qz = self.q
                else:
                    err = _wrap(math.atan2(me, mn) - self.declination_rad)
                    scale = mag_interval_s / dt if mag_interval_s > dt else 1.0
                    # the heading error as a rotation about NED down, in body: R^T (0, 0, -err)
                    mbx = -2.0 * (qx * qz - qw * qy) * err
                    mby = -2.0 * (qy * qz + qw * qx) * err
                    mbz = -(1.0 - 2.0 * (qx * qx + qy * qy)) * err
                    k = KP_MAG * fast * scale
                    ex += k * mbx
                    ey += k * mby
                    ez += k * mbz
                    ki = KI_MAG_BIAS * dt * scale
                    bx = _clamp(bx - ki * mbx)
                    by = _clamp(by - ki * mby)
                    bz = _clamp(bz - ki * mbz)
        gx, gy, gz = gyro
        wx, wy, wz = gx - bx + ex, gy - by + ey, gz - bz + ez
        h = 0.5 * dt
        nw = qw + h * (-qx * wx - qy * wy - qz * wz)
        nx = qx + h * (qw * wx + qy * wz - qz * wy)
        ny = qy + h * (qw * wy - qx * wz + qz * wx)
        nz = qz + h * (qw * wz + qx * wy - qy * wx)
        inv = 1.0 / math.sqrt(nw * nw + nx * nx + ny * ny + nz * nz)
        if nw < 0.0:
            inv = -inv
        self.q = (nw * inv, nx * inv, ny * inv, nz * inv)
        self.bias = (bx, by, bz)

    def _realign_heading(self, mn: float, me: float) -> None:
        """Rotate the estimate about NED down so the field's heading matches the declination."""
        dyaw = self.declination_rad - math.atan2(me, mn)
        c, s = math.cos(0.5 * dyaw), math.sin(0.5 * dyaw)
        qw, qx, qy, qz = self.q
        self.q = (c * qw - s * qz, c * qx - s * qy, c * qy + s * qx, c * qz + s * qw)
        self.heading_aligned = True
        self._age_s = 0.0

    @property
    def yaw(self) -> float:
        """Heading, rad (−π..π)."""
        qw, qx, qy, qz = self.q
        return math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _clamp(b: float) -> float:
    return MAX_BIAS_RAD_S if b > MAX_BIAS_RAD_S else -MAX_BIAS_RAD_S if b < -MAX_BIAS_RAD_S else b
