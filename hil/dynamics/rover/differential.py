"""Differential (skid-steer) rover: airframe 10048 ``sihsim_rover_differential``.

PX4's stored SIH has no differential model (its airframe names SIH_VEHICLE_TYPE 6, which that
SIH does not implement); this one is written on SIH's rover body and friction
(:mod:`hil.dynamics.rover.planar`).

Inputs (PX4 ``rover_differential``): ``motors[0]`` right wheel side, ``motors[1]`` left wheel
side, each in [-1, 1] (+ = forward). Per step:

* Each side's command follows with the lag SIH_T_TAU (c_R, c_L).
* Each side is a DC drive: force F_side = (EMU_RV_F_MAX / 2)·(c − s/V), with s the side's
  ground speed (right u − r·W/2, left u + r·W/2; W = EMU_RV_WHL_TRACK) and V = EMU_RV_V_MAX the
  no-load speed at full command: the force falls to 0 as the side reaches c·V (back-EMF).
  Sum: F_x = F_R + F_L, yaw moment (F_L − F_R)·W/2. Left faster than right turns right.
* Lateral tyre grip as the Ackermann model's two axles: −2·C·v/max(|u|, 0.05 m/s),
  C = EMU_RV_CORNER, so the vehicle does not slide sideways in a turn.
* In steady state without friction: u = V·(c_R + c_L)/2 and r = V·(c_L − c_R)/W; spin in place
  (c_R = −c_L) turns about the centre.
"""

from __future__ import annotations

from collections.abc import Sequence

from hil.dynamics.rover.planar import ROLLING_THRESHOLD_MPS, PlanarRover, RoverConfig, command, lag


class DifferentialRover(PlanarRover):
    """A skid-steer rover with two reversible wheel sides; see the module docstring.

    Args:
        config: physical constants (default: airframe 10048's values, see
            :data:`hil.dynamics.rover.entries.DIFFERENTIAL_DEFAULTS`).

    Extra attribute: ``motor_outputs`` (lagged right, left commands).
    """

    turn_right_commands = ((0.3, 0.9), ())
    """Right side slower than the left: a forward right turn (for the contract suite)."""

    def _configure(self, config: RoverConfig) -> None:
        f = config.force_max_n
        vmax = config.wheel_speed_max_mps
        w = config.wheel_track_m
        self._half_f = 0.5 * f
        self._mz_gain = 0.25 * f * w
        self._kx = f / vmax if vmax > 0.0 else 0.0
        self._kr = 0.25 * f * w * w / vmax if vmax > 0.0 else 0.0
        self._c2 = 2.0 * config.cornering_n_per_rad

    def _stop_actuators(self) -> None:
        self._cr = 0.0
        self._cl = 0.0

    @property
    def motor_outputs(self) -> tuple[float, ...]:
        return (self._cr, self._cl)

    def _drive(self, motors: Sequence[float], servos: Sequence[float], dt_s: float,
               alpha: float) -> tuple[float, float, float, float, float, float]:
        cr = lag(self._cr, command(motors, 0), alpha)
        cl = lag(self._cl, command(motors, 1), alpha)
        self._cr, self._cl = cr, cl
        u = self._u
        au = u if u >= 0.0 else -u
        return (self._half_f * (cr + cl), self._kx, 0.0, self._c2 / max(au, ROLLING_THRESHOLD_MPS),
                self._mz_gain * (cl - cr), self._kr)
