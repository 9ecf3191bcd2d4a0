"""Multicopter quaternion attitude controller (PX4 ``mc_att_control/AttitudeControl``)."""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.control.mc.control_math import (
    FLT_EPSILON,
    q_canonical,
    q_from_two_vectors,
    q_normalized,
)
from fcu.msg._types import IDENTITY_Q, Quat, Vec3
from fcu.msg.offboard import VehicleRatesSetpoint
from fcu.msg.status import VEHICLE_TYPE_ROTARY_WING, VehicleControlMode
from fcu.msg.topics import (
    vehicle_attitude,
    vehicle_attitude_setpoint,
    vehicle_control_mode,
    vehicle_rates_setpoint,
    vehicle_status,
)
from fcu.params import Parameters

_sqrt, _cos, _sin, _acos, _asin = math.sqrt, math.cos, math.sin, math.acos, math.asin
_isfinite = math.isfinite


class AttitudeControl:
    """Attitude error → body-rate setpoint (rad/s, FRD), PX4's non-linear quaternion law.

    The tilt (thrust direction) error is corrected first: the desired attitude is split into a
    "reduced" attitude that only aligns body z, and a heading rotation, of which only the
    ``yaw_weight`` fraction is kept. The rate setpoint is ``P ⊙ 2·imag(q⁻¹·q_d')`` (the yaw gain is
    divided by the weight so MC_YAW_P keeps its meaning), plus the yaw-rate feed-forward
    (rad/s about NED down) mapped into the body frame, each axis clamped to its rate limit.
    This is PX4 main with the attitude reference model off (MC_REF_FF = 0, its default).
    """

    __slots__ = ("gain", "yaw_weight", "rate_limit", "q_sp", "yawspeed_sp")

    def __init__(self) -> None:
        self.gain: Vec3 = (4.0, 4.0, 2.8 / 0.4)
        self.yaw_weight = 0.4
        self.rate_limit: Vec3 = (math.radians(220.0), math.radians(220.0), math.radians(200.0))
        self.q_sp: Quat = IDENTITY_Q
        self.yawspeed_sp = 0.0

    def set_proportional_gain(self, gain: Vec3, yaw_weight: float) -> None:
        w = min(max(yaw_weight, 0.0), 1.0)
        self.yaw_weight = w
        self.gain = (gain[0], gain[1], gain[2] / w if w > 1e-4 else gain[2])

    def set_rate_limit(self, limit_rad_s: Vec3) -> None:
        self.rate_limit = limit_rad_s

    def set_attitude_setpoint(self, q_d: Quat, yawspeed_sp: float) -> None:
        """Desired attitude (FRD → NED) and yaw-rate feed-forward (rad/s, NaN = none).

        A non-finite ``q_d`` makes ``update`` return NaN rates (the rate loop then holds the
        measured rates), as NaN propagates through PX4's controller.
        """
        self.q_sp = q_normalized(q_d) if all(map(math.isfinite, q_d)) else (math.nan,) * 4
        self.yawspeed_sp = yawspeed_sp

    def update(self, q: Quat) -> Vec3:
        """Body-rate setpoint (rad/s) for the current attitude ``q`` (FRD → NED)."""
        qd = self.q_sp
        dw, dx, dy, dz = qd
        if dw != dw:
            return (math.nan, math.nan, math.nan)
        qw, qx, qy, qz = q
        # shortest rotation from the current body z to the desired one (both in NED), as
        # q_from_two_vectors(q_dcm_z(q), q_dcm_z(qd)), inlined
        s0 = 2.0 * (qx * qz + qw * qy)
        s1 = 2.0 * (qy * qz - qw * qx)
        s2 = qw * qw - qx * qx - qy * qy + qz * qz
        d0 = 2.0 * (dx * dz + dw * dy)
        d1 = 2.0 * (dy * dz - dw * dx)
        d2 = dw * dw - dx * dx - dy * dy + dz * dz
        cx = s1 * d2 - s2 * d1
        cy = s2 * d0 - s0 * d2
        cz = s0 * d1 - s1 * d0
        dot = s0 * d0 + s1 * d1 + s2 * d2
        if dot < 0.0 and _sqrt(cx * cx + cy * cy + cz * cz) < 1e-5:
            rw, rx, ry, rz = q_from_two_vectors((s0, s1, s2), (d0, d1, d2))
        else:
            rw = dot + _sqrt((s0 * s0 + s1 * s1 + s2 * s2) * (d0 * d0 + d1 * d1 + d2 * d2))
            n = _sqrt(rw * rw + cx * cx + cy * cy + cz * cz)
            if n < FLT_EPSILON or not _isfinite(n):
                rw, rx, ry, rz = 1.0, 0.0, 0.0, 0.0
            else:
                rw, rx, ry, rz = rw / n, cx / n, cy / n, cz / n
        if abs(rx) > 1.0 - 1e-5 or abs(ry) > 1.0 - 1e-5:
            a, b, c, d = qd
        else:  # qd_red = r · q
            a = rw * qw - rx * qx - ry * qy - rz * qz
            b = rw * qx + rx * qw + ry * qz - rz * qy
            c = rw * qy - rx * qz + ry * qw + rz * qx
            d = rw * qz + rx * qy - ry * qx + rz * qw
        # heading part of the setpoint: qd_red⁻¹ · qd = (cos(θ/2), 0, 0, sin(θ/2))
        mw = a * dw + b * dx + c * dy + d * dz
        mz = a * dz - b * dy + c * dx - d * dw
        if mw < 0.0:
            mw, mz = -mw, -mz
        w = self.yaw_weight
        # min(max(m, -1), 1), NaN passing through as with the builtins
        mw = -1.0 if -1.0 > mw else mw
        mw = 1.0 if 1.0 < mw else mw
        mz = -1.0 if -1.0 > mz else mz
        mz = 1.0 if 1.0 < mz else mz
        cw = _cos(w * _acos(mw))
        sw = _sin(w * _asin(mz))
        # weighted setpoint qd' = qd_red · (cw, 0, 0, sw), then qe = q⁻¹ · qd'
        tw, tx, ty, tz = a * cw - d * sw, b * cw + c * sw, c * cw - b * sw, a * sw + d * cw
        ew = qw * tw + qx * tx + qy * ty + qz * tz
        ex = qw * tx - qx * tw - qy * tz + qz * ty
        ey = qw * ty + qx * tz - qy * tw - qz * tx
        ez = qw * tz - qx * ty + qy * tx - qz * tw
        if ew < 0.0 or (ew == 0.0 and q_canonical((ew, ex, ey, ez))[1] != ex):
            ex, ey, ez = -ex, -ey, -ez
        g = self.gain
        r0 = 2.0 * ex * g[0]
        r1 = 2.0 * ey * g[1]
        r2 = 2.0 * ez * g[2]
        ff = self.yawspeed_sp
        if ff == ff:
            r0 += 2.0 * (qx * qz - qw * qy) * ff
            r1 += 2.0 * (qy * qz + qw * qx) * ff
            r2 += (qw * qw - qx * qx - qy * qy + qz * qz) * ff
        l0, l1, l2 = self.rate_limit
        # min(max(r, -l), l) with the builtins' NaN behaviour (a NaN r passes through)
        r0 = -l0 if -l0 > r0 else r0
        r1 = -l1 if -l1 > r1 else r1
        r2 = -l2 if -l2 > r2 else r2
        return (l0 if l0 < r0 else r0, l1 if l1 < r1 else r1, l2 if l2 < r2 else r2)


