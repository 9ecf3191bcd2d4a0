"""Fixed-wing attitude controller and Stabilized mode (PX4 ``fw_att_control``: roll, pitch and
coordinated-turn yaw controllers)."""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.control.mc.control_math import q_from_euler, q_to_euler
from fcu.msg.manual import ManualControlSetpoint
from fcu.msg.offboard import VehicleAttitudeSetpoint, VehicleRatesSetpoint
from fcu.msg.status import VEHICLE_TYPE_FIXED_WING, VEHICLE_TYPE_ROTARY_WING, VehicleControlMode
from fcu.msg.topics import (
    airspeed_validated,
    manual_control_setpoint,
    vehicle_attitude,
    vehicle_attitude_setpoint,
    vehicle_control_mode,
    vehicle_rates_setpoint,
    vehicle_status,
)
from fcu.params import Parameters

ONE_G = 9.80665
_AIRSPEED_TIMEOUT_US = 1_000_000
_R80 = math.radians(80.0)
_R90 = math.radians(90.0)
_R100 = math.radians(100.0)
_isfinite = math.isfinite
_sin, _cos, _tan, _radians = math.sin, math.cos, math.tan, math.radians


def _clamp(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else (hi if v > hi else v)


class FixedwingAttitudeLaws:
    """PX4's three fixed-wing attitude laws (``RollController``, ``PitchController``,
    ``YawController``): Euler-angle P loops with time constants, mapped to body rates through
    the Euler-rate Jacobian, each limited to its rate maximum (rad/s).

    - roll: φ̇_sp = (φ_sp − φ)/FW_R_TC; p_sp = φ̇_sp − sin θ · ψ̇_sp, limited ±FW_R_RMAX.
    - pitch: θ̇_sp = (θ_sp − θ)/FW_P_TC; q_sp = cos φ · θ̇_sp + cos θ sin φ · ψ̇_sp, limited to
      [−FW_P_RMAX_NEG, FW_P_RMAX_POS].
    - yaw (coordinated turn, no sideslip): ψ̇_sp = tan φ_c · cos θ · g / V with the roll φ
      limited to ±80° and to |φ_sp| (not updated when inverted, |φ| ≥ 90°);
      r_sp = −sin φ · θ̇_sp + cos φ cos θ · ψ̇_sp, limited ±FW_Y_RMAX.

    Each law uses the other's Euler-rate setpoint of the previous step (roll and pitch the yaw
    law's ψ̇_sp, yaw the pitch law's θ̇_sp), in PX4's call order roll, pitch, yaw. A non-finite
    input keeps that axis' previous output.
    """

    __slots__ = ("roll_tc", "pitch_tc", "roll_rmax", "pitch_rmax_pos", "pitch_rmax_neg", "yaw_rmax",
                 "roll_euler_rate", "pitch_euler_rate", "yaw_euler_rate", "body_rates")

    def __init__(self) -> None:
        self.roll_tc = 0.4
        self.pitch_tc = 0.4
        self.roll_rmax = _radians(70.0)
        self.pitch_rmax_pos = _radians(60.0)
        self.pitch_rmax_neg = _radians(60.0)
        self.yaw_rmax = _radians(50.0)
        self.roll_euler_rate = 0.0
        self.pitch_euler_rate = 0.0
        self.yaw_euler_rate = 0.0
        self.body_rates = (0.0, 0.0, 0.0)

    def reset(self) -> None:
        self.roll_euler_rate = self.pitch_euler_rate = self.yaw_euler_rate = 0.0
        self.body_rates = (0.0, 0.0, 0.0)

    def update(self, roll_sp: float, pitch_sp: float, roll: float, pitch: float,
               airspeed_m_s: float) -> tuple[float, float, float]:
        """Body-rate setpoint (rad/s, FRD) for Euler setpoints/attitude (rad) and airspeed (m/s)."""
        p_sp, q_sp, r_sp = self.body_rates
        yaw_rate = self.yaw_euler_rate
        if _isfinite(roll_sp) and _isfinite(yaw_rate) and _isfinite(pitch) and _isfinite(roll):
            self.roll_euler_rate = (roll_sp - roll) / self.roll_tc
            p_sp = _clamp(self.roll_euler_rate - _sin(pitch) * yaw_rate, -self.roll_rmax, self.roll_rmax)
        if _isfinite(pitch_sp) and _isfinite(yaw_rate) and _isfinite(pitch) and _isfinite(roll):
            self.pitch_euler_rate = e = (pitch_sp - pitch) / self.pitch_tc
            q_sp = _clamp(_cos(roll) * e + _cos(pitch) * _sin(roll) * yaw_rate,
                          -self.pitch_rmax_neg, self.pitch_rmax_pos)
        e = self.pitch_euler_rate
        if _isfinite(roll_sp) and _isfinite(roll) and _isfinite(pitch) and _isfinite(e) \
                and _isfinite(airspeed_m_s):
            if abs(roll) < _R90:
                c = _clamp(roll, -_R80, _R80)
                lim = abs(roll_sp)
                c = _clamp(c, -lim, lim)
                self.yaw_euler_rate = _tan(c) * _cos(pitch) * ONE_G / airspeed_m_s
                r_sp = _clamp(-_sin(roll) * e + _cos(roll) * _cos(pitch) * self.yaw_euler_rate,
                              -self.yaw_rmax, self.yaw_rmax)
            if not _isfinite(r_sp):
                r_sp = 0.0
        self.body_rates = (p_sp, q_sp, r_sp)
        return self.body_rates


class FixedwingAttitudeControl:
    """Module ``fw_att_control``: vehicle_attitude_setpoint + vehicle_attitude →
    vehicle_rates_setpoint; in Stabilized also the attitude setpoint from the sticks.

    Runs on each new ``vehicle_attitude`` while ``flag_control_attitude_enabled`` and the vehicle
    is a fixed-wing. As PX4:

    - Stabilized (manual, attitude, no climb-rate control): publishes
      ``vehicle_attitude_setpoint`` with roll = roll stick × FW_MAN_R_MAX, pitch = −pitch stick ×
      FW_MAN_P_MAX + FW_PSP_OFF (limited to ±FW_MAN_P_MAX), yaw = the current yaw, thrust x =
      (throttle + 1)/2.
    - Otherwise (Offboard attitude from SET_ATTITUDE_TARGET, the position controller) the
      latest ``vehicle_attitude_setpoint`` is followed: its roll and pitch (Euler of ``q_d``)
      go through :class:`FixedwingAttitudeLaws`; its yaw is not controlled (the yaw law keeps
      the turn coordinated). Airspeed: ``airspeed_validated`` CAS when FW_USE_AIRSPD and fresh
      (< 1 s), else FW_AIRSPD_TRIM, limited to [FW_AIRSPD_STALL, FW_AIRSPD_MAX].
    - In every manual attitude mode the yaw stick adds yaw_stick × FW_MAN_YR_MAX (limited
      ±FW_Y_RMAX) to the yaw-rate setpoint.
    - The rate setpoint carries the attitude setpoint's ``thrust_body`` (x for a fixed-wing).

    Not emulated: the wheel controller (FW_W_EN, runway takeoff steering), VTOL/tailsitter
    frames, autotune, flaps/spoilers.
    """

    name = "fw_att_control"

    def __init__(self, bus: Bus, params: Parameters, rate_hz: float = 200.0) -> None:
        self.rate_hz = rate_hz
        self._params = params
        self._gen = -1
        self.laws = FixedwingAttitudeLaws()
        self._att_sub = bus.subscribe(vehicle_attitude)
        self._att_sp_sub = bus.subscribe(vehicle_attitude_setpoint)
        self._mode_sub = bus.subscribe(vehicle_control_mode)
        self._status_sub = bus.subscribe(vehicle_status)
        self._manual_sub = bus.subscribe(manual_control_setpoint)
        self._airspeed_sub = bus.subscribe(airspeed_validated)
        self._mode = VehicleControlMode(0)
        self._vehicle_type = VEHICLE_TYPE_ROTARY_WING
        self._manual: ManualControlSetpoint | None = None
        self._att_sp: VehicleAttitudeSetpoint | None = None
        self._att_sp_euler = (math.nan, math.nan, math.nan)
        self._airspeed_cas = math.nan
        self._airspeed_us = -_AIRSPEED_TIMEOUT_US
        self._att_sp_pub = bus.advertise(vehicle_attitude_setpoint)
        self._rates_sp_pub = bus.advertise(vehicle_rates_setpoint)

    def _update_params(self) -> None:
        p = self._params
        self._gen = p.generation
        laws = self.laws
        laws.roll_tc = p["FW_R_TC"]
        laws.pitch_tc = p["FW_P_TC"]
        laws.roll_rmax = _radians(p["FW_R_RMAX"])
        laws.pitch_rmax_pos = _radians(p["FW_P_RMAX_POS"])
        laws.pitch_rmax_neg = _radians(p["FW_P_RMAX_NEG"])
        laws.yaw_rmax = _radians(p["FW_Y_RMAX"])
        self._man_r_max = _radians(p["FW_MAN_R_MAX"])
        self._man_p_max = _radians(p["FW_MAN_P_MAX"])
        self._man_yr_max = _radians(p["FW_MAN_YR_MAX"])
        self._psp_off = _radians(p["FW_PSP_OFF"])
        self._aspd = (p["FW_AIRSPD_TRIM"], p["FW_AIRSPD_STALL"], p["FW_AIRSPD_MAX"])
        self._use_airspeed = bool(p["FW_USE_AIRSPD"])

    def _airspeed(self, now_us: int) -> float:
        a = self._airspeed_sub.get() if self._airspeed_sub.updated() else None
        if a is not None:
            self._airspeed_cas = a.calibrated_airspeed_m_s
            self._airspeed_us = a.timestamp_us
        trim, stall, a_max = self._aspd
        airspeed = trim
        cas = self._airspeed_cas
        if self._use_airspeed and _isfinite(cas) and now_us - self._airspeed_us < _AIRSPEED_TIMEOUT_US:
            airspeed = max(0.5, cas)
        return _clamp(airspeed, stall, a_max)

    def _set_attitude_setpoint(self, sp: VehicleAttitudeSetpoint) -> None:
        self._att_sp = sp
        self._att_sp_euler = q_to_euler(sp.q_d) if all(map(_isfinite, sp.q_d)) else (math.nan,) * 3

    def update(self, now_us: int) -> None:
        if self._params.generation != self._gen:
            self._update_params()
        att = self._att_sub.get() if self._att_sub.updated() else None
        status = self._status_sub.get() if self._status_sub.updated() else None
        if status is not None:
            self._vehicle_type = status.vehicle_type
        mode = self._mode_sub.get() if self._mode_sub.updated() else None
        if mode is not None:
            self._mode = mode
        sp = self._att_sp_sub.get() if self._att_sp_sub.updated() else None
        if sp is not None:
            self._set_attitude_setpoint(sp)
        if att is None:
            return
        roll, pitch, yaw = q_to_euler(att.q)
        mode = self._mode
        fixed_wing = self._vehicle_type == VEHICLE_TYPE_FIXED_WING
        manual = None
        if mode.flag_control_manual_enabled and fixed_wing:
            m = self._manual_sub.get() if self._manual_sub.updated() else None
            if m is not None:
                self._manual = m
            manual = self._manual
            if manual is not None and mode.flag_control_attitude_enabled \
                    and not mode.flag_control_climb_rate_enabled:
                pmax = self._man_p_max
                roll_sp = manual.roll * self._man_r_max
                pitch_sp = _clamp(-manual.pitch * pmax + self._psp_off, -pmax, pmax)
                stab = VehicleAttitudeSetpoint(now_us, q_from_euler(roll_sp, pitch_sp, yaw),
                                               ((manual.throttle + 1.0) * 0.5, 0.0, 0.0))
                self._att_sp_pub.publish(stab)
                self._att_sp_sub.get()
                self._att_sp = stab
                self._att_sp_euler = (roll_sp, pitch_sp, yaw)
        if not (mode.flag_control_attitude_enabled and fixed_wing):
            return
        att_sp = self._att_sp
        if att_sp is None:
            return
        roll_sp, pitch_sp, _ = self._att_sp_euler
        if not (_isfinite(roll_sp) and _isfinite(pitch_sp)):
            return
        p_sp, q_sp, r_sp = self.laws.update(roll_sp, pitch_sp, roll, pitch, self._airspeed(now_us))
        if manual is not None:
            lim = self.laws.yaw_rmax
            r_sp += _clamp(manual.yaw * self._man_yr_max, -lim, lim)
        self._rates_sp_pub.publish(VehicleRatesSetpoint(now_us, p_sp, q_sp, r_sp, att_sp.thrust_body))
