"""Fixed-wing body-rate controller, Acro and Manual modes (PX4 ``fw_rate_control``)."""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.control.mc.rate_control import RateControl
from fcu.msg._types import Vec3
from fcu.msg.manual import ManualControlSetpoint
from fcu.msg.offboard import VehicleRatesSetpoint, VehicleThrustSetpoint, VehicleTorqueSetpoint
from fcu.msg.status import VEHICLE_TYPE_FIXED_WING, VEHICLE_TYPE_ROTARY_WING, VehicleControlMode
from fcu.msg.topics import (
    airspeed_validated,
    control_allocator_status,
    manual_control_setpoint,
    vehicle_angular_velocity,
    vehicle_control_mode,
    vehicle_land_detected,
    vehicle_rates_setpoint,
    vehicle_status,
    vehicle_thrust_setpoint,
    vehicle_torque_setpoint,
)
from fcu.params import Parameters

_DT_MIN_S = 0.002
_DT_MAX_S = 0.04
_AIRSPEED_TIMEOUT_US = 1_000_000
_isfinite = math.isfinite
_radians = math.radians


def _clamp1(v: float) -> float:
    return -1.0 if v < -1.0 else (1.0 if v > 1.0 else v)


def _interpolate(x: float, x0: float, x1: float, y0: float, y1: float) -> float:
    """PX4 ``math::interpolate``: linear between (x0, y0) and (x1, y1), held outside."""
    if x <= x0:
        return y0
    if x >= x1:
        return y1
    return y0 + (x - x0) * (y1 - y0) / (x1 - x0)


def airspeed_scaling(airspeed_m_s: float, trim_m_s: float, stall_m_s: float, max_m_s: float,
                     enabled: bool = True) -> float:
    """PX4's control-surface effectiveness scaler FW_AIRSPD_TRIM / airspeed, the airspeed first
    limited to [FW_AIRSPD_STALL, FW_AIRSPD_MAX] (then to [0.1, 1000] m/s); 1 when disabled."""
    if not enabled:
        return 1.0
    a = min(max(airspeed_m_s, stall_m_s), max_m_s)
    a = min(max(a, 0.1), 1000.0)
    return trim_m_s / a


