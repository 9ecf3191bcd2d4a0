"""Small float-only vector/quaternion helpers for the multicopter controllers.

Quaternions are Hamilton (w, x, y, z) tuples rotating body FRD → NED, like PX4's ``Quatf``.
Vectors are 3-tuples. Nothing here allocates numpy objects: these run at 100–400 Hz.
Behaviour follows PX4's ``matrix`` library and ``mc_pos_control/PositionControl/ControlMath``.
"""

from __future__ import annotations

import math

from fcu.msg._types import Quat, Vec3

FLT_EPSILON = 1.1920929e-07
ONE_G = 9.80665
"""m/s², PX4's CONSTANTS_ONE_G."""
_TWO_PI = 2.0 * math.pi


def is_finite3(v: Vec3) -> bool:
    return math.isfinite(v[0]) and math.isfinite(v[1]) and math.isfinite(v[2])


def q_mul(a: Quat, b: Quat) -> Quat:
    """Hamilton product a·b."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def q_inv(q: Quat) -> Quat:
    """Inverse of a unit quaternion (its conjugate)."""
    return (q[0], -q[1], -q[2], -q[3])


def q_normalized(q: Quat) -> Quat:
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if n < FLT_EPSILON or not math.isfinite(n):
        return (1.0, 0.0, 0.0, 0.0)
    return (q[0] / n, q[1] / n, q[2] / n, q[3] / n)


def q_canonical(q: Quat) -> Quat:
    """The same rotation with w ≥ 0 (PX4 ``canonical()``)."""
    if q[0] < 0.0:
        return (-q[0], -q[1], -q[2], -q[3])
    if q[0] == 0.0:
        for c in q[1:]:
            if c != 0.0:
                return (-q[0], -q[1], -q[2], -q[3]) if c < 0.0 else q
    return q


def q_dcm_z(q: Quat) -> Vec3:
    """Body z axis expressed in the world frame (third column of R(q))."""
    w, x, y, z = q
    return (2.0 * (x * z + w * y), 2.0 * (y * z - w * x), w * w - x * x - y * y + z * z)


def q_world_z_in_body(q: Quat) -> Vec3:
    """World z axis expressed in the body frame (third column of R(q)ᵀ)."""
    w, x, y, z = q
    return (2.0 * (x * z - w * y), 2.0 * (y * z + w * x), w * w - x * x - y * y + z * z)


def q_from_two_vectors(src: Vec3, dst: Vec3, eps: float = 1e-5) -> Quat:
    """Shortest-arc rotation taking ``src`` onto ``dst`` (PX4 ``Quatf(src, dst)``)."""
    cx = src[1] * dst[2] - src[2] * dst[1]
    cy = src[2] * dst[0] - src[0] * dst[2]
    cz = src[0] * dst[1] - src[1] * dst[0]
    dot = src[0] * dst[0] + src[1] * dst[1] + src[2] * dst[2]
    if math.sqrt(cx * cx + cy * cy + cz * cz) < eps and dot < 0.0:
        ax, ay, az = abs(src[0]), abs(src[1]), abs(src[2])
        if ax < ay:
            c = (0.0, src[2], -src[1]) if ax < az else (src[1], -src[0], 0.0)
        else:
            c = (-src[2], 0.0, src[0]) if ay < az else (src[1], -src[0], 0.0)
        n = math.sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2])
        return q_normalized((0.0, c[0] / n, c[1] / n, c[2] / n))
    ns = src[0] * src[0] + src[1] * src[1] + src[2] * src[2]
    nd = dst[0] * dst[0] + dst[1] * dst[1] + dst[2] * dst[2]
    return q_normalized((dot + math.sqrt(ns * nd), cx, cy, cz))


def q_from_dcm_columns(bx: Vec3, by: Vec3, bz: Vec3) -> Quat:
    """Quaternion of the rotation matrix whose columns are bx, by, bz (PX4 ``Quatf(Dcmf)``)."""
    r00, r10, r20 = bx
    r01, r11, r21 = by
    r02, r12, r22 = bz
    tr = r00 + r11 + r22
    if tr > 0.0:
        s = math.sqrt(tr + 1.0)
        w = s * 0.5
        s = 0.5 / s
        return (w, (r21 - r12) * s, (r02 - r20) * s, (r10 - r01) * s)
    # largest diagonal element decides the stable branch
    if r00 >= r11 and r00 >= r22:
        s = math.sqrt(1.0 + r00 - r11 - r22)
        x = s * 0.5
        s = 0.5 / s
        return ((r21 - r12) * s, x, (r01 + r10) * s, (r02 + r20) * s)
    if r11 >= r22:
        s = math.sqrt(1.0 + r11 - r00 - r22)
        y = s * 0.5
        s = 0.5 / s
        return ((r02 - r20) * s, (r01 + r10) * s, y, (r12 + r21) * s)
    s = math.sqrt(1.0 + r22 - r00 - r11)
    z = s * 0.5
    s = 0.5 / s
    return ((r10 - r01) * s, (r02 + r20) * s, (r12 + r21) * s, z)


def q_from_euler(roll: float, pitch: float, yaw: float) -> Quat:
    """Quaternion from Tait-Bryan z-y-x angles (rad), as PX4 ``Quatf(Eulerf)``."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy)


