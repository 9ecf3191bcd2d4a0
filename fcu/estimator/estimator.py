"""The estimate's last stage: noise, validity flags and faults, on PX4's estimate messages.

Its input is either the simulator's truth (``*_groundtruth``: passed through, optionally with
seeded white Gaussian noise EMU_EKF_*_STD and the validity flags PX4 sets) or the sensor fusion's
estimate (:mod:`fcu.estimator.sensor_estimator`); see :mod:`fcu.estimator.module` for which.
Either way the faults below, which a test injects to exercise the commander's failsafes, act
on the output.

Fault kinds (:data:`FAULT_KINDS`), each active from a given time until removed:

``"gps"``
    GNSS lost with no other horizontal aiding: xy_valid, v_xy_valid, xy_global and the global
    lat_lon_valid go false; height (baro) stays valid (z_valid, v_z_valid, z_global, alt_valid).
``"position"``
    all position and velocity invalid, local and global (horizontal and vertical).
``"height"``
    vertical position/velocity and global altitude invalid; horizontal stays valid.
``"attitude"``
    the attitude estimate is invalid: ``vehicle_attitude`` is not published (PX4's ekf2
    publishes it only while its attitude is valid) and heading_good_for_control is false.
``"heading"``
    heading_good_for_control false (yaw aiding lost); attitude still published.
``"gyro"``
    ``vehicle_angular_velocity`` is not published (gyro failure).
``"stale"``
    nothing is published at all (estimator stopped); consumers see timeouts.

Values keep following the truth while their flags are false (PX4 keeps publishing its
dead-reckoned states); PX4's dead-reckoning period before a GNSS loss invalidates the horizontal
position (EKF2_NOAID_TOUT) is not modelled: schedule the fault with ``at_us`` instead.
"""

from __future__ import annotations

import math
import random

from fcu.geo import CONSTANTS_RADIUS_OF_EARTH
from fcu.msg.estimate import (
    VehicleAngularVelocity,
    VehicleAttitude,
    VehicleGlobalPosition,
    VehicleLocalPosition,
)
from fcu.params import Parameters

FAULT_KINDS: dict[str, str] = {
    "gps": "horizontal position and velocity invalid; height stays valid",
    "position": "all position and velocity invalid",
    "height": "vertical position, velocity and altitude invalid",
    "attitude": "vehicle_attitude not published; heading not good for control",
    "heading": "heading not good for control",
    "gyro": "vehicle_angular_velocity not published",
    "stale": "nothing published",
}

_ALWAYS = -(1 << 62)


