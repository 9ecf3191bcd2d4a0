"""Multicopter body-rate controller (PX4 ``src/lib/rate_control`` + ``mc_rate_control``)."""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.control.mc.control_math import FLT_EPSILON, AlphaFilter
from fcu.msg._types import Vec3
from fcu.msg.offboard import VehicleThrustSetpoint, VehicleTorqueSetpoint
from fcu.msg.status import VEHICLE_TYPE_ROTARY_WING, VehicleControlMode
from fcu.msg.topics import (
    control_allocator_status,
    vehicle_angular_velocity,
    vehicle_control_mode,
    vehicle_land_detected,
    vehicle_rates_setpoint,
    vehicle_status,
    vehicle_thrust_setpoint,
    vehicle_torque_setpoint,
)
from fcu.params import Parameters

_I_FACTOR_RATE = math.radians(400.0)
_isfinite = math.isfinite


class RateControl:
    """PID + feed-forward on body-rate error, per axis (roll, pitch, yaw about FRD x, y, z).

    ``torque = P·e + I_state − D·ω̇ + FF·ω_sp`` with e = ω_sp − ω (rad/s), D on the measured
    angular acceleration (not on the error), gains already multiplied by ``*_K`` (PX4's ideal
    → parallel form). The integrator is updated after the output (first order), not while landed,
    with its gain reduced as the error grows (×(1 − (e/400°/s)²)), clamped to ±``integrator_limit``
    and frozen in a direction the allocator reports saturated. Outputs are normalised torques.
    """

    __slots__ = ("gain_p", "gain_i", "gain_d", "gain_ff", "integrator_limit", "integral",
                 "sat_pos", "sat_neg")

    def __init__(self) -> None:
        self.gain_p: Vec3 = (0.15, 0.15, 0.2)
        self.gain_i: Vec3 = (0.2, 0.2, 0.1)
        self.gain_d: Vec3 = (0.003, 0.003, 0.0)
        self.gain_ff: Vec3 = (0.0, 0.0, 0.0)
        self.integrator_limit: Vec3 = (0.3, 0.3, 0.3)
        self.integral: list[float] = [0.0, 0.0, 0.0]
        self.sat_pos: list[bool] = [False, False, False]
        self.sat_neg: list[bool] = [False, False, False]

    def set_gains(self, p: Vec3, i: Vec3, d: Vec3, ff: Vec3, k: Vec3 = (1.0, 1.0, 1.0)) -> None:
        self.gain_p = (k[0] * p[0], k[1] * p[1], k[2] * p[2])
        self.gain_i = (k[0] * i[0], k[1] * i[1], k[2] * i[2])
        self.gain_d = (k[0] * d[0], k[1] * d[1], k[2] * d[2])
        self.gain_ff = ff

    def set_saturation(self, positive: tuple[bool, bool, bool], negative: tuple[bool, bool, bool]) -> None:
        """Allocator feedback: an axis whose torque could not be met upward/downward."""
        self.sat_pos = list(positive)
        self.sat_neg = list(negative)

    def set_unallocated(self, unallocated_torque: Vec3) -> None:
        """Allocator feedback from ``control_allocator_status.unallocated_torque`` (normalised):
        an axis is saturated upward/downward where it exceeds ±FLT_EPSILON."""
        u0, u1, u2 = unallocated_torque
        self.sat_pos = [u0 > FLT_EPSILON, u1 > FLT_EPSILON, u2 > FLT_EPSILON]
        self.sat_neg = [u0 < -FLT_EPSILON, u1 < -FLT_EPSILON, u2 < -FLT_EPSILON]

    def reset_integral(self) -> None:
        self.integral = [0.0, 0.0, 0.0]

    def update(self, rates_frd: Vec3, rates_sp_frd: Vec3, angular_accel_frd: Vec3, dt_s: float,
               landed: bool) -> Vec3:
        """Torque setpoint (normalised) for measured rates, rate setpoint (rad/s) and ω̇ (rad/s²)."""
        gp0, gp1, gp2 = self.gain_p
        gd0, gd1, gd2 = self.gain_d
        gf0, gf1, gf2 = self.gain_ff
        integ = self.integral
        i0, i1, i2 = integ
        s0, s1, s2 = rates_sp_frd
        w0, w1, w2 = rates_frd
        d0, d1, d2 = angular_accel_frd
        e0 = s0 - w0
        e1 = s1 - w1
        e2 = s2 - w2
        out = (gp0 * e0 + i0 - gd0 * d0 + gf0 * s0,
               gp1 * e1 + i1 - gd1 * d1 + gf1 * s1,
               gp2 * e2 + i2 - gd2 * d2 + gf2 * s2)
        if not landed:
            gi0, gi1, gi2 = self.gain_i
            l0, l1, l2 = self.integrator_limit
            sp0, sp1, sp2 = self.sat_pos
            sn0, sn1, sn2 = self.sat_neg
            k = _I_FACTOR_RATE
            # per axis: no windup into a saturated direction, gain reduced for large errors,
            # a non-finite result dropped (v - v is 0 only for finite v), clamp to the limit
            if (sp0 and e0 > 0.0) or (sn0 and e0 < 0.0):
                e0 = 0.0
            f = e0 / k
            f = 1.0 - f * f
            v = i0 + (f if f > 0.0 else 0.0) * gi0 * e0 * dt_s
            if v - v == 0.0:
                integ[0] = l0 if v > l0 else (-l0 if v < -l0 else v)
            if (sp1 and e1 > 0.0) or (sn1 and e1 < 0.0):
                e1 = 0.0
            f = e1 / k
            f = 1.0 - f * f
            v = i1 + (f if f > 0.0 else 0.0) * gi1 * e1 * dt_s
            if v - v == 0.0:
                integ[1] = l1 if v > l1 else (-l1 if v < -l1 else v)
            if (sp2 and e2 > 0.0) or (sn2 and e2 < 0.0):
                e2 = 0.0
            f = e2 / k
            f = 1.0 - f * f
            v = i2 + (f if f > 0.0 else 0.0) * gi2 * e2 * dt_s
            if v - v == 0.0:
                integ[2] = l2 if v > l2 else (-l2 if v < -l2 else v)
        return out


