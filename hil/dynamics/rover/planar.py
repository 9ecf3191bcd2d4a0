"""The planar rigid body every rover model shares: ground contact, friction, integration.

State: position (north, east) m on the ground plane z = 0, heading ψ rad, body velocity
(u forward, v right) m/s and yaw rate r rad/s (FRD z, + = nose right). The vehicle stays level
and on the ground whatever it is commanded.

Per step of dt seconds a type's ``_drive`` returns its wheel forces as a body force (fx, fy) N
and a yaw moment mz Nm, each with a linear damping coefficient (kx, ky N/(m/s), kr Nm/(rad/s):
motor back-EMF, tyre slip), which the body integrates as follows:

* Quadratic drag SIH_KDV·|V|·V (V the body velocity; SIH squares each NED component, which
  makes the drag depend on the heading) and angular damping SIH_KDW·r join the linear terms
  (drag linearised at the speed at the start of the step).
* Each axis advances exactly for its linear ODE ẋ = a − k·x with a, k held over the step
  (x → a/k + (x − a/k)·e^(−k·dt)), so stiff tyre terms stay stable at any dt.
* Coulomb friction as PX4 SIH's rover: μ·m·g against the velocity, μ = SIH MU_S (static,
  |V| < 0.01 m/s), MU_K (kinetic, < 0.05 m/s) or MU_R (rolling). Rolling friction is a force in
  the step's ODE (a velocity that would reverse within the step stops at 0 instead); below the
  rolling threshold μ·g·dt is taken off the speed after the step, stopping but never reversing
  it, so at rest a drive force below μ_s·m·g does not move the vehicle (SIH's static rule), and
  without a drive force a vehicle in the kinetic band stops at once (SIH's rule too).
* The velocity is fixed in NED while the body turns (the body components rotate by −Δψ: the
  centripetal coupling), split around the force update: half a step at the old yaw rate before,
  half at the new one after (second order, no bias in a steady turn). The position advances by
  the mean of the old and new NED velocities (SIH's trapezoid). Speeds are clamped to :data:`SPEED_LIMIT_MPS`
  and the yaw rate to SIH's ±6π rad/s.
* ``accel_ned`` is the velocity change over the step divided by dt (z: 0), so the
  accelerometer (``specific_force_frd``) reads the body's horizontal acceleration and −g on z.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from fcu.msg._types import ZERO3, Quat, Vec3
from fcu.params import Parameters
from hil.dynamics.base import finite_pose, lag_alpha, yaw_quat

GRAVITY = 9.80665
"""m/s², standard gravity (PX4 CONSTANTS_ONE_G)."""

STATIC_THRESHOLD_MPS = 0.01
"""Below this speed static friction holds the vehicle (SIH STATIC_THRESHOLD)."""
ROLLING_THRESHOLD_MPS = 0.05
"""Above this speed rolling friction applies and the tyres build lateral force
(SIH ROLLING_THRESHOLD)."""
YAW_RATE_LIMIT_RADPS = 6.0 * math.pi
"""SIH's body-rate clamp."""
SPEED_LIMIT_MPS = 50.0
"""Hard bound on the body speed components (no wheel model reaches it)."""
REST_YAW_RATE_RADPS = 1e-9
"""Without a yaw moment a yaw rate below this stops (ends the damper's exponential tail)."""
SETTLED = 1e-12
"""An actuator lag within this of its command has arrived (ends the lag's exponential tail)."""