def q_to_euler(q: Quat) -> tuple[float, float, float]:
    """(roll, pitch, yaw) rad of a unit quaternion (z-y-x)."""
    w, x, y, z = q
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    sp = 2.0 * (w * y - z * x)
    pitch = math.asin(max(-1.0, min(1.0, sp)))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def q_yaw(q: Quat) -> float:
    w, x, y, z = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def bodyz_to_attitude(body_z: Vec3, yaw_sp: float) -> Quat:
    """Attitude whose body z axis is ``body_z`` (NED) and whose heading is ``yaw_sp`` (rad).

    As PX4 ``ControlMath::bodyzToAttitude``: a zero vector means level; the nose stays forward
    when inverted; a horizontal body z makes yaw undefined (body x set to down).
    """
    bzx, bzy, bzz = body_z
    n2 = bzx * bzx + bzy * bzy + bzz * bzz
    if n2 < FLT_EPSILON:
        bzz = 1.0
        n2 = bzx * bzx + bzy * bzy + 1.0
    n = math.sqrt(n2)
    bzx, bzy, bzz = bzx / n, bzy / n, bzz / n
    ycx, ycy = -math.sin(yaw_sp), math.cos(yaw_sp)
    # body_x = y_C × body_z (y_C has zero z)
    bxx = ycy * bzz
    bxy = -ycx * bzz
    bxz = ycx * bzy - ycy * bzx
    if bzz < 0.0:
        bxx, bxy, bxz = -bxx, -bxy, -bxz
    if abs(bzz) < 0.000001:
        bxx, bxy, bxz = 0.0, 0.0, 1.0
    n = math.sqrt(bxx * bxx + bxy * bxy + bxz * bxz)
    bxx, bxy, bxz = bxx / n, bxy / n, bxz / n
    # body_y = body_z × body_x
    byx = bzy * bxz - bzz * bxy
    byy = bzz * bxx - bzx * bxz
    byz = bzx * bxy - bzy * bxx
    tr = bxx + byy + bzz
    if not tr > 0.0:
        return q_normalized(q_from_dcm_columns((bxx, bxy, bxz), (byx, byy, byz), (bzx, bzy, bzz)))
    # q_normalized(q_from_dcm_columns(...)) for a positive trace, inlined
    s = math.sqrt(tr + 1.0)
    w = s * 0.5
    s = 0.5 / s
    x, y, z = (byz - bzy) * s, (bzx - bxz) * s, (bxy - byx) * s
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if n < FLT_EPSILON or not math.isfinite(n):
        return (1.0, 0.0, 0.0, 0.0)
    return (w / n, x / n, y / n, z / n)


