"""Mecanum (holonomic) rover: airframe 10049 ``sihsim_rover_mecanum``.

PX4's stored SIH has no mecanum model (its airframe names SIH_VEHICLE_TYPE 7, which that SIH
does not implement); this one is written on SIH's rover body and friction
(:mod:`hil.dynamics.rover.planar`).

Inputs (PX4 ``rover_mecanum``): ``motors[0..3]`` = right front, left front, right back, left
back, each in [-1, 1]. Wheel i with 45° rollers couples to the body velocity through
J_i = (1, σ_i, τ_i·ℓ) (u, v, r), ℓ = (EMU_RV_WHL_BASE + EMU_RV_WHL_TRACK)/2, with
(σ, τ) = RF (−1, −1), LF (+1, +1), RB (+1, −1), LB (−1, +1): PX4's inverse kinematics transposed.
Per step:

* Each wheel's command follows with the lag SIH_T_TAU (c_i).
* Each wheel is a DC drive along its roller-free direction: F_i = (EMU_RV_F_MAX / 4)·(c_i − J_i·q̇/V)
  (V = EMU_RV_V_MAX the no-load speed at full command); the body receives Σ J_iᵀ·F_i. The
  columns of J are orthogonal, so x, y and yaw decouple: in steady state without friction
  u = V·Σc_i/4, v = V·Σσ_i·c_i/4, r = V·Στ_i·c_i/(4ℓ).
* Friction, drag and integration: :mod:`hil.dynamics.rover.planar`.
"""

from __future__ import annotations

from collections.abc import Sequence

from hil.dynamics.rover.planar import PlanarRover, RoverConfig, command, lag


class MecanumRover(PlanarRover):
    """A four-wheel mecanum rover (x, y and yaw independent); see the module docstring.

    Args:
        config: physical constants (default: airframe 10049's values, see
            :data:`hil.dynamics.rover.entries.MECANUM_DEFAULTS`).

    Extra attribute: ``motor_outputs`` (lagged RF, LF, RB, LB commands).
    """

    turn_right_commands = ((0.3, 0.9, 0.3, 0.9), ())
    """Right wheels slower than the left: a forward right turn (for the contract suite)."""

    def _configure(self, config: RoverConfig) -> None:
        f = config.force_max_n
        vmax = config.wheel_speed_max_mps
        arm = 0.5 * (config.wheel_base_m + config.wheel_track_m)
        self._quarter_f = 0.25 * f
        self._mz_gain = 0.25 * f * arm
        self._k = f / vmax if vmax > 0.0 else 0.0
        self._kr = f * arm * arm / vmax if vmax > 0.0 else 0.0

    def _stop_actuators(self) -> None:
        self._c = (0.0, 0.0, 0.0, 0.0)

    @property
    def motor_outputs(self) -> tuple[float, ...]:
        return self._c

    def _drive(self, motors: Sequence[float], servos: Sequence[float], dt_s: float,
               alpha: float) -> tuple[float, float, float, float, float, float]:
        rf, lf, rb, lb = self._c
        rf = lag(rf, command(motors, 0), alpha)
        lf = lag(lf, command(motors, 1), alpha)
        rb = lag(rb, command(motors, 2), alpha)
        lb = lag(lb, command(motors, 3), alpha)
        self._c = (rf, lf, rb, lb)
        qf = self._quarter_f
        return (qf * (rf + lf + rb + lb), self._k, qf * (lf + rb - rf - lb), self._k,
                self._mz_gain * (lf + lb - rf - rb), self._kr)