@dataclass(frozen=True, slots=True)
class RoverConfig:
    """Physical constants of a rover (unused ones are ignored by a type).

    Attributes:
        mass_kg: kg, > 0 (SIH_MASS).
        izz: kg m², yaw inertia, > 0 (SIH_IZZ).
        drag_kdv: N/(m/s)², quadratic drag (SIH_KDV).
        damping_kdw: Nm/(rad/s), angular damping (SIH_KDW).
        motor_tau_s: s, first-order lag of every actuator (SIH_T_TAU); ≤ 0 = none.
        force_max_n: N, drive force of all wheels together at full command (EMU_RV_F_MAX).
        wheel_speed_max_mps: m/s, a wheel's ground speed at full command without load
            (EMU_RV_V_MAX); 0 = the drive is a pure force (SIH's Ackermann).
        wheel_base_m: m, front to rear axle (EMU_RV_WHL_BASE).
        wheel_track_m: m, left to right wheels (EMU_RV_WHL_TRACK).
        steer_max_rad: rad, steering angle at full servo command (EMU_RV_STR_MAX).
        steer_rate_max_radps: rad/s, steering servo slew rate, 0 = unlimited (EMU_RV_STR_RATE).
        cornering_n_per_rad: N/rad, lateral tyre stiffness per axle (EMU_RV_CORNER).
        mu_static, mu_kinetic, mu_rolling: friction coefficients (EMU_RV_MU_S/K/R).
        sih_lateral: Ackermann lateral model: True = PX4 SIH's equations as they are, False =
            corrected (EMU_RV_SIH_LAT; see :mod:`hil.dynamics.rover.ackermann`).
        gravity: m/s².
    """

    mass_kg: float = 20.0
    izz: float = 2.0833
    drag_kdv: float = 50.0
    damping_kdw: float = 10.0
    motor_tau_s: float = 0.05
    force_max_n: float = 400.0
    wheel_speed_max_mps: float = 0.0
    wheel_base_m: float = 0.321
    wheel_track_m: float = 0.6
    steer_max_rad: float = math.radians(30.0)
    steer_rate_max_radps: float = 10.47
    cornering_n_per_rad: float = 500.0
    mu_static: float = 0.5
    mu_kinetic: float = 0.4
    mu_rolling: float = 0.3
    sih_lateral: bool = True
    gravity: float = GRAVITY

    def __post_init__(self) -> None:
        for name in ("mass_kg", "izz", "wheel_base_m", "wheel_track_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"rover {name} must be > 0, not {value!r}")
        for name in ("drag_kdv", "damping_kdw", "force_max_n", "wheel_speed_max_mps", "steer_max_rad",
                     "steer_rate_max_radps", "cornering_n_per_rad", "mu_static", "mu_kinetic", "mu_rolling"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"rover {name} must be >= 0, not {value!r}")


def rover_config_from_params(params: Parameters) -> RoverConfig:
    """The constants in SIH_MASS, SIH_IZZ, SIH_KDV, SIH_KDW, SIH_T_TAU and EMU_RV_*; a name the
    store does not declare keeps the :class:`RoverConfig` default. ValueError if impossible."""
    d = RoverConfig()

    def get(name: str, fallback: float) -> float:
        return float(params[name]) if name in params else fallback

    return RoverConfig(
        mass_kg=get("SIH_MASS", d.mass_kg), izz=get("SIH_IZZ", d.izz), drag_kdv=get("SIH_KDV", d.drag_kdv),
        damping_kdw=get("SIH_KDW", d.damping_kdw), motor_tau_s=get("SIH_T_TAU", d.motor_tau_s),
        force_max_n=get("EMU_RV_F_MAX", d.force_max_n),
        wheel_speed_max_mps=get("EMU_RV_V_MAX", d.wheel_speed_max_mps),
        wheel_base_m=get("EMU_RV_WHL_BASE", d.wheel_base_m),
        wheel_track_m=get("EMU_RV_WHL_TRACK", d.wheel_track_m),
        steer_max_rad=get("EMU_RV_STR_MAX", d.steer_max_rad),
        steer_rate_max_radps=get("EMU_RV_STR_RATE", d.steer_rate_max_radps),
        cornering_n_per_rad=get("EMU_RV_CORNER", d.cornering_n_per_rad),
        mu_static=get("EMU_RV_MU_S", d.mu_static), mu_kinetic=get("EMU_RV_MU_K", d.mu_kinetic),
        mu_rolling=get("EMU_RV_MU_R", d.mu_rolling),
        sih_lateral=bool(get("EMU_RV_SIH_LAT", d.sih_lateral)),
    )


def lag(state: float, target: float, alpha: float) -> float:
    """One step of the first-order actuator lag (``alpha`` = 1 − e^(−dt/τ)), arriving exactly
    once within :data:`SETTLED`."""
    state += alpha * (target - state)
    d = state - target
    return target if -SETTLED < d < SETTLED else state


def command(values: Sequence[float], i: int) -> float:
    """Entry ``i`` of an actuator command clamped to [-1, 1]; missing or NaN = 0."""
    if i >= len(values):
        return 0.0
    c = values[i]
    if c > 1.0:
        return 1.0
    if c < -1.0:
        return -1.0
    return c if c == c else 0.0


def _relax(x: float, a: float, k: float, dt: float) -> float:
    """x after dt of ẋ = a − k·x (a, k constant; k ≥ 0)."""
    if k > 1e-9:
        target = a / k
        return target + (x - target) * math.exp(-k * dt)
    return x + a * dt


class PlanarRover:
    """Base of the rover models: the state, ``reset``, ``specific_force_frd`` and the body
    integration of the module docstring; a subclass implements ``_drive`` and ``_stop_actuators``.

    Attributes (besides :class:`hil.dynamics.base.VehicleModel`'s): ``yaw`` rad (−π..π),
    ``velocity_body`` (u, v) m/s, ``motor_outputs`` (the lagged motor commands, normalised).
    """

    vehicle_type = "rover"
    hover_thrust = None

    def __init__(self, config: RoverConfig | None = None) -> None:
        self.time_s = 0.0
        self.on_ground = True
        self.set_config(config or RoverConfig())
        self.reset()

    def apply_params(self, params: Parameters) -> None:
        """Rebuild the constants from the parameters (state kept); ValueError if impossible."""
        self.set_config(rover_config_from_params(params))

    def set_config(self, config: RoverConfig) -> None:
        """Change the physical constants, keeping the state."""
        self.config = config
        self._m = config.mass_kg
        self._izz = config.izz
        self._kdv = config.drag_kdv
        self._kdw = config.damping_kdw
        self._g = config.gravity
        self._tau = config.motor_tau_s
        self._alpha_dt = -1.0
        self._alpha = 1.0
        self._mu = (config.mu_static * config.gravity, config.mu_kinetic * config.gravity,
                    config.mu_rolling * config.gravity)
        self._configure(config)

    def _configure(self, config: RoverConfig) -> None:
        """Derive the type's constants from ``config``."""

    def _stop_actuators(self) -> None:
        """Set the lagged actuator states to stopped/centred."""

    def _drive(self, motors: Sequence[float], servos: Sequence[float], dt_s: float,
               alpha: float) -> tuple[float, float, float, float, float, float]:
        """Advance the actuators by one step (``alpha`` = the lag's step fraction) and return
        (fx N, kx N/(m/s), fy N, ky N/(m/s), mz Nm, kr Nm/(rad/s)) in body FRD."""
        raise NotImplementedError

    @property
    def yaw(self) -> float:
        return self._psi

    @property
    def velocity_body(self) -> tuple[float, float]:
        return (self._u, self._v)

    def reset(self, position_ned: Vec3 = ZERO3, yaw: float = 0.0) -> None:
        """At rest at (north, east) of ``position_ned`` on the ground (z = 0 whatever its z),
        level, heading ``yaw`` rad, actuators stopped. ValueError for non-finite values."""
        x, y, _ = finite_pose(position_ned, yaw)
        self._psi = math.atan2(math.sin(yaw), math.cos(yaw))
        self._u = self._v = self._r = 0.0
        self.position_ned: Vec3 = (x, y, 0.0)
        self.velocity_ned: Vec3 = ZERO3
        self.accel_ned: Vec3 = ZERO3
        self.rates_frd: Vec3 = ZERO3
        self.q: Quat = yaw_quat(self._psi)
        self.on_ground = True
        self._stop_actuators()

    def step(self, motors: Sequence[float], dt_s: float, servos: Sequence[float] = ()) -> None:
        """Advance by ``dt_s`` s (0 = no-op; negative or NaN raises ValueError) with the type's
        actuator layout (see :mod:`hil.dynamics.rover`)."""
        if not dt_s > 0.0:
            if dt_s == 0.0:
                return
            raise ValueError(f"dt_s must be >= 0, not {dt_s!r}")
        if dt_s != self._alpha_dt:
            self._alpha_dt = dt_s
            self._alpha = lag_alpha(dt_s, self._tau)
        fx, kx, fy, ky, mz, kr = self._drive(motors, servos, dt_s, self._alpha)
        self.time_s += dt_s
        u0, v0, r = self._u, self._v, self._r
        u, v = u0, v0
        psi = self._psi
        if r != 0.0:
            h = 0.5 * r * dt_s
            c, s = math.cos(h), math.sin(h)
            u, v = u * c + v * s, v * c - u * s
            psi += h
        m = self._m
        speed = math.sqrt(u * u + v * v)
        kd = self._kdv * speed
        mu_s, mu_k, mu_r = self._mu
        rolling = speed >= ROLLING_THRESHOLD_MPS
        if rolling:
            fr = mu_r * m / speed
            fx -= fr * u
            fy -= fr * v
        u1 = _relax(u, fx / m, (kx + kd) / m, dt_s)
        v1 = _relax(v, fy / m, (ky + kd) / m, dt_s)
        r1 = _relax(r, mz / self._izz, (kr + self._kdw) / self._izz, dt_s)
        if r1 > YAW_RATE_LIMIT_RADPS:
            r1 = YAW_RATE_LIMIT_RADPS
        elif r1 < -YAW_RATE_LIMIT_RADPS:
            r1 = -YAW_RATE_LIMIT_RADPS
        elif -REST_YAW_RATE_RADPS < r1 < REST_YAW_RATE_RADPS and mz == 0.0:
            r1 = 0.0
        if rolling:
            if u1 * u + v1 * v < 0.0:
                u1 = v1 = 0.0
        elif speed >= STATIC_THRESHOLD_MPS and fx == 0.0 and fy == 0.0:
            u1 = v1 = 0.0
        else:
            dv = (mu_s if speed < STATIC_THRESHOLD_MPS else mu_k) * dt_s
            s1 = math.sqrt(u1 * u1 + v1 * v1)
            if s1 <= dv:
                u1 = v1 = 0.0
            elif dv > 0.0:
                f = 1.0 - dv / s1
                u1 *= f
                v1 *= f
        u2 = min(max(u1, -SPEED_LIMIT_MPS), SPEED_LIMIT_MPS)
        v2 = min(max(v1, -SPEED_LIMIT_MPS), SPEED_LIMIT_MPS)
        if r1 != 0.0:
            h = 0.5 * r1 * dt_s
            c, s = math.cos(h), math.sin(h)
            u2, v2 = u2 * c + v2 * s, v2 * c - u2 * s
            psi += h
        if r != 0.0 or r1 != 0.0:
            if psi > math.pi or psi < -math.pi:
                psi = math.atan2(math.sin(psi), math.cos(psi))
            self._psi = psi
            half = 0.5 * psi
            self.q = (math.cos(half), 0.0, 0.0, math.sin(half))
        self._u, self._v, self._r = u2, v2, r1
        if u2 == 0.0 and v2 == 0.0 and u0 == 0.0 and v0 == 0.0:
            self.accel_ned = ZERO3
            self.rates_frd = (0.0, 0.0, r1)
            return
        cp, sp = math.cos(self._psi), math.sin(self._psi)
        vn = u2 * cp - v2 * sp
        ve = u2 * sp + v2 * cp
        vn0, ve0, _ = self.velocity_ned
        px, py, _ = self.position_ned
        self.position_ned = (px + 0.5 * (vn0 + vn) * dt_s, py + 0.5 * (ve0 + ve) * dt_s, 0.0)
        self.velocity_ned = (vn, ve, 0.0)
        self.accel_ned = ((vn - vn0) / dt_s, (ve - ve0) / dt_s, 0.0)
        self.rates_frd = (0.0, 0.0, r1)

    def specific_force_frd(self) -> Vec3:
        """What an ideal accelerometer reads (m/s², body FRD): the horizontal acceleration in
        body axes and −g on z."""
        an, ae, _ = self.accel_ned
        cp, sp = math.cos(self._psi), math.sin(self._psi)
        return (an * cp + ae * sp, ae * cp - an * sp, -self._g)