def limit_tilt(body_unit: Vec3, world_unit: Vec3, max_angle: float) -> Vec3:
    """Rotate ``body_unit`` towards ``world_unit`` so the angle between them is ≤ max_angle (rad)."""
    dot = body_unit[0] * world_unit[0] + body_unit[1] * world_unit[1] + body_unit[2] * world_unit[2]
    # acos(max(-1, min(1, dot))) and min(angle, max_angle), with the builtins' NaN behaviour
    c = 1.0 if not dot < 1.0 else dot
    angle = math.acos(c if c > -1.0 else -1.0)
    if max_angle < angle:
        angle = max_angle
    rx = body_unit[0] - dot * world_unit[0]
    ry = body_unit[1] - dot * world_unit[1]
    rz = body_unit[2] - dot * world_unit[2]
    r2 = rx * rx + ry * ry + rz * rz
    if r2 < FLT_EPSILON:
        rx = 1.0
        r2 = rx * rx + ry * ry + rz * rz
    rn = math.sqrt(r2)
    c, s = math.cos(angle), math.sin(angle)
    return (c * world_unit[0] + s * rx / rn, c * world_unit[1] + s * ry / rn, c * world_unit[2] + s * rz / rn)


def constrain_xy(v0: tuple[float, float], v1: tuple[float, float], max_norm: float) -> tuple[float, float]:
    """v0 + v1 limited to ``max_norm``, giving v0 priority (PX4 ``ControlMath::constrainXY``)."""
    sx, sy = v0[0] + v1[0], v0[1] + v1[1]
    if math.hypot(sx, sy) <= max_norm:
        return (sx, sy)
    n0 = math.hypot(v0[0], v0[1])
    if n0 >= max_norm:
        return (v0[0] / n0 * max_norm, v0[1] / n0 * max_norm)
    if math.hypot(v1[0] - v0[0], v1[1] - v0[1]) < 0.001:
        return (v0[0] / n0 * max_norm, v0[1] / n0 * max_norm) if n0 > 0.0 else (0.0, 0.0)
    n1 = math.hypot(v1[0], v1[1])
    if n0 < 0.001:
        return (v1[0] / n1 * max_norm, v1[1] / n1 * max_norm)
    ux, uy = v1[0] / n1, v1[1] / n1
    m = ux * v0[0] + uy * v0[1]
    c = v0[0] * v0[0] + v0[1] * v0[1] - max_norm * max_norm
    s = -m + math.sqrt(m * m - c)
    return (v0[0] + ux * s, v0[1] + uy * s)


def wrap_pi(angle: float) -> float:
    """Angle wrapped to [-π, π)."""
    if -math.pi <= angle < math.pi:
        return angle
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class AlphaFilter:
    """First-order low-pass ``y += α(x − y)``, α = dt / (dt + 1/(2π f_c)) (PX4 ``AlphaFilter``).

    A cutoff ≤ 0 disables the filter (output = input).
    """

    __slots__ = ("cutoff_hz", "state", "_tau")

    def __init__(self, cutoff_hz: float = 0.0, state: float = 0.0) -> None:
        self.state = state
        self.set_cutoff(cutoff_hz)

    def set_cutoff(self, cutoff_hz: float) -> None:
        self.cutoff_hz = cutoff_hz
        self._tau = 1.0 / (2.0 * math.pi * cutoff_hz) if cutoff_hz > 0.0 else 0.0

    def reset(self, state: float = 0.0) -> None:
        self.state = state

    def update(self, sample: float, dt: float) -> float:
        if self._tau <= 0.0:
            self.state = sample
            return sample
        self.state += dt / (dt + self._tau) * (sample - self.state)
        return self.state


class VelocityDerivative:
    """Low-passed finite difference of a velocity (PX4 controllib ``BlockDerivative``).

    The first sample after a reset gives 0. ``cutoff_hz`` ≤ 0 disables the low-pass.
    """

    __slots__ = ("cutoff_hz", "_prev", "_state", "_init")

    def __init__(self, cutoff_hz: float) -> None:
        self.cutoff_hz = cutoff_hz
        self.reset()

    def reset(self) -> None:
        self._prev = 0.0
        self._state = math.nan
        self._init = False

    def update(self, value: float, dt: float) -> float:
        if self._init:
            raw = (value - self._prev) / dt
        else:
            raw = 0.0
            self._init = True
        self._prev = value
        fc = self.cutoff_hz
        if fc <= 0.0:
            self._state = raw
            return raw
        state = self._state
        if state - state != 0.0:  # not finite
            state = raw
        b = _TWO_PI * fc * dt
        a = b / (1.0 + b)
        state = a * raw + (1.0 - a) * state
        self._state = state
        return state