class MulticopterAttitudeControl:
    """Module ``mc_att_control``: vehicle_attitude_setpoint + vehicle_attitude →
    vehicle_rates_setpoint.

    Runs on each new ``vehicle_attitude`` while ``flag_control_attitude_enabled`` on a rotary-wing
    vehicle; the setpoint's ``thrust_body`` is passed through and ``yaw_sp_move_rate`` is the
    yaw feed-forward. Before any setpoint arrives it holds level with zero thrust (PX4's zeroed
    setpoint). Stabilized mode (stick → attitude) is not emulated here.
    """

    name = "mc_att_control"

    def __init__(self, bus: Bus, params: Parameters, rate_hz: float = 200.0) -> None:
        self.rate_hz = rate_hz
        self._bus = bus
        self._params = params
        self._gen = -1
        self.control = AttitudeControl()
        self._att_sub = bus.subscribe(vehicle_attitude)
        self._sp_sub = bus.subscribe(vehicle_attitude_setpoint)
        self._mode_sub = bus.subscribe(vehicle_control_mode)
        self._status_sub = bus.subscribe(vehicle_status)
        self._mode = VehicleControlMode(0)
        self._rotary_wing = True
        self._thrust_body: Vec3 = (0.0, 0.0, 0.0)
        self._rates_sp_pub = bus.advertise(vehicle_rates_setpoint)

    def _update_params(self) -> None:
        p = self._params
        self._gen = p.generation
        self.control.set_proportional_gain((p["MC_ROLL_P"], p["MC_PITCH_P"], p["MC_YAW_P"]),
                                           p["MC_YAW_WEIGHT"])
        self.control.set_rate_limit((math.radians(p["MC_ROLLRATE_MAX"]), math.radians(p["MC_PITCHRATE_MAX"]),
                                     math.radians(p["MC_YAWRATE_MAX"])))

    def update(self, now_us: int) -> None:
        if self._params.generation != self._gen:
            self._update_params()
        att = self._att_sub.update()
        if att is None:
            return
        mode = self._mode_sub.update()
        if mode is not None:
            self._mode = mode
        status = self._status_sub.update()
        if status is not None:
            self._rotary_wing = status.vehicle_type == VEHICLE_TYPE_ROTARY_WING
        sp = self._sp_sub.update()
        if sp is not None:
            self.control.set_attitude_setpoint(sp.q_d, sp.yaw_sp_move_rate)
            self._thrust_body = sp.thrust_body
        if not (self._mode.flag_control_attitude_enabled and self._rotary_wing):
            return
        r0, r1, r2 = self.control.update(att.q)
        self._rates_sp_pub.publish(VehicleRatesSetpoint(now_us, r0, r1, r2, self._thrust_body))
