"""6-DOF multicopter rigid body (PX4 SIH's quadcopter model, geometry from CA_* parameters).

Model, per step of dt seconds with motor commands u_sp,i in [0, 1]:

* Motor lag: each rotor's normalised output u_i follows u_sp,i as a first-order lag with time
  constant SIH_T_TAU (discretised exactly: u += (1 − e^(−dt/τ))·(u_sp − u)).
* Rotor i pushes T_i = SIH_T_MAX·u_i newtons along its unit axis a_i (body FRD) from its
  position p_i; its moment is p_i × (T_i·a_i) − KM_i·T_i·a_i, which is PX4's effectiveness model
  (``ActuatorEffectivenessRotors``): for an upward axis (0, 0, −1) a positive KM (CCW rotor)
  gives a positive (nose-right) yaw torque.
* Forces: rotor thrust rotated to NED, linear drag −SIH_KDV·(v − wind), gravity, an optional
  disturbance force (NED). Moments: rotors, angular damping −SIH_KDW·ω, gyroscopic term
  −ω × Iω, an optional disturbance torque (FRD).
* Integration: semi-implicit Euler (v and ω first, then p and q with the new values); the
  quaternion is advanced by the exact rotation of ω·dt and renormalised.
* Ground: the plane z_ned = 0. While the vehicle is on or below it and the net vertical force
  points down, it rests: z = 0, velocity, rates and acceleration are 0 and the attitude is
  levelled (yaw kept). When thrust exceeds weight it lifts off. Reaching the ground from above
  clamps z to 0 and removes the downward velocity (no sinking, no bounce).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from fcu.msg._types import ZERO3, Quat, Vec3
from fcu.params import Parameters
from hil.dynamics.base import RigidBodyState, lag_alpha
from hil.dynamics.params import PARAMS as SIH_PARAMS

GRAVITY = 9.80665
"""m/s², standard gravity (PX4 CONSTANTS_ONE_G)."""

MAX_ROTORS = 12
"""PX4's CA_ROTOR_COUNT maximum (newest control allocator)."""


@dataclass(frozen=True, slots=True)
class Rotor:
    """One rotor: position_frd m from the centre of mass, axis_frd thrust direction (any
    length; zero = no effect), km yaw moment per newton of thrust (m; + = CCW rotor)."""

    position_frd: Vec3
    axis_frd: Vec3 = (0.0, 0.0, -1.0)
    km: float = 0.05


GENERIC_QUAD_X: tuple[Rotor, ...] = (
    Rotor((0.15, 0.15, 0.0), km=0.05),
    Rotor((-0.15, -0.15, 0.0), km=0.05),
    Rotor((0.15, -0.15, 0.0), km=-0.05),
    Rotor((-0.15, 0.15, 0.0), km=-0.05),
)
"""PX4 airframe 4001 (Generic Quadcopter X) rotor geometry: Motor1 front-right CCW,
Motor2 rear-left CCW, Motor3 front-left CW, Motor4 rear-right CW."""


@dataclass(frozen=True, slots=True)
class MulticopterConfig:
    """Physical constants of a multicopter (defaults: PX4 SIH defaults on a Generic Quad X).

    Attributes:
        rotors: the rotors, in motor order (actuator_motors index).
        mass_kg: kg, > 0.
        inertia: kg m², symmetric 3×3 about body FRD axes, positive definite.
        thrust_max_n: N, thrust of one rotor at full command (SIH_T_MAX).
        motor_tau_s: s, motor time constant (SIH_T_TAU); ≤ 0 = no lag.
        drag_n_per_mps: N/(m/s), linear drag (SIH_KDV).
        damping_nm_per_radps: Nm/(rad/s), angular damping (SIH_KDW).
        wind_ne: m/s, wind velocity (north, east) (SIH_WIND_N/E).
        gravity: m/s².
    """

    rotors: tuple[Rotor, ...] = GENERIC_QUAD_X
    mass_kg: float = 1.0
    inertia: tuple[Vec3, Vec3, Vec3] = ((0.025, 0.0, 0.0), (0.0, 0.025, 0.0), (0.0, 0.0, 0.03))
    thrust_max_n: float = 5.0
    motor_tau_s: float = 0.05
    drag_n_per_mps: float = 1.0
    damping_nm_per_radps: float = 0.025
    wind_ne: tuple[float, float] = (0.0, 0.0)
    gravity: float = GRAVITY

    def __post_init__(self) -> None:
        if not self.rotors:
            raise ValueError("a multicopter needs at least one rotor")
        if not self.mass_kg > 0.0:
            raise ValueError(f"mass must be > 0 kg, not {self.mass_kg!r}")
        if _det3(self.inertia) <= 0.0 or min(self.inertia[i][i] for i in range(3)) <= 0.0:
            raise ValueError(f"inertia {self.inertia!r} is not positive definite")

    def hover_thrust(self) -> float:
        """Normalised command that holds altitude with all rotors equal and vertical."""
        lift = sum(-r.axis_frd[2] / (math.sqrt(sum(a * a for a in r.axis_frd)) or 1.0) for r in self.rotors)
        return self.mass_kg * self.gravity / (self.thrust_max_n * lift) if lift > 0 else math.inf