class MulticopterRateControl:
    """Module ``mc_rate_control``: vehicle_rates_setpoint + vehicle_angular_velocity →
    vehicle_torque_setpoint + vehicle_thrust_setpoint.

    Runs on each new ``vehicle_angular_velocity`` sample (dt from ``timestamp_sample``, clamped
    0.125–20 ms) while ``vehicle_control_mode.flag_control_rates_enabled``. A NaN rate-setpoint
    component holds the measured rate (zero error). Integrators reset while disarmed (or on the
    setpoint's ``reset_integral``) and freeze while maybe-landed/landed, as PX4. Yaw torque is
    low-passed at MC_YAW_TQ_CUTOFF. NaN torque components are published as 0. Reads
    ``control_allocator_status`` for integrator anti-windup. Acro (stick → rates) is not emulated.
    """

    name = "mc_rate_control"

    def __init__(self, bus: Bus, params: Parameters, rate_hz: float = 400.0) -> None:
        self.rate_hz = rate_hz
        self._bus = bus
        self._params = params
        self._gen = -1
        self.control = RateControl()
        self._yaw_lpf = AlphaFilter()
        self._gyro_sub = bus.subscribe(vehicle_angular_velocity)
        self._rates_sp_sub = bus.subscribe(vehicle_rates_setpoint)
        self._mode_sub = bus.subscribe(vehicle_control_mode)
        self._land_sub = bus.subscribe(vehicle_land_detected)
        self._status_sub = bus.subscribe(vehicle_status)
        self._alloc_sub = bus.subscribe(control_allocator_status)
        self._mode = VehicleControlMode(0)
        self._landed = True
        self._maybe_landed = True
        self._rotary_wing = True
        self._rates_sp: Vec3 = (0.0, 0.0, 0.0)
        self._thrust_sp: Vec3 = (0.0, 0.0, 0.0)
        self._last_sample_us = 0
        self._thrust_pub = bus.advertise(vehicle_thrust_setpoint)
        self._torque_pub = bus.advertise(vehicle_torque_setpoint)

    def _update_params(self) -> None:
        p = self._params
        self._gen = p.generation
        self.control.set_gains(
            (p["MC_ROLLRATE_P"], p["MC_PITCHRATE_P"], p["MC_YAWRATE_P"]),
            (p["MC_ROLLRATE_I"], p["MC_PITCHRATE_I"], p["MC_YAWRATE_I"]),
            (p["MC_ROLLRATE_D"], p["MC_PITCHRATE_D"], p["MC_YAWRATE_D"]),
            (p["MC_ROLLRATE_FF"], p["MC_PITCHRATE_FF"], p["MC_YAWRATE_FF"]),
            (p["MC_ROLLRATE_K"], p["MC_PITCHRATE_K"], p["MC_YAWRATE_K"]))
        self.control.integrator_limit = (p["MC_RR_INT_LIM"], p["MC_PR_INT_LIM"], p["MC_YR_INT_LIM"])
        self._yaw_lpf.set_cutoff(p["MC_YAW_TQ_CUTOFF"])

    def update(self, now_us: int) -> None:
        if self._params.generation != self._gen:
            self._update_params()
        gyro = self._gyro_sub.update()
        if gyro is None:
            return
        sample_us = gyro.timestamp_sample_us or gyro.timestamp_us
        dt = (sample_us - self._last_sample_us) * 1e-6
        dt = 0.000125 if dt < 0.000125 else (0.02 if dt > 0.02 else dt)
        self._last_sample_us = sample_us
        rates = gyro.xyz

        mode = self._mode_sub.update()
        if mode is not None:
            self._mode = mode
        land = self._land_sub.update()
        if land is not None:
            self._landed = land.landed
            self._maybe_landed = land.maybe_landed
        status = self._status_sub.update()
        if status is not None:
            self._rotary_wing = status.vehicle_type == VEHICLE_TYPE_ROTARY_WING

        control = self.control
        sp = self._rates_sp_sub.update()
        if sp is not None:
            self._rates_sp = (sp.roll if _isfinite(sp.roll) else rates[0],
                              sp.pitch if _isfinite(sp.pitch) else rates[1],
                              sp.yaw if _isfinite(sp.yaw) else rates[2])
            self._thrust_sp = sp.thrust_body
            if sp.reset_integral:
                control.reset_integral()

        mode = self._mode
        if not mode.flag_control_rates_enabled:
            return
        if not mode.flag_armed or not self._rotary_wing:
            control.reset_integral()

        st = self._alloc_sub.update()
        if st is not None:
            if st.torque_setpoint_achieved:
                control.set_saturation((False, False, False), (False, False, False))
            else:
                control.set_unallocated(st.unallocated_torque)

        tx, ty, tz = control.update(rates, self._rates_sp, gyro.xyz_derivative, dt,
                                    self._maybe_landed or self._landed)
        if tz - tz == 0.0:  # finite
            tz = self._yaw_lpf.update(tz, dt)
            if tz - tz != 0.0:
                tz = 0.0
        else:
            tz = 0.0
        torque = (tx if tx - tx == 0.0 else 0.0, ty if ty - ty == 0.0 else 0.0, tz)
        self._thrust_pub.publish(VehicleThrustSetpoint(now_us, sample_us, self._thrust_sp))
        self._torque_pub.publish(VehicleTorqueSetpoint(now_us, sample_us, torque))