class FixedwingRateControl:
    """Module ``fw_rate_control``: vehicle_rates_setpoint + vehicle_angular_velocity (+ sticks in
    Acro/Manual) → vehicle_torque_setpoint + vehicle_thrust_setpoint (thrust along body +x).

    Runs on each new ``vehicle_angular_velocity`` sample (dt from ``timestamp_sample``, clamped
    to 2–40 ms) and does nothing for a rotary-wing vehicle. As PX4:

    - Rate loop (``flag_control_rates_enabled``): the shared rate PID (``fcu.control.mc``'s
      :class:`RateControl`, PX4 ``lib/rate_control``) with FW_RR/PR/YR_P/I/D, integrator limits
      FW_*_IMAX; ``torque = (PID + FF/s·ω_sp)·s² + trim``, s = FW_AIRSPD_TRIM / airspeed
      (airspeed from ``airspeed_validated.calibrated_airspeed_m_s`` when FW_USE_AIRSPD and
      fresh (< 1 s), else FW_AIRSPD_TRIM; limited to [FW_AIRSPD_STALL, FW_AIRSPD_MAX]; s = 1 with
      FW_ARSP_SCALE_EN 0), clamped to ±1. Trim = TRIM_ROLL/PITCH/YAW plus FW_DTRIM_*_VMIN/VMAX
      interpolated over FW_AIRSPD_MIN..TRIM..MAX. A non-finite result gives the trim and resets
      the integrators. Thrust x = the setpoint's ``thrust_body[0]`` (NaN → 0). Integrators reset
      on ``reset_integral``, while landed and while not a fixed-wing; anti-windup from
      ``control_allocator_status``.
    - Acro (manual, rates, no attitude): rate setpoint from the sticks, roll·FW_ACRO_X_MAX,
      −pitch·FW_ACRO_Y_MAX, yaw·FW_ACRO_Z_MAX (published on ``vehicle_rates_setpoint``), thrust
      (throttle + 1)/2; unless FW_ACRO_YAW_EN the yaw torque is the yaw stick × FW_MAN_Y_SC.
    - Manual (manual, no rates): torque = stick × FW_MAN_R_SC / −pitch × FW_MAN_P_SC /
      yaw × FW_MAN_Y_SC + TRIM_*, thrust = (throttle + 1)/2, integrators reset.
    - Always: yaw torque += FW_RLL_TO_YAW_FF × roll torque. Published while rates, attitude or
      manual control is enabled.

    Not emulated: VTOL/tailsitter frame swaps, battery scaling (FW_BAT_SCALE_EN: this
    emulator's battery_status has no scale), flaps/spoilers setpoints, rate_ctrl_status.
    """

    name = "fw_rate_control"

    def __init__(self, bus: Bus, params: Parameters, rate_hz: float = 400.0) -> None:
        self.rate_hz = rate_hz
        self._bus = bus
        self._params = params
        self._gen = -1
        self.control = RateControl()
        self._gyro_sub = bus.subscribe(vehicle_angular_velocity)
        self._rates_sp_sub = bus.subscribe(vehicle_rates_setpoint)
        self._mode_sub = bus.subscribe(vehicle_control_mode)
        self._land_sub = bus.subscribe(vehicle_land_detected)
        self._status_sub = bus.subscribe(vehicle_status)
        self._alloc_sub = bus.subscribe(control_allocator_status)
        self._manual_sub = bus.subscribe(manual_control_setpoint)
        self._airspeed_sub = bus.subscribe(airspeed_validated)
        self._mode = VehicleControlMode(0)
        self._landed = True
        self._vehicle_type = VEHICLE_TYPE_ROTARY_WING
        self._manual: ManualControlSetpoint | None = None
        self._airspeed_cas = math.nan
        self._airspeed_us = -_AIRSPEED_TIMEOUT_US
        self._rates_sp = VehicleRatesSetpoint(0)
        self._torque: Vec3 = (0.0, 0.0, 0.0)
        self._thrust_x = 0.0
        self._last_sample_us = 0
        self.airspeed_scaling = 1.0
        self._rates_sp_pub = bus.advertise(vehicle_rates_setpoint)
        self._thrust_pub = bus.advertise(vehicle_thrust_setpoint)
        self._torque_pub = bus.advertise(vehicle_torque_setpoint)

    def _update_params(self) -> None:
        p = self._params
        self._gen = p.generation
        self.control.set_gains((p["FW_RR_P"], p["FW_PR_P"], p["FW_YR_P"]),
                               (p["FW_RR_I"], p["FW_PR_I"], p["FW_YR_I"]),
                               (p["FW_RR_D"], p["FW_PR_D"], p["FW_YR_D"]),
                               (0.0, 0.0, 0.0))
        self.control.integrator_limit = (p["FW_RR_IMAX"], p["FW_PR_IMAX"], p["FW_YR_IMAX"])
        self._ff: Vec3 = (p["FW_RR_FF"], p["FW_PR_FF"], p["FW_YR_FF"])
        self._acro_max: Vec3 = (_radians(p["FW_ACRO_X_MAX"]), _radians(p["FW_ACRO_Y_MAX"]),
                                _radians(p["FW_ACRO_Z_MAX"]))
        self._acro_yaw_en = bool(p["FW_ACRO_YAW_EN"])
        self._man_sc: Vec3 = (p["FW_MAN_R_SC"], p["FW_MAN_P_SC"], p["FW_MAN_Y_SC"])
        self._trim0: Vec3 = (p["TRIM_ROLL"], p["TRIM_PITCH"], p["TRIM_YAW"])
        self._dtrim_vmin: Vec3 = (p["FW_DTRIM_R_VMIN"], p["FW_DTRIM_P_VMIN"], p["FW_DTRIM_Y_VMIN"])
        self._dtrim_vmax: Vec3 = (p["FW_DTRIM_R_VMAX"], p["FW_DTRIM_P_VMAX"], p["FW_DTRIM_Y_VMAX"])
        self._aspd = (p["FW_AIRSPD_MIN"], p["FW_AIRSPD_TRIM"], p["FW_AIRSPD_MAX"], p["FW_AIRSPD_STALL"])
        self._use_airspeed = bool(p["FW_USE_AIRSPD"])
        self._scale_en = bool(p["FW_ARSP_SCALE_EN"])
        self._rll_to_yaw = p["FW_RLL_TO_YAW_FF"]

    def _airspeed(self, now_us: int) -> float:
        """Airspeed (m/s) for scaling and trim scheduling; updates ``airspeed_scaling``."""
        a = self._airspeed_sub.get() if self._airspeed_sub.updated() else None
        if a is not None:
            self._airspeed_cas = a.calibrated_airspeed_m_s
            self._airspeed_us = a.timestamp_us
        a_min, a_trim, a_max, a_stall = self._aspd
        airspeed = a_trim
        cas = self._airspeed_cas
        if self._use_airspeed and _isfinite(cas) and now_us - self._airspeed_us < _AIRSPEED_TIMEOUT_US:
            airspeed = max(0.5, cas)
        self.airspeed_scaling = airspeed_scaling(airspeed, a_trim, a_stall, a_max, self._scale_en)
        return airspeed

    def _trim(self, airspeed: float) -> Vec3:
        a_min, a_trim, a_max, _ = self._aspd
        t0, t1, t2 = self._trim0
        if airspeed < a_trim:
            d0, d1, d2 = self._dtrim_vmin
            return (t0 + _interpolate(airspeed, a_min, a_trim, d0, 0.0),
                    t1 + _interpolate(airspeed, a_min, a_trim, d1, 0.0),
                    t2 + _interpolate(airspeed, a_min, a_trim, d2, 0.0))
        d0, d1, d2 = self._dtrim_vmax
        return (t0 + _interpolate(airspeed, a_trim, a_max, 0.0, d0),
                t1 + _interpolate(airspeed, a_trim, a_max, 0.0, d1),
                t2 + _interpolate(airspeed, a_trim, a_max, 0.0, d2))

    def _manual_poll(self, now_us: int, fixed_wing: bool) -> None:
        mode = self._mode
        if not (mode.flag_control_manual_enabled and fixed_wing):
            return
        m = self._manual_sub.get() if self._manual_sub.updated() else None
        if m is not None:
            self._manual = m
        m = self._manual
        if m is None:
            return
        thrust = (m.throttle + 1.0) * 0.5
        if mode.flag_control_rates_enabled and not mode.flag_control_attitude_enabled:
            ax, ay, az = self._acro_max
            sp = VehicleRatesSetpoint(now_us, m.roll * ax, -m.pitch * ay, m.yaw * az, (thrust, 0.0, 0.0))
            self._rates_sp_pub.publish(sp)
        elif not mode.flag_control_rates_enabled:
            sr, sp_, sy = self._man_sc
            tr, tp, ty = self._trim0
            self._torque = (_clamp1(m.roll * sr + tr), _clamp1(-m.pitch * sp_ + tp), _clamp1(m.yaw * sy + ty))
            self._thrust_x = min(max(thrust, 0.0), 1.0)

    def update(self, now_us: int) -> None:
        if self._params.generation != self._gen:
            self._update_params()
        gyro = self._gyro_sub.get() if self._gyro_sub.updated() else None
        if gyro is None:
            return
        sample_us = gyro.timestamp_sample_us or gyro.timestamp_us
        dt = (sample_us - self._last_sample_us) * 1e-6
        dt = _DT_MIN_S if dt < _DT_MIN_S else (_DT_MAX_S if dt > _DT_MAX_S else dt)
        self._last_sample_us = sample_us

        status = self._status_sub.get() if self._status_sub.updated() else None
        if status is not None:
            self._vehicle_type = status.vehicle_type
        fixed_wing = self._vehicle_type == VEHICLE_TYPE_FIXED_WING
        mode = self._mode_sub.get() if self._mode_sub.updated() else None
        if mode is not None:
            self._mode = mode
        mode = self._mode
        land = self._land_sub.get() if self._land_sub.updated() else None
        if land is not None:
            self._landed = land.landed
        self._manual_poll(now_us, fixed_wing)
        if self._vehicle_type == VEHICLE_TYPE_ROTARY_WING:
            return

        control = self.control
        if mode.flag_control_rates_enabled:
            airspeed = self._airspeed(now_us)
            sp = self._rates_sp_sub.get() if self._rates_sp_sub.updated() else None
            if sp is not None:
                self._rates_sp = sp
            sp = self._rates_sp
            if sp.reset_integral or self._landed or not fixed_wing:
                control.reset_integral()
            st = self._alloc_sub.get() if self._alloc_sub.updated() else None
            if st is not None:
                control.set_unallocated(st.unallocated_torque)
            trim = self._trim(airspeed)
            s = self.airspeed_scaling
            ff = self._ff
            control.gain_ff = (ff[0] / s, ff[1] / s, ff[2] / s)
            out = control.update(gyro.xyz, (sp.roll, sp.pitch, sp.yaw), gyro.xyz_derivative, dt, self._landed)
            s2 = s * s
            ux, uy, uz = out[0] * s2, out[1] * s2, out[2] * s2
            if not mode.flag_control_attitude_enabled and mode.flag_control_manual_enabled \
                    and not self._acro_yaw_en and self._manual is not None:
                uz = self._manual.yaw * self._man_sc[2]
                control.integral[2] = 0.0
            if _isfinite(ux) and _isfinite(uy) and _isfinite(uz):
                self._torque = (_clamp1(ux + trim[0]), _clamp1(uy + trim[1]), _clamp1(uz + trim[2]))
            else:
                control.reset_integral()
                self._torque = trim
            tx = sp.thrust_body[0]
            self._thrust_x = tx if _isfinite(tx) else 0.0
        else:
            control.reset_integral()

        t = self._torque
        torque = (t[0], t[1], _clamp1(t[2] + self._rll_to_yaw * t[0]))
        if mode.flag_control_rates_enabled or mode.flag_control_attitude_enabled \
                or mode.flag_control_manual_enabled:
            self._thrust_pub.publish(VehicleThrustSetpoint(now_us, sample_us, (self._thrust_x, 0.0, 0.0)))
            self._torque_pub.publish(VehicleTorqueSetpoint(now_us, sample_us, torque))
