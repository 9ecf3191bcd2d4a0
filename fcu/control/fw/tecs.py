"""Total Energy Control System (PX4 ``src/lib/tecs``): pitch and throttle setpoints for a
fixed-wing from altitude (or height-rate) and airspeed setpoints.

Throttle controls the specific total energy rate (potential + kinetic), pitch the specific
energy balance rate (potential − kinetic, weighted by FW_T_SPDWEIGHT). Altitude setpoints pass
through a jerk/acceleration-limited reference model; the airspeed measurement through a
two-state complementary filter. Used by ``fcu.control.fw.position_control``; a pure class,
no bus access.
"""

from __future__ import annotations

import math

from fcu.params import Parameters

TECS_MODE_NORMAL = 0
TECS_MODE_UNDERSPEED = 1
"""PX4 ``TECS::ECL_TECS_MODE`` values (``tecs_status.tecs_mode``)."""


_G = 9.80665
_EPS = 1.1920929e-07
_DT_MIN_S = 0.001
_DT_MAX_S = 1.0
_JERK_MAX = 1000.0
_TAS_ERROR_PERCENTAGE = 0.15
_isfinite = math.isfinite


def _clamp(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else (hi if v > hi else v)


def airspeed_filter_gains(speed_std_m_s: float, speed_rate_std_m_s2: float,
                          process_std_m_s2: float) -> tuple[float, float, float, float]:
    """Steady-state continuous Kalman gains ``(k00, k01, k10, k11)`` of the constant-rate
    airspeed model (state: airspeed, airspeed rate; both measured) for the given measurement
    and process standard deviations (FW_T_SPD_STD, FW_T_SPD_DEV_STD, FW_T_SPD_PRC_STD).
    Found by integrating the Riccati equation to its fixed point (run on parameter change)."""
    rv = max(speed_std_m_s, 1e-3) ** 2
    ra = max(speed_rate_std_m_s2, 1e-3) ** 2
    q = max(process_std_m_s2, 1e-3) ** 2
    p00, p01, p11 = rv, 0.0, ra
    h = 0.05 * min(rv, ra, q) / max(rv, ra, q, 1e-6)
    h = min(max(h, 1e-4), 1e-2)
    for _ in range(200000):
        d00 = 2.0 * p01 - (p00 * p00 / rv + p01 * p01 / ra)
        d01 = p11 - (p00 * p01 / rv + p01 * p11 / ra)
        d11 = q - (p01 * p01 / rv + p11 * p11 / ra)
        p00 += h * d00
        p01 += h * d01
        p11 += h * d11
        if abs(d00) + abs(d01) + abs(d11) < 1e-9:
            break
    return p00 / rv, p01 / ra, p01 / rv, p11 / ra


def max_speed_from_distance(jerk: float, accel: float, distance: float, final_speed: float) -> float:
    """Largest speed from which a jerk/acceleration-limited stop (to ``final_speed``) fits in
    ``distance`` (PX4 ``math::trajectory::computeMaxSpeedFromDistance``)."""
    b = 4.0 * accel * accel / jerk
    c = -2.0 * accel * distance - final_speed * final_speed
    return 0.5 * (-b + math.sqrt(b * b - 4.0 * c))


class TECS:
    """PX4's TECS with its parameters read from ``params`` (FW_T_*, FW_THR_*, FW_P_LIM_*,
    FW_AIRSPD_*), re-read whenever ``params.generation`` changes.

    Call :meth:`update` at the position controller's rate (PX4: 50 Hz). After each call the
    attributes ``pitch_setpoint_rad``, ``throttle_setpoint``, ``mode`` (TECS_MODE_*),
    ``underspeed_ratio`` (0..1) and the status fields named after PX4's ``tecs_status``
    (``altitude_reference_m``, ``height_rate_reference_m_s``, ``height_rate_setpoint_m_s``,
    ``true_airspeed_filtered_m_s``, ``true_airspeed_derivative_m_s2``,
    ``true_airspeed_setpoint_m_s``, ``true_airspeed_derivative_setpoint_m_s2``,
    ``total_energy_rate_m2_s3``, ``total_energy_rate_setpoint_m2_s3``,
    ``energy_balance_rate_m2_s3``, ``energy_balance_rate_setpoint_m2_s3``,
    ``pitch_integrator``, ``throttle_integrator``) hold the results.

    Behaviour as PX4: throttle = trim + feed-forward of the demanded total energy rate (scaled
    so FW_T_CLMB_MAX·g ↔ throttle_max and −FW_T_SINK_MIN·g ↔ throttle_min) + FW_T_THR_DAMP ×
    energy-rate error + integrator (FW_T_I_GAIN_THR, only with airspeed, frozen at the limits and
    while undersped); pitch = (FW_T_SEB_R_FF × balance-rate demand + FW_T_PTCH_DAMP × error) /
    (TAS·g) + integrator (FW_T_I_GAIN_PIT), rate-limited by FW_T_VERT_ACC / TAS per second.
    Altitude loop gain 1/FW_T_ALT_TC with FW_T_HRATE_FF feed-forward of the reference rate,
    airspeed loop gain 1/FW_T_TAS_TC. Underspeed: between FW_AIRSPD_MIN − 15 % and − 30 % of
    FW_AIRSPD_TRIM (TAS) the ratio ramps 0 → 1, moving the speed weight to 2 and throttle to max.
    The altitude reference model limits jerk (1000 m/s³, PX4's fixed value), acceleration
    (FW_T_VERT_ACC) and rate (target climb/sink rates).
    """

    def __init__(self, params: Parameters) -> None:
        self._params = params
        self._gen = -1
        self.pitch_setpoint_rad = 0.0
        self.throttle_setpoint = 0.0
        self.mode = TECS_MODE_NORMAL
        self.underspeed_ratio = 0.0
        self.altitude_reference_m = 0.0
        self.height_rate_reference_m_s = 0.0
        self.height_rate_setpoint_m_s = 0.0
        self.true_airspeed_filtered_m_s = 0.0
        self.true_airspeed_derivative_m_s2 = 0.0
        self.true_airspeed_setpoint_m_s = 0.0
        self.true_airspeed_derivative_setpoint_m_s2 = 0.0
        self.total_energy_rate_m2_s3 = 0.0
        self.total_energy_rate_setpoint_m2_s3 = 0.0
        self.energy_balance_rate_m2_s3 = 0.0
        self.energy_balance_rate_setpoint_m2_s3 = 0.0
        self.pitch_integrator = 0.0
        self.throttle_integrator = 0.0
        self._k = (0.0, 0.0, 0.0, 0.0)
        self._filter_key = (-1.0, -1.0, -1.0)
        self._ref_alt = 0.0
        self._ref_rate = 0.0
        self._vel_alt = 0.0
        self._vel_rate = 0.0
        self._alt_locked = False
        self._lock_alt = 0.0
        self._speed = 0.0
        self._speed_rate = 0.0
        self._ste_rate_filtered = 0.0
        self._was_gliding = False
        self.reset()

    def reset(self) -> None:
        """Forget all state: the next :meth:`update` re-initialises filters, reference model and
        integrators from the measurements (PX4 does this after a gap of more than 1 s)."""
        self._initialized = False

    def reset_integrals(self) -> None:
        """Zero the pitch and throttle integrators (PX4 ``resetIntegrals``)."""
        self.pitch_integrator = 0.0
        self.throttle_integrator = 0.0

    def handle_alt_step(self, altitude_m: float, height_rate_m_s: float) -> None:
        """Re-initialise the altitude reference model after an estimator altitude reset."""
        self._reference_init(altitude_m, height_rate_m_s)

    def _update_params(self) -> None:
        p = self._params
        self._gen = p.generation
        self._climb_max = p["FW_T_CLMB_MAX"]
        self._sink_min = p["FW_T_SINK_MIN"]
        self._sink_max = p["FW_T_SINK_MAX"]
        self._vert_acc = p["FW_T_VERT_ACC"]
        self._alt_gain = 1.0 / max(p["FW_T_ALT_TC"], 0.1)
        self._alt_ff = p["FW_T_HRATE_FF"]
        self._tas_gain = 1.0 / max(p["FW_T_TAS_TC"], 0.1)
        self._thr_damp = p["FW_T_THR_DAMP"]
        self._ptch_damp = p["FW_T_PTCH_DAMP"]
        self._i_thr = p["FW_T_I_GAIN_THR"]
        self._i_pit = p["FW_T_I_GAIN_PIT"]
        self._spd_weight = p["FW_T_SPDWEIGHT"]
        self._rll2thr = p["FW_T_RLL2THR"]
        self._ste_tc = p["FW_T_STE_R_TC"]
        self._seb_ff = p["FW_T_SEB_R_FF"]
        self._thr_slew = p["FW_THR_SLEW_MAX"]
        self._eas_trim = p["FW_AIRSPD_TRIM"]
        self._defaults = (p["FW_THR_MIN"], p["FW_THR_MAX"], p["FW_THR_TRIM"],
                          math.radians(p["FW_P_LIM_MIN"]), math.radians(p["FW_P_LIM_MAX"]),
                          p["FW_T_CLMB_R_SP"], p["FW_T_SINK_R_SP"],
                          p["FW_AIRSPD_MIN"], p["FW_AIRSPD_MAX"])
        key = (p["FW_T_SPD_STD"], p["FW_T_SPD_DEV_STD"], p["FW_T_SPD_PRC_STD"])
        if key != self._filter_key:
            self._filter_key = key
            self._k = airspeed_filter_gains(*key)

    def _reference_init(self, altitude_m: float, height_rate_m_s: float) -> None:
        alt = altitude_m if _isfinite(altitude_m) else 0.0
        rate = height_rate_m_s if _isfinite(height_rate_m_s) else 0.0
        self._ref_alt = self._vel_alt = alt
        self._ref_rate = self._vel_rate = rate
        self._alt_locked = False

    def _reference_update(self, dt: float, alt_sp: float, rate_sp: float, alt: float, hgt_rate: float,
                          climb_target: float, sink_target: float) -> float:
        """Advance the altitude reference; returns the direct height-rate setpoint (NaN when
        the altitude loop is closed on the reference)."""
        current = alt if _isfinite(alt) else 0.0
        acc = self._vert_acc
        climb_max = self._climb_max
        sink_max = self._sink_max
        control_altitude = True
        if not _isfinite(alt_sp) and not _isfinite(rate_sp):
            self._vel_alt, self._vel_rate, self._alt_locked = current, 0.0, False
            target_alt = current
        elif _isfinite(rate_sp):
            demand = _clamp(rate_sp, -sink_max, climb_max)
            step = acc * dt
            v = self._vel_rate
            v = _clamp(demand, v - step, v + step)
            self._vel_rate = v
            if demand == 0.0 and abs(v) < 1e-3:
                self._vel_rate = 0.0
                if not self._alt_locked:
                    self._alt_locked = True
                    self._lock_alt = current
                target_alt = self._lock_alt
            else:
                self._alt_locked = False
                control_altitude = False
                target_alt = current
        else:
            self._vel_alt, self._vel_rate, self._alt_locked = alt_sp, hgt_rate, False
            target_alt = alt_sp
        if not control_altitude:
            self._ref_rate = self._vel_rate
            self._ref_alt = current
            return self._vel_rate
        d = target_alt - self._ref_alt
        ad = abs(d)
        target = max_speed_from_distance(_JERK_MAX, acc, ad, 0.0)
        target = min(target, ad / dt)
        target = target if d >= 0.0 else -target
        target = _clamp(target, -min(sink_target, sink_max), min(climb_target, climb_max))
        step = acc * dt
        r = _clamp(target, self._ref_rate - step, self._ref_rate + step)
        self._ref_rate = r
        self._ref_alt += r * dt
        return math.nan

    def _airspeed_filter_update(self, dt: float, eas: float, eas_rate: float, enabled: bool) -> None:
        speed = eas if (enabled and _isfinite(eas)) else self._eas_trim
        rate_meas = eas_rate if (enabled and _isfinite(eas_rate)) else 0.0
        k00, k01, k10, k11 = self._k
        pred_v = self._speed + dt * self._speed_rate
        pred_a = self._speed_rate
        iv = speed - pred_v
        ia = rate_meas - pred_a
        v = pred_v + dt * (k00 * iv + k01 * ia)
        a = pred_a + dt * (k10 * iv + k11 * ia)
        if v < _EPS:
            v = 0.0
            iv0 = (-pred_v / dt - k01 * ia) / k00 if k00 > _EPS else 0.0
            a = pred_a + dt * (k10 * iv0 + k11 * ia)
        self._speed = v
        self._speed_rate = a

    def update(self, dt_s: float, altitude_m: float, altitude_setpoint_m: float,
               height_rate_setpoint_m_s: float, height_rate_m_s: float,
               eas_m_s: float, eas_setpoint_m_s: float, pitch_rad: float, *,
               eas_to_tas: float = 1.0,
               speed_deriv_forward_m_s2: float = 0.0,
               throttle_min: float | None = None,
               throttle_max: float | None = None,
               throttle_trim: float | None = None,
               pitch_min_rad: float | None = None,
               pitch_max_rad: float | None = None,
               climb_rate_target_m_s: float | None = None,
               sink_rate_target_m_s: float | None = None,
               eas_min_m_s: float | None = None,
               eas_max_m_s: float | None = None,
               load_factor: float = 1.0,
               airspeed_enabled: bool = True,
               underspeed_detection: bool = True,
               gliding: bool = False) -> tuple[float, float]:
        """One TECS step; returns ``(pitch_setpoint_rad, throttle_setpoint)``.

        Inputs (heights positive up, AMSL or any consistent datum):

        - ``dt_s``: time since the previous call (s); < 1 ms: no update (previous outputs
          returned); > 1 s or the first call: re-initialise from the measurements (as PX4).
        - ``altitude_m``, ``altitude_setpoint_m``: current and demanded altitude.
        - ``height_rate_setpoint_m_s``: demanded climb rate (+up); NaN = follow the altitude
          setpoint through the reference model (PX4's ``hgt_rate_sp = NAN``). A finite value
          overrides the altitude loop (manual altitude modes, flare sink rate); a finite 0
          locks the altitude where the climb rate reached zero.
        - ``height_rate_m_s``: measured climb rate (+up, i.e. −v_down).
        - ``eas_m_s``, ``eas_setpoint_m_s``: equivalent airspeed and its setpoint (m/s);
          ``eas_m_s`` NaN or ``airspeed_enabled=False``: airspeed-less mode (trim airspeed
          assumed, pitch controls height only). The setpoint is limited to
          [eas_min, eas_max]; NaN means FW_AIRSPD_TRIM.
        - ``pitch_rad``: current pitch (FRD Euler, +nose up); unused by PX4's TECS as well.
        - ``eas_to_tas``: TAS/EAS ratio.
        - ``speed_deriv_forward_m_s2``: body-x acceleration minus gravity's component along
          body x (PX4's ``speed_deriv_forward``), the airspeed-rate measurement.
        - ``throttle_min/max/trim``: throttle limits and level-flight trim (0..1); default
          FW_THR_MIN, FW_THR_MAX, FW_THR_TRIM.
        - ``pitch_min_rad/max_rad``: pitch setpoint limits; default FW_P_LIM_MIN/MAX.
        - ``climb_rate_target_m_s``, ``sink_rate_target_m_s`` (both > 0): rates the altitude
          reference model uses; default FW_T_CLMB_R_SP, FW_T_SINK_R_SP.
        - ``eas_min_m_s``, ``eas_max_m_s``: airspeed setpoint limits; default FW_AIRSPD_MIN/MAX
          (``eas_min`` is also the underspeed threshold).
        - ``load_factor``: 1/cos(roll) of the commanded turn; drives the FW_T_RLL2THR
          total-energy-rate increase.
        - ``underspeed_detection``: enable PX4's underspeed protection (below FW_AIRSPD_MIN
          the altitude demand is progressively dropped in favour of airspeed, throttle to max).
        - ``gliding``: no thrust (throttle held at ``throttle_min``, throttle integrator not
          propagated) and pitch controls airspeed only (speed weight 2), PX4's fast-descend
          behaviour at ratio 1 without its airspeed override; on leaving it the pitch
          integrator is cleared (as PX4 ramping fast descend down).
        """
        if self._params.generation != self._gen:
            self._update_params()
        d = self._defaults
        thr_min = d[0] if throttle_min is None else throttle_min
        thr_max = d[1] if throttle_max is None else throttle_max
        thr_trim = d[2] if throttle_trim is None else throttle_trim
        p_min = d[3] if pitch_min_rad is None else pitch_min_rad
        p_max = d[4] if pitch_max_rad is None else pitch_max_rad
        climb_target = d[5] if climb_rate_target_m_s is None else climb_rate_target_m_s
        sink_target = d[6] if sink_rate_target_m_s is None else sink_rate_target_m_s
        eas_min = d[7] if eas_min_m_s is None else eas_min_m_s
        eas_max = d[8] if eas_max_m_s is None else eas_max_m_s
        if not _isfinite(eas_setpoint_m_s):
            eas_setpoint_m_s = self._eas_trim
        eas_sp = _clamp(eas_setpoint_m_s, eas_min, max(eas_min, eas_max))
        tas_sp = eas_to_tas * eas_sp
        tas_min = eas_to_tas * eas_min
        hgt_rate = height_rate_m_s if _isfinite(height_rate_m_s) else 0.0
        enabled = airspeed_enabled and _isfinite(eas_m_s)

        first = not self._initialized or dt_s > _DT_MAX_S or not _isfinite(dt_s)
        if not first and dt_s < _DT_MIN_S:
            return self.pitch_setpoint_rad, self.throttle_setpoint
        if first:
            self._initialized = True
            self._reference_init(altitude_m, hgt_rate)
            self._speed = eas_m_s if enabled else self._eas_trim
            self._speed_rate = 0.0
            self.reset_integrals()
            self._was_gliding = gliding
            tas_sp = eas_to_tas * self._speed
            direct = math.nan
            dt = 0.0
        else:
            dt = dt_s
            self._airspeed_filter_update(dt, eas_m_s, speed_deriv_forward_m_s2 / max(eas_to_tas, _EPS),
                                         enabled)
            if gliding:
                self._reference_init(altitude_m, hgt_rate)
                direct = math.nan
            else:
                direct = self._reference_update(dt, altitude_setpoint_m, height_rate_setpoint_m_s,
                                                altitude_m, hgt_rate, climb_target, sink_target)
            if self._was_gliding and not gliding:
                self.pitch_integrator = 0.0
            self._was_gliding = gliding

        g = _G
        fd = 1.0 if gliding else 0.0
        tas = eas_to_tas * self._speed
        tas_rate = eas_to_tas * self._speed_rate
        ste_max = max(self._climb_max, _EPS) * g
        ste_min = -max(self._sink_min, _EPS) * g

        if enabled:
            scale = (fd * 0.5 + 0.5) / max(tas, _EPS)
            tas_rate_sp = _clamp((tas_sp - tas) * self._tas_gain, scale * ste_min, scale * ste_max)
        else:
            tas_rate_sp = 0.0
        if _isfinite(direct):
            alt_rate_sp = direct
        else:
            alt_rate_sp = (self._ref_alt - altitude_m) * self._alt_gain + self._alt_ff * self._ref_rate
            alt_rate_sp = _clamp(alt_rate_sp, -self._sink_max, self._climb_max)
        spe_sp = alt_rate_sp * g
        ske_sp = tas * tas_rate_sp
        spe_est = hgt_rate * g
        ske_est = tas * tas_rate

        if underspeed_detection and enabled:
            bound = _TAS_ERROR_PERCENTAGE * self._eas_trim
            fully = max(tas_min - 2.0 * bound, 0.0)
            starting = max(tas_min - bound, fully)
            ratio = 1.0 - _clamp((tas - fully) / max(starting - fully, _EPS), 0.0, 1.0)
        else:
            ratio = 0.0
        self.underspeed_ratio = ratio
        self.mode = TECS_MODE_UNDERSPEED if ratio > _EPS else TECS_MODE_NORMAL

        w = _clamp(self._spd_weight, 0.0, 2.0)
        m = max(ratio, fd)
        w = m * 2.0 + (1.0 - m) * w
        if not enabled:
            w = 0.0
        spe_w = _clamp(2.0 - w, 0.0, 2.0)
        ske_w = _clamp(w, 0.0, 2.0)
        seb_sp = spe_sp * spe_w - ske_sp * ske_w
        seb_est = spe_est * spe_w - ske_est * ske_w
        seb_err = seb_sp - seb_est

        if dt > 0.0:
            if self._i_pit > _EPS:
                u = seb_err * self._i_pit / (max(tas, tas_min) * g)
                if not _isfinite(u):
                    u = 0.0
                if self.pitch_setpoint_rad >= p_max:
                    u = min(u, 0.0)
                elif self.pitch_setpoint_rad <= p_min:
                    u = max(u, 0.0)
                integ = self.pitch_integrator + u * dt
                self.pitch_integrator = integ if _isfinite(integ) else 0.0
            else:
                self.pitch_integrator = 0.0
        speed_for_seb = tas if (enabled and tas > _EPS) else self._eas_trim
        pitch_unc = ((seb_err * self._ptch_damp + self._seb_ff * seb_sp) / (speed_for_seb * g)
                     + self.pitch_integrator)
        if not _isfinite(pitch_unc):
            pitch_unc = self.pitch_integrator
        pitch = _clamp(pitch_unc, p_min, p_max)
        if dt > 0.0:
            inc = dt * self._vert_acc / max(tas, _EPS)
            prev = self.pitch_setpoint_rad
            pitch = _clamp(_clamp(pitch, prev - inc, prev + inc), p_min, p_max)

        ste_raw = spe_est + ske_est
        if dt > 0.0:
            alpha = dt / (self._ste_tc + dt)
            self._ste_rate_filtered += alpha * (ste_raw - self._ste_rate_filtered)
        else:
            self._ste_rate_filtered = ste_raw
        ste_sp = _clamp(spe_sp + ske_sp + self._rll2thr * (load_factor - 1.0), ste_min, ste_max)
        ste_est = self._ste_rate_filtered
        ste_err = ste_sp - ste_est
        to_thr = 1.0 / (ste_max - ste_min)
        if gliding:
            throttle = thr_min
        else:
            if dt > 0.0 and enabled:
                if self._i_thr > _EPS:
                    u = ste_err * self._i_thr * dt * to_thr * (1.0 - ratio)
                    if self.throttle_setpoint >= thr_max:
                        u = min(0.0, u)
                    if self.throttle_setpoint <= thr_min:
                        u = max(0.0, u)
                    self.throttle_integrator = self.throttle_integrator + u if _isfinite(u) else 0.0
                else:
                    self.throttle_integrator = 0.0
            if ste_sp >= _EPS:
                predicted = thr_trim + ste_sp * (thr_max - thr_trim) / ste_max
            else:
                predicted = thr_trim - ste_sp * (thr_trim - thr_min) / ste_min
            throttle = ste_err * self._thr_damp * to_thr + predicted
            throttle += self.throttle_integrator if enabled else max(0.0, self.throttle_integrator)
            throttle = ratio * thr_max + (1.0 - ratio) * throttle
            throttle = _clamp(throttle, thr_min, thr_max)
        if dt > 0.0 and abs(self._thr_slew) > _EPS:
            lim = dt * (thr_max - thr_min) * self._thr_slew
            prev = self.throttle_setpoint
            throttle = _clamp(throttle, prev - lim, prev + lim)
        throttle = _clamp(throttle, thr_min, thr_max)

        self.pitch_setpoint_rad = pitch
        self.throttle_setpoint = throttle
        self.altitude_reference_m = self._ref_alt
        self.height_rate_reference_m_s = self._ref_rate
        self.height_rate_setpoint_m_s = alt_rate_sp
        self.true_airspeed_filtered_m_s = tas
        self.true_airspeed_derivative_m_s2 = tas_rate
        self.true_airspeed_setpoint_m_s = tas_sp
        self.true_airspeed_derivative_setpoint_m_s2 = tas_rate_sp
        self.total_energy_rate_m2_s3 = ste_est
        self.total_energy_rate_setpoint_m2_s3 = ste_sp
        self.energy_balance_rate_m2_s3 = seb_est
        self.energy_balance_rate_setpoint_m2_s3 = seb_sp
        return pitch, throttle
