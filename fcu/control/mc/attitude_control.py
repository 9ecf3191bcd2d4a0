"""Multicopter quaternion attitude controller (PX4 ``mc_att_control/AttitudeControl``)."""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.control.mc.control_math import (
    q_canonical,
    q_dcm_z,
    q_from_two_vectors,
    q_mul,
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
        if qd[0] != qd[0]:
            return (math.nan, math.nan, math.nan)
        qd_red = q_from_two_vectors(q_dcm_z(q), q_dcm_z(qd))
        if abs(qd_red[1]) > 1.0 - 1e-5 or abs(qd_red[2]) > 1.0 - 1e-5:
            qd_red = qd
        else:
            qd_red = q_mul(qd_red, q)
        # heading part of the setpoint: qd_red⁻¹ · qd = (cos(θ/2), 0, 0, sin(θ/2))
        a, b, c, d = qd_red
        dw, dx, dy, dz = qd
        mw = a * dw + b * dx + c * dy + d * dz
        mz = a * dz - b * dy + c * dx - d * dw
        if mw < 0.0:
            mw, mz = -mw, -mz
        w = self.yaw_weight
        mw = min(max(mw, -1.0), 1.0)
        mz = min(max(mz, -1.0), 1.0)
        cw = math.cos(w * math.acos(mw))
        sw = math.sin(w * math.asin(mz))
        # weighted setpoint qd' = qd_red · (cw, 0, 0, sw), then qe = q⁻¹ · qd'
        tw, tx, ty, tz = a * cw - d * sw, b * cw + c * sw, c * cw - b * sw, a * sw + d * cw
        qw, qx, qy, qz = q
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
        lim = self.rate_limit
        return (min(max(r0, -lim[0]), lim[0]), min(max(r1, -lim[1]), lim[1]), min(max(r2, -lim[2]), lim[2]))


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
        self._bus.publish(vehicle_rates_setpoint,
                          VehicleRatesSetpoint(now_us, r0, r1, r2, self._thrust_body))