def _det3(m: Sequence[Sequence[float]]) -> float:
    return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))


def _inv3(m: Sequence[Sequence[float]]) -> tuple[float, ...]:
    d = _det3(m)
    return (
        (m[1][1] * m[2][2] - m[1][2] * m[2][1]) / d, (m[0][2] * m[2][1] - m[0][1] * m[2][2]) / d,
        (m[0][1] * m[1][2] - m[0][2] * m[1][1]) / d,
        (m[1][2] * m[2][0] - m[1][0] * m[2][2]) / d, (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / d,
        (m[0][2] * m[1][0] - m[0][0] * m[1][2]) / d,
        (m[1][0] * m[2][1] - m[1][1] * m[2][0]) / d, (m[0][1] * m[2][0] - m[0][0] * m[2][1]) / d,
        (m[0][0] * m[1][1] - m[0][1] * m[1][0]) / d,
    )


def _compile_rotor_sum(coef: tuple[tuple[float, ...], ...], upright: bool):
    """``f(commands, outputs, alpha) -> (fz, mx, my, mz)`` (upright) or ``(fx, fy, fz, mx, my,
    mz)``: the motor lag and the rotor force/moment sums of :meth:`Multicopter.step`, unrolled
    for these rotor coefficients (floats as exact ``repr`` literals, same operations in the same
    order). ``commands`` must have at least ``len(coef)`` entries; ``outputs`` is updated."""
    n = len(coef)
    names = ("fx", "fy", "fz", "mx", "my", "mz")
    cols = (2, 3, 4, 5) if upright else (0, 1, 2, 3, 4, 5)
    us = ", ".join(f"u{i}" for i in range(n))
    lines = ["def f(cmds, u, alpha):", f"    {us}{',' if n == 1 else ''} = u"]
    for i in range(n):
        lines.append(f"    c = cmds[{i}]")
        lines.append(f"    u{i} += alpha * ((0.0 if not c > 0.0 else (1.0 if c > 1.0 else c)) - u{i})")
    lines.append(f"    u[:] = ({us}{',' if n == 1 else ''})")
    sums = []
    for k in cols:
        terms = " + ".join(f"{coef[i][k]!r} * u{i}" for i in range(n))
        sums.append(f"0.0 + {terms}")
    lines.append("    return (" + ", ".join(sums) + ")")
    scope: dict = {}
    exec("\n".join(lines), scope)  # noqa: S102 - generated from floats only
    f = scope["f"]
    f.names = tuple(names[k] for k in cols)
    return f


def yaw_of(q: Quat) -> float:
    """Heading (rad, −π..π) of body x from north, for a body FRD → NED quaternion."""
    w, x, y, z = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


class Multicopter(RigidBodyState):
    """A multicopter rigid body; see the module docstring for the model.

    Args:
        config: physical constants (default: SIH defaults, Generic Quad X).

    State attributes (tuples, replaced every step) are those of
    :class:`hil.dynamics.base.VehicleModel`, plus ``motor_outputs`` (normalised rotor outputs
    after the motor lag, one per rotor). Servos are ignored (a multicopter has none).
    ``apply_params(params)`` rebuilds the constants from SIH_* / CA_* (see
    :func:`multicopter_config_from_params`); a subclass with its own parameters overrides it.
    """

    vehicle_type = "multicopter"

    def __init__(self, config: MulticopterConfig | None = None) -> None:
        super().__init__()
        self.disturbance_force_ned: Vec3 = ZERO3
        self.disturbance_torque_frd: Vec3 = ZERO3
        self._u: list[float] = []
        self.set_config(config or MulticopterConfig())

    @property
    def motor_outputs(self) -> tuple[float, ...]:
        return tuple(self._u)

    @property
    def num_rotors(self) -> int:
        return len(self._coef)

    @property
    def hover_thrust(self) -> float | None:
        """Normalised command that holds altitude (:meth:`MulticopterConfig.hover_thrust`);
        None when the rotors cannot lift the vehicle (> 1)."""
        h = self._hover
        return h if h <= 1.0 else None

    def apply_params(self, params: Parameters) -> None:
        """Rebuild the constants from SIH_* / CA_* (state kept); ValueError if impossible."""
        self.set_config(multicopter_config_from_params(params))

    def set_config(self, config: MulticopterConfig) -> None:
        """Change the physical constants, keeping the state (motor outputs of removed rotors
        are dropped, new rotors start stopped)."""
        self.config = config
        t = config.thrust_max_n
        coef = []
        for r in config.rotors:
            ax, ay, az = r.axis_frd
            n = math.sqrt(ax * ax + ay * ay + az * az)
            if n < 1e-9:
                coef.append((0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
                continue
            ax, ay, az = ax / n, ay / n, az / n
            px, py, pz = r.position_frd
            coef.append((
                t * ax, t * ay, t * az,
                t * (py * az - pz * ay - r.km * ax),
                t * (pz * ax - px * az - r.km * ay),
                t * (px * ay - py * ax - r.km * az),
            ))
        self._coef = tuple(coef)
        self._upright = all(c[0] == 0.0 and c[1] == 0.0 for c in coef)
        self._coef_up = tuple(c[2:] for c in coef)
        self._rotor_sum = _compile_rotor_sum(self._coef, self._upright)
        self._u = (self._u + [0.0] * len(coef))[: len(coef)]
        self._mass = config.mass_kg
        self._inertia = tuple(v for row in config.inertia for v in row)
        self._inertia_inv = _inv3(config.inertia)
        ii = self._inertia_inv
        self._diagonal = all(self._inertia[k] == 0.0 and ii[k] == 0.0 for k in (1, 2, 3, 5, 6, 7))
        self._inertia_diag = (self._inertia[0], self._inertia[4], self._inertia[8])
        self._inertia_inv_diag = (ii[0], ii[4], ii[8])
        self._kdv = config.drag_n_per_mps
        self._kdw = config.damping_nm_per_radps
        self._wind = config.wind_ne
        self._g = config.gravity
        self._tau = config.motor_tau_s
        self._alpha_dt = -1.0
        self._alpha = 1.0
        self._hover = config.hover_thrust()

    def set_disturbance(self, force_ned: Vec3 = ZERO3, torque_frd: Vec3 = ZERO3) -> None:
        """Apply an external force (N, NED) and torque (Nm, body FRD) until changed."""
        self.disturbance_force_ned = tuple(float(v) for v in force_ned)  # type: ignore[assignment]
        self.disturbance_torque_frd = tuple(float(v) for v in torque_frd)  # type: ignore[assignment]

    def reset(self, position_ned: Vec3 = ZERO3, yaw: float = 0.0) -> None:
        """At rest at ``position_ned`` (m NED; z ≥ 0 means on the ground at z = 0), level,
        heading ``yaw`` rad, motors stopped. Raises ValueError for non-finite values."""
        self._rest(position_ned, yaw)
        self._u = [0.0] * len(self._coef)

    def set_motor_outputs(self, outputs: Sequence[float]) -> None:
        """Set the lagged rotor outputs directly (e.g. to start already spinning at hover);
        values are clamped to [0, 1], missing ones are 0."""
        n = len(self._coef)
        vals = [min(max(float(v), 0.0), 1.0) if v == v else 0.0 for v in list(outputs)[:n]]
        self._u = vals + [0.0] * (n - len(vals))

    def step(self, motors: Sequence[float], dt_s: float, servos: Sequence[float] = ()) -> None:
        """Advance by ``dt_s`` s (0 = no-op; negative or NaN raises ValueError) with motor i
        commanded to ``motors[i]`` (clamped to [0, 1]; NaN, negative or missing = stopped);
        ``servos`` are ignored."""
        if not dt_s > 0.0:
            if dt_s == 0.0:
                return
            raise ValueError(f"dt_s must be >= 0, not {dt_s!r}")
        if dt_s != self._alpha_dt:
            self._alpha_dt = dt_s
            self._alpha = lag_alpha(dt_s, self._tau)
        alpha = self._alpha
        u = self._u
        ncmd = len(motors)
        fx = fy = fz = mx = my = mz = 0.0
        i = 0
        if ncmd >= len(u):
            if self._upright:
                fz, mx, my, mz = self._rotor_sum(motors, u, alpha)
            else:
                fx, fy, fz, mx, my, mz = self._rotor_sum(motors, u, alpha)
        elif self._upright:
            for cfz, cmx, cmy, cmz in self._coef_up:
                c = motors[i] if i < ncmd else 0.0
                if not c > 0.0:
                    c = 0.0
                elif c > 1.0:
                    c = 1.0
                ui = u[i]
                ui += alpha * (c - ui)
                u[i] = ui
                fz += cfz * ui
                mx += cmx * ui
                my += cmy * ui
                mz += cmz * ui
                i += 1
        else:
            for cfx, cfy, cfz, cmx, cmy, cmz in self._coef:
                c = motors[i] if i < ncmd else 0.0
                if not c > 0.0:
                    c = 0.0
                elif c > 1.0:
                    c = 1.0
                ui = u[i]
                ui += alpha * (c - ui)
                u[i] = ui
                fx += cfx * ui
                fy += cfy * ui
                fz += cfz * ui
                mx += cmx * ui
                my += cmy * ui
                mz += cmz * ui
                i += 1

        qw, qx, qy, qz = self.q
        vx, vy, vz = self.velocity_ned
        px, py, pz = self.position_ned
        m = self._mass
        kdv = self._kdv
        dfx, dfy, dfz = self.disturbance_force_ned
        wn, we = self._wind
        xx = qx * qx
        yy = qy * qy
        xz = qx * qz
        qwy = qw * qy
        yz = qy * qz
        qwx = qw * qx
        ax = 2.0 * (xz + qwy) * fz - kdv * (vx - wn) + dfx
        ay = 2.0 * (yz - qwx) * fz - kdv * (vy - we) + dfy
        az = (1.0 - 2.0 * (xx + yy)) * fz - kdv * vz + dfz
        if fx != 0.0 or fy != 0.0:
            zz = qz * qz
            xy = qx * qy
            qwz = qw * qz
            ax += (1.0 - 2.0 * (yy + zz)) * fx + 2.0 * (xy - qwz) * fy
            ay += 2.0 * (xy + qwz) * fx + (1.0 - 2.0 * (xx + zz)) * fy
            az += 2.0 * (xz - qwy) * fx + 2.0 * (yz + qwx) * fy
        ax /= m
        ay /= m
        az = az / m + self._g
        self.time_s += dt_s

        if pz >= 0.0 and az >= 0.0:
            self.position_ned = (px, py, 0.0)
            self.velocity_ned = ZERO3
            self.accel_ned = ZERO3
            self.rates_frd = ZERO3
            if qx != 0.0 or qy != 0.0:
                half_yaw = 0.5 * math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
                self.q = (math.cos(half_yaw), 0.0, 0.0, math.sin(half_yaw))
            self.on_ground = True
            return

        wx, wy, wz = self.rates_frd
        kdw = self._kdw
        dtx, dty, dtz = self.disturbance_torque_frd
        if self._diagonal:  # the off-diagonal products would add exact zeros
            i00, i11, i22 = self._inertia_diag
            hx = i00 * wx
            hy = i11 * wy
            hz = i22 * wz
            tx = mx - kdw * wx - (wy * hz - wz * hy) + dtx
            ty = my - kdw * wy - (wz * hx - wx * hz) + dty
            tz = mz - kdw * wz - (wx * hy - wy * hx) + dtz
            j00, j11, j22 = self._inertia_inv_diag
            wx += j00 * tx * dt_s
            wy += j11 * ty * dt_s
            wz += j22 * tz * dt_s
        else:
            i00, i01, i02, i10, i11, i12, i20, i21, i22 = self._inertia
            hx = i00 * wx + i01 * wy + i02 * wz
            hy = i10 * wx + i11 * wy + i12 * wz
            hz = i20 * wx + i21 * wy + i22 * wz
            tx = mx - kdw * wx - (wy * hz - wz * hy) + dtx
            ty = my - kdw * wy - (wz * hx - wx * hz) + dty
            tz = mz - kdw * wz - (wx * hy - wy * hx) + dtz
            j00, j01, j02, j10, j11, j12, j20, j21, j22 = self._inertia_inv
            wx += (j00 * tx + j01 * ty + j02 * tz) * dt_s
            wy += (j10 * tx + j11 * ty + j12 * tz) * dt_s
            wz += (j20 * tx + j21 * ty + j22 * tz) * dt_s

        vx += ax * dt_s
        vy += ay * dt_s
        vz += az * dt_s
        px += vx * dt_s
        py += vy * dt_s
        pz += vz * dt_s

        w2 = wx * wx + wy * wy + wz * wz
        if w2 > 0.0:
            wn_ = math.sqrt(w2)
            half = 0.5 * wn_ * dt_s
            s = math.sin(half) / wn_
            c = math.cos(half)
            rx, ry, rz = wx * s, wy * s, wz * s
            nw = qw * c - qx * rx - qy * ry - qz * rz
            nx = qw * rx + qx * c + qy * rz - qz * ry
            ny = qw * ry - qx * rz + qy * c + qz * rx
            nz = qw * rz + qx * ry - qy * rx + qz * c
            inv = 1.0 / math.sqrt(nw * nw + nx * nx + ny * ny + nz * nz)
            self.q = (nw * inv, nx * inv, ny * inv, nz * inv)

        if pz >= 0.0:
            pz = 0.0
            if vz > 0.0:
                vz = 0.0
            self.on_ground = True
        else:
            self.on_ground = False
        self.position_ned = (px, py, pz)
        self.velocity_ned = (vx, vy, vz)
        self.accel_ned = (ax, ay, az)
        self.rates_frd = (wx, wy, wz)

    def specific_force_frd(self) -> Vec3:
        """What an ideal accelerometer reads (m/s², body FRD): R(q)ᵀ·(accel_ned − g_ned)."""
        qw, qx, qy, qz = self.q
        ax, ay, az = self.accel_ned
        az -= self._g
        xx, yy, zz = qx * qx, qy * qy, qz * qz
        xy, xz, yz = qx * qy, qx * qz, qy * qz
        wx, wy, wz = qw * qx, qw * qy, qw * qz
        return (
            (1.0 - 2.0 * (yy + zz)) * ax + 2.0 * (xy + wz) * ay + 2.0 * (xz - wy) * az,
            2.0 * (xy - wz) * ax + (1.0 - 2.0 * (xx + zz)) * ay + 2.0 * (yz + wx) * az,
            2.0 * (xz + wy) * ax + 2.0 * (yz - wx) * ay + (1.0 - 2.0 * (xx + yy)) * az,
        )


_SIH_DEFAULTS = {d.name: d.default for d in SIH_PARAMS}


def _get(params: Parameters, name: str, fallback: float) -> float:
    return params[name] if name in params else fallback


def multicopter_config_from_params(params: Parameters) -> MulticopterConfig:
    """The config described by SIH_* (physics) and CA_ROTOR_COUNT / CA_ROTORn_* (geometry).

    A parameter the store does not declare takes its PX4 default (SIH defaults; Generic Quad X
    geometry for rotors 0-3, PX4's CA defaults for the others). Raises ValueError for
    CA_ROTOR_COUNT < 1 or a physically impossible mass/inertia.
    """
    s = {n: _get(params, n, v) for n, v in _SIH_DEFAULTS.items()}
    count = int(_get(params, "CA_ROTOR_COUNT", len(GENERIC_QUAD_X)))
    if not 1 <= count <= MAX_ROTORS:
        raise ValueError(f"CA_ROTOR_COUNT is {count}: the multicopter model needs 1..{MAX_ROTORS} rotors")
    rotors = []
    for i in range(count):
        base = GENERIC_QUAD_X[i] if i < len(GENERIC_QUAD_X) else Rotor(ZERO3)
        p = f"CA_ROTOR{i}_"
        rotors.append(Rotor(
            (_get(params, p + "PX", base.position_frd[0]), _get(params, p + "PY", base.position_frd[1]),
             _get(params, p + "PZ", base.position_frd[2])),
            (_get(params, p + "AX", base.axis_frd[0]), _get(params, p + "AY", base.axis_frd[1]),
             _get(params, p + "AZ", base.axis_frd[2])),
            _get(params, p + "KM", base.km),
        ))
    return MulticopterConfig(
        rotors=tuple(rotors),
        mass_kg=s["SIH_MASS"],
        inertia=((s["SIH_IXX"], s["SIH_IXY"], s["SIH_IXZ"]),
                 (s["SIH_IXY"], s["SIH_IYY"], s["SIH_IYZ"]),
                 (s["SIH_IXZ"], s["SIH_IYZ"], s["SIH_IZZ"])),
        thrust_max_n=s["SIH_T_MAX"],
        motor_tau_s=s["SIH_T_TAU"],
        drag_n_per_mps=s["SIH_KDV"],
        damping_nm_per_radps=s["SIH_KDW"],
        wind_ne=(s["SIH_WIND_N"], s["SIH_WIND_E"]),
    )


def multicopter_from_params(params: Parameters) -> Multicopter:
    """A resting :class:`Multicopter` at the origin built from ``params``
    (see :func:`multicopter_config_from_params`)."""
    return Multicopter(multicopter_config_from_params(params))