class Estimator:
    """Turns ground-truth messages into estimate messages.

    Args:
        params: the store with EMU_EKF_* (undeclared ones count as their defaults).
        rng: source of the noise; ``random.Random(0)`` if None. Draws happen only for
            non-zero noise, so with zero noise the output does not depend on it.
    """

    def __init__(self, params: Parameters, rng: random.Random | None = None) -> None:
        self.params = params
        self.rng = rng if rng is not None else random.Random(0)
        self._faults: dict[str, int] = {}
        self._gen = -1
        self._offset_xyz = (0.0, 0.0, 0.0)
        self._refresh()

    def _refresh(self) -> None:
        p = self.params
        self._gen = p.generation

        def get(name: str, default: float) -> float:
            return float(p[name]) if name in p else default

        self.pos_std = get("EMU_EKF_POS_STD", 0.0)
        self.hgt_std = get("EMU_EKF_HGT_STD", 0.0)
        self.vel_std = get("EMU_EKF_VEL_STD", 0.0)
        self.att_std = get("EMU_EKF_ATT_STD", 0.0)
        self.gyr_std = get("EMU_EKF_GYR_STD", 0.0)
        self.eph = get("EMU_EKF_EPH", 0.5)
        self.epv = get("EMU_EKF_EPV", 0.5)

    # -- faults ---------------------------------------------------------------------------

    def inject_fault(self, kind: str, active: bool = True, at_us: int | None = None) -> None:
        """Start (``active``) or end a fault of ``kind`` (see :data:`FAULT_KINDS`).

        ``at_us``: time (µs) from which a started fault acts; None = immediately.
        Raises ValueError for an unknown kind.
        """
        if kind not in FAULT_KINDS:
            raise ValueError(f"unknown fault {kind!r}; known: {', '.join(FAULT_KINDS)}")
        if active:
            self._faults[kind] = _ALWAYS if at_us is None else int(at_us)
        else:
            self._faults.pop(kind, None)

    def clear_faults(self) -> None:
        self._faults.clear()

    def active_faults(self, now_us: int) -> frozenset[str]:
        """The faults acting at ``now_us``."""
        return frozenset(k for k, t in self._faults.items() if now_us >= t)

    def _active(self, kind: str, now_us: int) -> bool:
        t = self._faults.get(kind)
        return t is not None and now_us >= t

    # -- outputs --------------------------------------------------------------------------

    def angular_velocity(self, gt: VehicleAngularVelocity, now_us: int) -> VehicleAngularVelocity | None:
        """``vehicle_angular_velocity`` from its ground truth, or None when not published.

        Without noise the ground-truth message itself is returned (messages are immutable), as
        for :meth:`attitude`.
        """
        if self.params.generation != self._gen:
            self._refresh()
        if self._faults and (self._active("stale", now_us) or self._active("gyro", now_us)):
            return None
        std = self.gyr_std
        if std <= 0.0:
            return gt
        g = self.rng.gauss
        x, y, z = gt.xyz
        return VehicleAngularVelocity(now_us, gt.timestamp_sample_us,
                                      (x + g(0.0, std), y + g(0.0, std), z + g(0.0, std)),
                                      gt.xyz_derivative, gt.valid)

    def attitude(self, gt: VehicleAttitude, now_us: int) -> VehicleAttitude | None:
        """``vehicle_attitude`` from its ground truth, or None when not published."""
        if self.params.generation != self._gen:
            self._refresh()
        if self._faults and (self._active("stale", now_us) or self._active("attitude", now_us)):
            return None
        std = self.att_std
        if std <= 0.0:
            return gt
        g = self.rng.gauss
        ex, ey, ez = 0.5 * g(0.0, std), 0.5 * g(0.0, std), 0.5 * g(0.0, std)
        w, x, y, z = gt.q
        nw = w - x * ex - y * ey - z * ez
        nx = w * ex + x + y * ez - z * ey
        ny = w * ey - x * ez + y + z * ex
        nz = w * ez + x * ey - y * ex + z
        inv = 1.0 / math.sqrt(nw * nw + nx * nx + ny * ny + nz * nz)
        q = (nw * inv, nx * inv, ny * inv, nz * inv)
        return VehicleAttitude(now_us, gt.timestamp_sample_us, q, gt.valid)

    def local_position(self, gt: VehicleLocalPosition, now_us: int,
                       keep_accuracy: bool = False) -> VehicleLocalPosition | None:
        """``vehicle_local_position`` from its ground truth (or the sensor fusion's estimate), or
        None when not published; eph/epv are EMU_EKF_EPH/EPV unless ``keep_accuracy``."""
        if self.params.generation != self._gen:
            self._refresh()
        h_bad = v_bad = head_bad = False
        if self._faults:
            if self._active("stale", now_us):
                return None
            pos = self._active("position", now_us)
            h_bad = pos or self._active("gps", now_us)
            v_bad = pos or self._active("height", now_us)
            head_bad = self._active("attitude", now_us) or self._active("heading", now_us)
        x, y, z = gt.x, gt.y, gt.z
        vx, vy, vz = gt.vx, gt.vy, gt.vz
        if self.pos_std > 0.0 or self.hgt_std > 0.0 or self.vel_std > 0.0:
            g = self.rng.gauss
            dx = g(0.0, self.pos_std) if self.pos_std > 0.0 else 0.0
            dy = g(0.0, self.pos_std) if self.pos_std > 0.0 else 0.0
            dz = g(0.0, self.hgt_std) if self.hgt_std > 0.0 else 0.0
            self._offset_xyz = (dx, dy, dz)
            x += dx
            y += dy
            z += dz
            s = self.vel_std
            if s > 0.0:
                vx += g(0.0, s)
                vy += g(0.0, s)
                vz += g(0.0, s)
        xy_valid = gt.xy_valid and not h_bad
        v_xy_valid = gt.v_xy_valid and not h_bad
        z_valid = gt.z_valid and not v_bad
        v_z_valid = gt.v_z_valid and not v_bad
        return VehicleLocalPosition(
            now_us, gt.timestamp_sample_us, xy_valid, z_valid, v_xy_valid, v_z_valid,
            x, y, z, vx, vy, vz, gt.ax, gt.ay, gt.az,
            gt.heading, gt.heading_good_for_control and not head_bad,
            gt.xy_global and xy_valid, gt.z_global and z_valid,
            gt.ref_timestamp_us, gt.ref_lat, gt.ref_lon, gt.ref_alt,
            gt.dist_bottom, gt.dist_bottom_valid, gt.eph if keep_accuracy else self.eph,
            gt.epv if keep_accuracy else self.epv)

    def global_position(self, gt: VehicleGlobalPosition, now_us: int,
                        keep_accuracy: bool = False) -> VehicleGlobalPosition | None:
        """``vehicle_global_position`` from its ground truth, or None when not published.

        With position noise, the offset drawn for the latest local position is applied, so
        local and global estimates agree.
        """
        if self.params.generation != self._gen:
            self._refresh()
        h_bad = v_bad = False
        if self._faults:
            if self._active("stale", now_us):
                return None
            pos = self._active("position", now_us)
            h_bad = pos or self._active("gps", now_us)
            v_bad = pos or self._active("height", now_us)
        lat, lon, alt = gt.lat, gt.lon, gt.alt
        alt_ellipsoid = gt.alt_ellipsoid
        if self.pos_std > 0.0 or self.hgt_std > 0.0:
            dx, dy, dz = self._offset_xyz
            lat += math.degrees(dx / CONSTANTS_RADIUS_OF_EARTH)
            cos_lat = math.cos(math.radians(gt.lat))
            if cos_lat > 1e-9:
                lon += math.degrees(dy / (CONSTANTS_RADIUS_OF_EARTH * cos_lat))
            alt -= dz
            alt_ellipsoid -= dz
        eph, epv = (gt.eph, gt.epv) if keep_accuracy else (self.eph, self.epv)
        return VehicleGlobalPosition(now_us, gt.timestamp_sample_us, lat, lon, alt, alt_ellipsoid,
                                     eph, epv, gt.lat_lon_valid and not h_bad,
                                     gt.alt_valid and not v_bad)
