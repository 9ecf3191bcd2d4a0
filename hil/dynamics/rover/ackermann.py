"""Ackermann rover: PX4 SIH's rover model (SIH_VEHICLE_TYPE 5, airframe 10045).

Inputs (PX4 ``rover_ackermann``): ``motors[0]`` drive throttle t in [-1, 1] (+ forward),
``servos[0]`` steering in [-1, 1] (+ = right). Per step:

* Actuators: both follow their command with SIH's first-order lag SIH_T_TAU; the steering angle
  δ = EMU_RV_STR_MAX·steering then moves at most EMU_RV_STR_RATE·dt (a servo's slew; SIH has
  none; the default 10.47 rad/s is a hobby servo's 0.1 s per 60°, faster than PX4's
  RA_STR_RATE_LIM of 360°/s, so the controller's limit governs).
* Drive: F_x = EMU_RV_F_MAX·t (SIH MAX_THROTTLE_FORCE), no back-EMF: the top speed is where
  drive, rolling friction and the quadratic drag SIH_KDV balance (defaults: 2.6 m/s).
* Above SIH's rolling threshold (|u| > 0.05 m/s) SIH's linear bicycle model with cornering
  stiffness C = EMU_RV_CORNER and wheelbase L = EMU_RV_WHL_BASE. With EMU_RV_SIH_LAT = 1 (the
  default) SIH's equations as they are: lateral force m·a_y = C·δ − m·|u|·r − 2·C·v/|u| and yaw
  moment C·L·δ − C·L²·r/|u|. In steady state r = |u|·δ/L (without SIH_KDW): the turn radius is
  L/δ, the linearised Ackermann radius L/tan δ.
* SIH's equations have two faults, kept by default for fidelity: a_y is the bicycle model's
  body-frame lateral acceleration, which already holds the rotating frame's −u·r, yet SIH applies
  m·a_y as a force in its inertial integration, so the centripetal term counts twice (the rover
  slides outwards more); and |u|·δ makes a reversing rover turn the same way as a forward one.
  EMU_RV_SIH_LAT = 0 corrects both: lateral tyre force C·δ − 2·C·v/|u| (the frame rotation
  supplies the rest) and yaw moment C·L·(δ·sgn u − L·r/|u|), so reversing turns the other way as
  a real car does.
* Friction, drag and integration: :mod:`hil.dynamics.rover.planar` (SIH's static, kinetic and
  rolling friction: at rest |F_x| must exceed μ_s·m·g, t > 0.245 with the defaults, to move).
"""

from __future__ import annotations

from collections.abc import Sequence

from hil.dynamics.rover.planar import ROLLING_THRESHOLD_MPS, PlanarRover, RoverConfig, command, lag


class AckermannRover(PlanarRover):
    """PX4 SIH's Ackermann rover (bicycle model); see the module docstring.

    Args:
        config: physical constants (default: SIH's rover and airframe 10045).

    Extra attributes: ``steering_angle_rad`` (+ = right), ``motor_outputs`` (lagged throttle).
    """

    turn_right_commands = ((1.0,), (1.0,))
    """Full throttle, full right steering (for the contract suite)."""

    def _configure(self, config: RoverConfig) -> None:
        self._fmax = config.force_max_n
        self._smax = config.steer_max_rad
        self._srate = config.steer_rate_max_radps
        self._c = config.cornering_n_per_rad
        self._l = config.wheel_base_m
        self._literal = config.sih_lateral

    def _stop_actuators(self) -> None:
        self._thr = 0.0
        self._steer_lag = 0.0
        self._delta = 0.0

    @property
    def steering_angle_rad(self) -> float:
        return self._delta

    @property
    def motor_outputs(self) -> tuple[float, ...]:
        return (self._thr,)

    def _drive(self, motors: Sequence[float], servos: Sequence[float], dt_s: float,
               alpha: float) -> tuple[float, float, float, float, float, float]:
        self._thr = lag(self._thr, command(motors, 0), alpha)
        lagged = lag(self._steer_lag, self._smax * command(servos, 0), alpha)
        self._steer_lag = lagged
        delta = self._delta
        step = lagged - delta
        limit = self._srate * dt_s
        if self._srate > 0.0 and (step > limit or step < -limit):
            step = limit if step > 0.0 else -limit
        delta += step
        self._delta = delta
        fx = self._fmax * self._thr
        u = self._u
        au = u if u >= 0.0 else -u
        if au <= ROLLING_THRESHOLD_MPS:
            return fx, 0.0, 0.0, 0.0, 0.0, 0.0
        c = self._c
        cl = c * self._l
        if self._literal:
            return fx, 0.0, c * delta - self._m * au * self._r, 2.0 * c / au, cl * delta, cl * self._l / au
        return fx, 0.0, c * delta, 2.0 * c / au, (cl * delta if u > 0.0 else -cl * delta), cl * self._l / au
