"""Hover-thrust estimator (PX4 ``mc_hover_thrust_estimator``).

:class:`ZeroOrderHoverThrustEkf` is PX4's ``ZeroOrderHoverThrustEkf``
(``zero_order_hover_thrust_ekf.cpp/.hpp``); :class:`MulticopterHoverThrustEstimator` is the module
around it (``MulticopterHoverThrustEstimator.cpp``), publishing ``hover_thrust_estimate`` for
mc_pos_control (which uses it when valid and MPC_USE_HTE).
"""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.control.mc.control_math import ONE_G
from fcu.hysteresis import Hysteresis
from fcu.msg.hover_thrust import HoverThrustEstimate
from fcu.msg.status import ArmingState
from fcu.msg.topics import (
    control_allocator_status,
    hover_thrust_estimate,
    vehicle_attitude,
    vehicle_land_detected,
    vehicle_local_position,
    vehicle_status,
    vehicle_thrust_setpoint,
)
from fcu.params import Parameters

_NOISE_LEARNING_TAU_S = 2.0
_LPF_TAU_S = 1.0


def _clamp(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else (hi if v > hi else v)


class ZeroOrderHoverThrustEkf:
    """One-state Kalman filter on the hover thrust T_h (normalised, up positive).

    Model: T_h is constant plus process noise (variance growth ``process_var``·dt² per
    predict); the measurement is the vertical acceleration (m/s², up), predicted as
    g·T/T_h − g for the allocated collective thrust T (up), so H = −g·T/T_h². A measurement whose
    normalised innovation squared exceeds the gate (``gate_size`` σ) is rejected; if rejections
    persist (the signed test ratio, low-passed with 1 s, exceeds 0.2 in magnitude) the state
    variance is bumped by 1000·process_var·dt². The measurement variance R is learned from the
    de-biased residual with a 2 s forgetting time, limited to [1, 400], and scaled by
    ``acc_var_scale`` (fast vertical/horizontal motion). T_h stays in [hover_thr_min,
    hover_thr_max]; its variance in [1e-10, 1].
    """

    __slots__ = ("hover_thr", "hover_thr_min", "hover_thr_max", "gate_size", "state_var", "process_var",
                 "acc_var", "acc_var_scale", "dt", "innov", "innov_var", "innov_test_ratio",
                 "_residual_lpf", "_signed_ratio_lpf")

    def __init__(self) -> None:
        self.hover_thr = 0.5
        self.hover_thr_min = 0.1
        self.hover_thr_max = 0.9
        self.gate_size = 3.0
        self.state_var = 0.01
        self.process_var = 12.5e-6
        self.acc_var = 5.0
        self.acc_var_scale = 1.0
        self.dt = 0.02
        self.innov = 0.0
        self.innov_var = 0.0
        self.innov_test_ratio = 0.0
        self._residual_lpf = 0.0
        self._signed_ratio_lpf = 0.0

    def reset_accel_noise(self) -> None:
        self.acc_var = 5.0

    def set_hover_thrust(self, hover_thrust: float) -> None:
        self.hover_thr = _clamp(hover_thrust, 0.1, 0.9)

    def set_process_noise_std_dev(self, std: float) -> None:
        self.process_var = std * std

    def set_measurement_noise_scale(self, scale: float) -> None:
        self.acc_var_scale = scale * scale

    def set_hover_thrust_std_dev(self, std: float) -> None:
        self.state_var = std * std

    def predict(self, dt: float) -> None:
        self.state_var += self.process_var * dt * dt
        self.dt = dt

    def predicted_acc_z(self, thrust: float) -> float:
        return ONE_G * thrust / self.hover_thr - ONE_G

    def fuse_acc_z(self, acc_z: float, thrust: float) -> None:
        """Fuse a vertical acceleration ``acc_z`` (m/s², up) measured with collective thrust
        ``thrust`` (normalised, up)."""
        h = -ONE_G * thrust / (self.hover_thr * self.hover_thr)
        r = self.acc_var * self.acc_var_scale
        p = self.state_var
        innov_var = max(h * p * h + r, r)
        innov = acc_z - self.predicted_acc_z(thrust)
        k = p * h / innov_var
        ratio = innov * innov / (self.gate_size * self.gate_size * innov_var)
        residual = innov
        if ratio < 1.0:
            self.hover_thr = _clamp(self.hover_thr + k * innov, self.hover_thr_min, self.hover_thr_max)
            self.state_var = _clamp((1.0 - k * h) * p, 1e-10, 1.0)
            residual = acc_z - self.predicted_acc_z(thrust)
        elif abs(self._signed_ratio_lpf) > 0.2:
            self.state_var += 1e3 * self.process_var * self.dt * self.dt
        signed_ratio = math.copysign(ratio, innov) if innov != 0.0 else 0.0
        alpha = self.dt / (_LPF_TAU_S + self.dt)
        self._residual_lpf = (1.0 - alpha) * self._residual_lpf + alpha * residual
        self._signed_ratio_lpf = ((1.0 - alpha) * self._signed_ratio_lpf
                                  + alpha * _clamp(signed_ratio, -1.0, 1.0))
        alpha = self.dt / (_NOISE_LEARNING_TAU_S + self.dt)
        res = residual - self._residual_lpf
        self.acc_var = _clamp((1.0 - alpha) * self.acc_var + alpha * (res * res + h * self.state_var * h),
                              1.0, 400.0)
        self.innov, self.innov_var, self.innov_test_ratio = innov, innov_var, ratio


class MulticopterHoverThrustEstimator:
    """Module ``mc_hover_thrust_estimator``: vehicle_local_position (+ vehicle_thrust_setpoint,
    control_allocator_status, vehicle_attitude, vehicle_status, vehicle_land_detected) →
    hover_thrust_estimate.

    Runs on each new ``vehicle_local_position``. In the air (armed, not landed, and once
    ``dist_bottom`` > 1 m since the last landing) with 1 ms < dt < 1 s and a finite ``az``: predict;
    then, if a thrust setpoint arrived since the last run (and an allocator status exists) and
    the thrust setpoint and the attitude are < 20 ms old, the allocated thrust (setpoint − unallocated,
    rotated to NED) and −az are fused, with the measurement noise scaled by
    max(1, |vz| − HTE_VZ_THR + 1, |v_xy| − HTE_VXY_THR + 1); the estimate is valid when its
    variance is < 0.001 (and, to become valid, the test ratio < 1) for 2 s; every fusion is
    published. Otherwise validity is dropped (one invalid message with NaN values is published
    when it was valid) and, while disarmed, the filter is reset to MPC_THR_HOVER ± HTE_HT_ERR_INIT.
    The estimate is bounded to MPC_THR_HOVER ± HTE_THR_RANGE (within [0.1, 0.8] / [0.2, 0.9]).
    """

    name = "mc_hover_thrust_estimator"

    def __init__(self, bus: Bus, params: Parameters, rate_hz: float = 100.0) -> None:
        self.rate_hz = rate_hz
        self._params = params
        self._gen = -1
        self.ekf = ZeroOrderHoverThrustEkf()
        self._lpos_sub = bus.subscribe(vehicle_local_position)
        self._land_sub = bus.subscribe(vehicle_land_detected)
        self._status_sub = bus.subscribe(vehicle_status)
        self._att_sub = bus.subscribe(vehicle_attitude)
        self._thrust_sub = bus.subscribe(vehicle_thrust_setpoint)
        self._alloc_sub = bus.subscribe(control_allocator_status)
        self._pub = bus.advertise(hover_thrust_estimate)
        self._valid_hysteresis = Hysteresis(False, time_from_false_us=2_000_000)
        self._err_init = math.nan
        self._last_us = 0
        self.armed = self.landed = self.in_air = self.valid = False
        self._update_params()
        self.reset()

    def reset(self) -> None:
        e = self.ekf
        e.set_hover_thrust(self._params["MPC_THR_HOVER"])
        e.set_hover_thrust_std_dev(self._params["HTE_HT_ERR_INIT"])
        e.reset_accel_noise()

    def _update_params(self) -> None:
        p = self._params
        self._gen = p.generation
        e = self.ekf
        e.set_process_noise_std_dev(p["HTE_HT_NOISE"])
        err = p["HTE_HT_ERR_INIT"]
        if not abs(err - self._err_init) <= 1.1920929e-07:
            e.set_hover_thrust_std_dev(err)
        self._err_init = err
        e.gate_size = p["HTE_ACC_GATE"]
        hover, rng = p["MPC_THR_HOVER"], p["HTE_THR_RANGE"]
        e.hover_thr_min = _clamp(hover - rng, 0.1, 0.8)  # 0.1 floor: PX4 PR #28365 (never 0 %)
        e.hover_thr_max = _clamp(hover + rng, 0.2, 0.9)
        self._vz_thr = p["HTE_VZ_THR"]
        self._vxy_thr = p["HTE_VXY_THR"]

    def update(self, now_us: int) -> None:
        land = self._land_sub.update()
        if land is not None:
            self.landed = land.landed
            if land.landed:
                self.in_air = False
        lp = self._lpos_sub.update()
        if lp is None:
            return
        if not self.landed and lp.dist_bottom > 1.0:
            self.in_air = True
        if self._params.generation != self._gen:
            self._update_params()
        st = self._status_sub.update()
        if st is not None:
            self.armed = st.arming_state == ArmingState.ARMED
        dt = (lp.timestamp_us - self._last_us) * 1e-6
        self._last_us = lp.timestamp_us
        e = self.ekf

        if self.armed and self.in_air and 0.001 < dt < 1.0 and math.isfinite(lp.az):
            e.predict(dt)
            att = self._att_sub.get()
            thr = self._thrust_sub.update()
            # PX4 also waits for a new control_allocator_status, which it publishes every 5 ms;
            # fcu.allocation skips a status identical to the last clean one, so the latest counts.
            alloc = self._alloc_sub.peek() if thr is not None else None
            if (thr is not None and alloc is not None and att is not None
                    and now_us - thr.timestamp_us < 20_000 and now_us - att.timestamp_us < 20_000):
                tx, ty, tz = (s - u for s, u in zip(thr.xyz, alloc.unallocated_thrust, strict=True))
                qw, qx, qy, qz = att.q
                thrust_z = (2.0 * (qx * qz - qw * qy) * tx + 2.0 * (qy * qz + qw * qx) * ty
                            + (1.0 - 2.0 * (qx * qx + qy * qy)) * tz)
                if math.isfinite(thrust_z):
                    cz = max(abs(lp.vz) - self._vz_thr + 1.0, 1.0)
                    cxy = max(math.hypot(lp.vx, lp.vy) - self._vxy_thr + 1.0, 1.0)
                    e.set_measurement_noise_scale(max(cxy, cz))
                    e.fuse_acc_z(-lp.az, -thrust_z)
                    valid = e.state_var < 0.001
                    if not self.valid:
                        valid = valid and e.innov_test_ratio < 1.0
                    self.valid = self._valid_hysteresis.set_state_and_update(valid, lp.timestamp_us)
                    self._pub.publish(HoverThrustEstimate(
                        now_us, thr.timestamp_us, e.hover_thr, e.state_var, e.innov, e.innov_var,
                        e.innov_test_ratio, e.acc_var, self.valid))
        else:
            self._valid_hysteresis.set_state_and_update(False, now_us)
            if not self.armed:
                self.reset()
            if self.valid:
                self._pub.publish(HoverThrustEstimate(now_us))
                self.valid = False
