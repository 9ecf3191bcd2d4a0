"""The x500 as PX4 SITL flies it in Gazebo (gz-sim): rigid body + gz ``MulticopterMotorModel``.

Sources (values copied as numbers, behaviour re-described, no code taken):

* ``PX4/PX4-gazebo-models: models/x500_base/model.sdf``: ``base_link`` mass 2.0 kg, inertia
  (0.02166666666666667, 0.02166666666666667, 0.04000000000000001) kg m²; four ``rotor_n`` links
  (mass 0.016076923076923075 kg, inertia 3.8464910483993325e-07 / 2.6115851691700804e-05 /
  2.649858234714004e-05) on revolute joints about +z at FLU (0.174, −0.174, 0.06),
  (−0.174, 0.174, 0.06), (0.174, 0.174, 0.06), (−0.174, −0.174, 0.06); every link has an empty
  ``<velocity_decay/>`` (no linear or angular damping of the body).
* ``PX4/PX4-gazebo-models: models/x500/model.sdf``: one ``MulticopterMotorModel`` per rotor,
  motorNumber n drives ``rotor_n``; turningDirection ccw, ccw, cw, cw; timeConstantUp 0.0125 s,
  timeConstantDown 0.025 s, maxRotVelocity 1000 rad/s, motorConstant 8.54858e-06 N/(rad/s)²,
  momentConstant 0.016 m, rotorDragCoefficient 8.06428e-05, rollingMomentCoefficient 1e-06,
  rotorVelocitySlowdownSim 10 (a physics-engine detail; the thrust uses the real speed).
* ``PX4/PX4-gazebo-models: worlds/default.sdf``: gravity 9.8 m/s², no wind, 4 ms physics step.
* ``gazebosim/gz-sim: src/systems/multicopter_motor_model/MulticopterMotorModel.cc``: per
  physics step, thrust = motorConstant·ω² along the rotor axis from the rotor speed *before*
  this step's filter update; rotor drag −|ω|·rotorDragCoefficient·v⊥ on the rotor link (v⊥: the
  rotor link's air velocity without its component along the axis); on the body, the yaw
  reaction −turningDirection·momentConstant·thrust about the rotor axis (up) and the rolling
  moment −|ω|·rollingMomentCoefficient·v⊥; then the speed reference (clamped to
  maxRotVelocity) is filtered first-order with timeConstantUp when it rises and
  timeConstantDown otherwise (exact zero-order-hold discretisation).
* ``PX4/PX4-Autopilot: src/modules/simulation/gz_bridge/GZMixingInterfaceESC.cpp`` and
  ``module.yaml`` + ``ROMFS/px4fmu_common/init.d-posix/airframes/4001_gz_x500``: output channel n
  (SIM_GZ_EC_FUNCn, 101 = Motor 1 ...) is gz motorNumber n − 1; its value is PX4's mixer output
  in rad/s: motor command u ∈ [0, 1] → SIM_GZ_EC_MINn + u·(SIM_GZ_EC_MAXn − SIM_GZ_EC_MINn)
  (150 / 1000 in 4001), the disarmed value SIM_GZ_EC_DISn (0) when stopped (disarmed, NaN or a
  negative command); the gz mixer has no arming ramp.

Hover: the command that holds the x500 is 0.728 (ω = 769 rad/s through 150 + 850·u); 4001's
MPC_THR_HOVER 0.60 is about the hover *thrust fraction* m·g / (4·motorConstant·1000²) = 0.59, so
PX4 (and this emulator) flies 4001 on its hover-thrust estimator once in the air.

What gz simulates and this model reproduces: the body is base_link + the four rotor links
(total 2.0643 kg; the rotors add their mass and, by the parallel-axis theorem, inertia; a
spinning rotor's own inertia is averaged about its axis), i.e. the centre of mass is 1.9 mm above
base_link's origin and the rotors 58 mm above it; rotor forces act at the rotor links, so drag
pitches the vehicle. Body frame here is FRD (gz's FLU with y and z negated); rotor order is
gz's motorNumber = PX4's motor order (1 front-right CCW, 2 rear-left CCW, 3 front-left CW,
4 rear-right CW). Not reproduced: the reaction torque of a rotor's spin acceleration and its
gyroscopic moment (rotor spin inertia 2.6e-5 kg m² at a tenth of the speed, the slowdown), the
joint constraint solver, the collision shapes' geometry. The ground is the plane z_ned = 0 under
the centre of mass (no sinking, no bounce) with the skids' contact (:class:`GzGroundContact`):
normal force, Coulomb friction μ = 1 (SDF's default), a righting moment up to the normal force
times the skid's lever before the x500 pivots on a skid, friction torque about yaw — so with the
rotors near hover thrust the skids carry almost nothing and the vehicle tilts and slides as in gz
(PX4 SIH's ground, which :class:`hil.dynamics.multicopter.Multicopter` keeps for 10040, pins a
grounded vehicle level and still). Integration: semi-implicit Euler, like gz's default DART
engine, at the step the runner gives (2.5 ms, not gz's 4 ms).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from fcu.control.mc.control_math import q_from_euler, q_to_euler
from fcu.msg._types import ZERO3, Vec3
from fcu.params import Parameters
from hil.dynamics.base import RigidBodyState
from hil.vehicles.entry import VehicleEntry

GZ_GRAVITY = 9.8
"""m/s², PX4-gazebo-models ``worlds/default.sdf`` <gravity>."""

MOTOR_FUNCTION_1 = 101
"""PX4 output function Motor 1 (``output_functions.yaml``)."""

NUM_ESC_CHANNELS = 8
"""SIM_GZ_EC channels with parameters (PX4 gz_bridge ``module.yaml``)."""

CCW, CW = 1, -1
"""gz ``turningDirection`` values (seen from above)."""


@dataclass(frozen=True, slots=True)
class GzRotor:
    """One rotor. ``position_frd``: m from the centre of mass (body FRD); ``turning``: CCW (+1)
    or CW (−1). The axis is body −z (thrust up), as on every x500 rotor joint."""

    position_frd: Vec3
    turning: int


@dataclass(frozen=True, slots=True)
class GzMotorConstants:
    """gz MulticopterMotorModel SDF values (units as gz: rad/s, s, N/(rad/s)², m)."""

    motor_constant: float = 8.54858e-06
    moment_constant: float = 0.016
    time_constant_up: float = 0.0125
    time_constant_down: float = 0.025
    max_rot_velocity: float = 1000.0
    rotor_drag_coefficient: float = 8.06428e-05
    rolling_moment_coefficient: float = 1e-06


@dataclass(frozen=True, slots=True)
class GzEscMapping:
    """PX4's SIM_GZ_EC output group: per channel (= gz motorNumber) the output function and the
    MIN/MAX/DIS values in rad/s (PX4 4001_gz_x500 values by default)."""

    functions: tuple[int, ...] = (101, 102, 103, 104)
    minimum: tuple[float, ...] = (150.0, 150.0, 150.0, 150.0)
    maximum: tuple[float, ...] = (1000.0, 1000.0, 1000.0, 1000.0)
    disarmed: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)

    def reference(self, channel: int, motors: Sequence[float]) -> float:
        """Rotor speed reference (rad/s) of ``channel`` for normalised motor commands."""
        f = self.functions[channel] - MOTOR_FUNCTION_1 if channel < len(self.functions) else -1
        if not 0 <= f < 12:
            return 0.0
        u = motors[f] if f < len(motors) else math.nan
        if not u >= -1.1920929e-07:
            return self.disarmed[channel]
        u = 1.0 if u > 1.0 else (0.0 if u < 0.0 else u)
        lo = self.minimum[channel]
        return lo + u * (self.maximum[channel] - lo)


@dataclass(frozen=True, slots=True)
class GzGroundContact:
    """How the x500's landing gear meets gz's ground plane (``x500_base/model.sdf``: two skids,
    boxes 0.25 m long at y = ±0.132 m, with ``<friction><ode/>``, i.e. SDF's default μ = 1).

    Attributes:
        friction: Coulomb coefficient μ (static = kinetic, as ODE's default friction pyramid).
        roll_support_m: lateral distance of a skid from the centre (m): the ground's largest
            righting moment about body x is normal force × this.
        pitch_support_m: half the skid length (m), the same about body y.
        yaw_friction_arm_m: mean distance of the skid contact from the centre (m): the largest
            friction torque about z is μ × normal force × this.
    """

    friction: float = 1.0
    roll_support_m: float = 0.132
    pitch_support_m: float = 0.125
    yaw_friction_arm_m: float = 0.15


@dataclass(frozen=True, slots=True)
class _Link:
    mass: float
    inertia_diag: Vec3
    position_flu: Vec3


def composite_body(links: Sequence[_Link]) -> tuple[float, Vec3, Vec3]:
    """(mass kg, centre of mass FLU m from base_link, diagonal inertia kg m² about it) of rigid
    links with diagonal inertia (products of inertia of the offsets are dropped: they cancel for
    a symmetric frame)."""
    m = sum(k.mass for k in links)
    c = tuple(sum(k.mass * k.position_flu[i] for k in links) / m for i in range(3))
    ixx = iyy = izz = 0.0
    for k in links:
        dx, dy, dz = (k.position_flu[i] - c[i] for i in range(3))
        ixx += k.inertia_diag[0] + k.mass * (dy * dy + dz * dz)
        iyy += k.inertia_diag[1] + k.mass * (dx * dx + dz * dz)
        izz += k.inertia_diag[2] + k.mass * (dx * dx + dy * dy)
    return m, c, (ixx, iyy, izz)  # type: ignore[return-value]


_X500_ROTOR_FLU = ((0.174, -0.174, 0.06), (-0.174, 0.174, 0.06), (0.174, 0.174, 0.06), (-0.174, -0.174, 0.06))
_X500_TURNING = (CCW, CCW, CW, CW)
_ROTOR_MASS = 0.016076923076923075
_ROTOR_I = (3.8464910483993325e-07, 2.6115851691700804e-05, 2.649858234714004e-05)
_ROTOR_I_SPIN_AVG = (0.5 * (_ROTOR_I[0] + _ROTOR_I[1]), 0.5 * (_ROTOR_I[0] + _ROTOR_I[1]), _ROTOR_I[2])
X500_MASS_KG, _X500_COM_FLU, X500_INERTIA = composite_body(
    [_Link(2.0, (0.02166666666666667, 0.02166666666666667, 0.04000000000000001), ZERO3)]
    + [_Link(_ROTOR_MASS, _ROTOR_I_SPIN_AVG, p) for p in _X500_ROTOR_FLU])
"""The x500 as gz integrates it: base_link + 4 rotor links (≈2.0643 kg, ≈(0.0239, 0.0239, 0.0441))."""
X500_ROTORS: tuple[GzRotor, ...] = tuple(
    GzRotor((p[0] - _X500_COM_FLU[0], -(p[1] - _X500_COM_FLU[1]), -(p[2] - _X500_COM_FLU[2])), t)
    for p, t in zip(_X500_ROTOR_FLU, _X500_TURNING, strict=True))
"""x500 rotors in gz motorNumber order, FRD from the composite centre of mass."""


@dataclass(frozen=True, slots=True)
class GzMulticopterConfig:
    """Physical constants (defaults: PX4's x500 in gz's default world).

    Attributes:
        rotors: in gz motorNumber order (= SIM_GZ_EC channel order).
        motor: motor-model constants, shared by all rotors.
        esc: PX4's SIM_GZ_EC mapping from motor commands to speed references.
        mass_kg: kg > 0; inertia_diag: kg m² > 0 about body FRD axes.
        gravity: m/s²; wind_ned: m/s (gz's world wind; 0 in PX4's default world).
        ground: the landing gear's contact with the ground plane.
    """

    rotors: tuple[GzRotor, ...] = X500_ROTORS
    motor: GzMotorConstants = GzMotorConstants()
    esc: GzEscMapping = GzEscMapping()
    mass_kg: float = X500_MASS_KG
    inertia_diag: Vec3 = X500_INERTIA
    gravity: float = GZ_GRAVITY
    wind_ned: Vec3 = ZERO3
    ground: GzGroundContact = GzGroundContact()

    def __post_init__(self) -> None:
        if not self.rotors:
            raise ValueError("a multicopter needs at least one rotor")
        if not self.mass_kg > 0.0 or not min(self.inertia_diag) > 0.0:
            raise ValueError(f"mass {self.mass_kg!r} and inertia {self.inertia_diag!r} must be > 0")
        m = self.motor
        if not (m.time_constant_up > 0.0 and m.time_constant_down > 0.0 and m.motor_constant > 0.0):
            raise ValueError("motor time constants and motorConstant must be > 0")

    def hover_thrust(self) -> float:
        """The normalised motor command (same on every channel) that holds the vehicle level in
        still air: ω² = m·g / (n·motorConstant), through channel 0's MIN/MAX."""
        w = math.sqrt(self.mass_kg * self.gravity / (len(self.rotors) * self.motor.motor_constant))
        w = min(w, self.motor.max_rot_velocity)
        lo, hi = self.esc.minimum[0], self.esc.maximum[0]
        return (w - lo) / (hi - lo) if hi != lo else math.inf


class GzMulticopter(RigidBodyState):
    """A :class:`hil.dynamics.base.VehicleModel` of PX4's gz x500 (see the module docstring).

    ``step(motors, dt_s, servos=())``: ``motors[i]`` is PX4's normalised motor command i
    (actuator_motors; NaN, negative or missing = stopped → the channel's disarmed speed);
    servos are ignored. ``apply_params`` takes SIM_GZ_EC_* from a parameter store.
    State attributes are those of the protocol, plus
    ``rotor_speeds_radps`` (per rotor, gz order) and ``motor_outputs`` (the same as
    normalised commands through MIN/MAX, clamped to [0, 1]).
    """

    vehicle_type = "multicopter"

    def __init__(self, config: GzMulticopterConfig | None = None) -> None:
        super().__init__()
        self._w: list[float] = []
        self.set_config(config or GzMulticopterConfig())

    def apply_params(self, params: Parameters) -> None:
        """Take the SIM_GZ_EC_* output mapping of ``params`` (state kept)."""
        self.set_config(GzMulticopterConfig(
            self.config.rotors, self.config.motor, esc_mapping_from_params(params), self.config.mass_kg,
            self.config.inertia_diag, self.config.gravity, self.config.wind_ned, self.config.ground))

    def set_config(self, config: GzMulticopterConfig) -> None:
        """Change the constants, keeping the state (rotor speeds of new rotors start at 0)."""
        self.config = config
        m = config.motor
        e = config.esc
        chans = []
        for j in range(len(config.rotors)):
            f = e.functions[j] - MOTOR_FUNCTION_1 if j < len(e.functions) else -1
            if 0 <= f < 12:
                chans.append((f, e.minimum[j], e.maximum[j] - e.minimum[j], e.disarmed[j]))
            else:
                chans.append((-1, 0.0, 0.0, 0.0))
        km = m.moment_constant
        self._rot = tuple((r.position_frd[0], r.position_frd[1], r.position_frd[2], float(r.turning) * km, *c)
                          for r, c in zip(config.rotors, chans, strict=True))
        """Per rotor: position FRD (m), turning direction × moment constant, then the SIM_GZ_EC
        channel: motor index (−1: none), minimum, span (max − min), disarmed (rad/s)."""
        self._w = (self._w + [0.0] * len(self._rot))[: len(self._rot)]
        self._kt = m.motor_constant
        self._km = m.moment_constant
        self._kd = m.rotor_drag_coefficient
        self._kr = m.rolling_moment_coefficient
        self._wmax = m.max_rot_velocity
        self._esc = config.esc
        self._mass = config.mass_kg
        self._i = config.inertia_diag
        self._g = config.gravity
        self._wind = config.wind_ned
        gc = config.ground
        self._contact = (gc.friction, gc.roll_support_m, gc.pitch_support_m, gc.yaw_friction_arm_m)
        self._alpha_dt = -1.0
        self._a_up = self._a_dn = 1.0
        h = config.hover_thrust()
        self.hover_thrust: float | None = h if h <= 1.0 else None

    @property
    def rotor_speeds_radps(self) -> tuple[float, ...]:
        return tuple(self._w)

    @property
    def motor_outputs(self) -> tuple[float, ...]:
        e = self._esc
        out = []
        for j, w in enumerate(self._w):
            lo, hi = (e.minimum[j], e.maximum[j]) if j < len(e.minimum) else (0.0, self._wmax)
            u = (w - lo) / (hi - lo) if hi != lo else 0.0
            out.append(1.0 if u > 1.0 else (0.0 if u < 0.0 else u))
        return tuple(out)

    def reset(self, position_ned: Vec3 = ZERO3, yaw: float = 0.0) -> None:
        """At rest at ``position_ned`` (z ≥ 0: on the ground at z = 0), level, heading ``yaw``
        rad, rotors stopped. Raises ValueError for non-finite values."""
        self._rest(position_ned, yaw)
        self._w = [0.0] * len(self._rot)

    def set_rotor_speeds(self, speeds_radps: Sequence[float]) -> None:
        """Set the rotor speeds directly (e.g. to start at hover); NaN/negative → 0."""
        n = len(self._rot)
        vals = [min(float(v), self._wmax) if v > 0.0 else 0.0 for v in list(speeds_radps)[:n]]
        self._w = vals + [0.0] * (n - len(vals))

    def step(self, motors: Sequence[float], dt_s: float, servos: Sequence[float] = ()) -> None:
        """Advance by ``dt_s`` s (0 = no-op; negative or NaN raises ValueError)."""
        if not dt_s > 0.0:
            if dt_s == 0.0:
                return
            raise ValueError(f"dt_s must be >= 0, not {dt_s!r}")
        if dt_s != self._alpha_dt:
            m = self.config.motor
            self._alpha_dt = dt_s
            self._a_up = 1.0 - math.exp(-dt_s / m.time_constant_up)
            self._a_dn = 1.0 - math.exp(-dt_s / m.time_constant_down)
        qw, qx, qy, qz = self.q
        vx, vy, vz = self.velocity_ned
        wx, wy, wz = self.rates_frd
        xx, yy, zz = qx * qx, qy * qy, qz * qz
        xy, xz, yz = qx * qy, qx * qz, qy * qz
        qwx, qwy, qwz = qw * qx, qw * qy, qw * qz
        r00, r01, r02 = 1.0 - 2.0 * (yy + zz), 2.0 * (xy - qwz), 2.0 * (xz + qwy)
        r10, r11, r12 = 2.0 * (xy + qwz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - qwx)
        r20, r21, r22 = 2.0 * (xz - qwy), 2.0 * (yz + qwx), 1.0 - 2.0 * (xx + yy)
        ax_, ay_, az_ = vx - self._wind[0], vy - self._wind[1], vz - self._wind[2]
        bvx = r00 * ax_ + r10 * ay_ + r20 * az_
        bvy = r01 * ax_ + r11 * ay_ + r21 * az_

        kt, kd, kr, wmax = self._kt, self._kd, self._kr, self._wmax
        a_up, a_dn = self._a_up, self._a_dn
        w = self._w
        n_cmd = len(motors)
        fx = fy = fz = mx = my = mz = 0.0
        j = 0
        for px, py, pz, turning_km, f, lo, span, dis in self._rot:
            wj = w[j]
            thrust = kt * wj * wj
            # rotor air velocity ⊥ axis (body z): v_body + ω × r, x and y
            ux = bvx + wy * pz - wz * py
            uy = bvy + wz * px - wx * pz
            wkd = -wj * kd
            dx = wkd * ux
            dy = wkd * uy
            wkr = wj * kr
            fx += dx
            fy += dy
            fz -= thrust
            mx += -py * thrust - pz * dy - wkr * ux
            my += pz * dx + px * thrust - wkr * uy
            mz += px * dy - py * dx + turning_km * thrust
            # PX4's SIM_GZ_EC output (GzEscMapping.reference, inlined)
            u = motors[f] if 0 <= f < n_cmd else -1.0
            if not u >= -1.1920929e-07:
                ref = dis if f >= 0 else 0.0
            else:
                ref = lo + (1.0 if u > 1.0 else (0.0 if u < 0.0 else u)) * span
            if ref > wmax:
                ref = wmax
            w[j] = wj + (a_up if ref > wj else a_dn) * (ref - wj)
            j += 1

        m = self._mass
        ax = (r00 * fx + r01 * fy + r02 * fz) / m
        ay = (r10 * fx + r11 * fy + r12 * fz) / m
        az = (r20 * fx + r21 * fy + r22 * fz) / m + self._g
        self.time_s += dt_s
        px, py, pz = self.position_ned
        if pz >= 0.0 and az >= 0.0:
            self._ground_step(ax, ay, az, mx, my, mz, dt_s)
            return

        ixx, iyy, izz = self._i
        wx, wy, wz = (wx + (mx + (iyy - izz) * wy * wz) / ixx * dt_s,
                      wy + (my + (izz - ixx) * wz * wx) / iyy * dt_s,
                      wz + (mz + (ixx - iyy) * wx * wy) / izz * dt_s)
        vx += ax * dt_s
        vy += ay * dt_s
        vz += az * dt_s
        px += vx * dt_s
        py += vy * dt_s
        pz += vz * dt_s
        w2 = wx * wx + wy * wy + wz * wz
        if w2 > 0.0:
            wn = math.sqrt(w2)
            half = 0.5 * wn * dt_s
            s = math.sin(half) / wn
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

    def _ground_step(self, ax: float, ay: float, az: float, mx: float, my: float, mz: float,
                     dt_s: float) -> None:
        """One step standing on the ground (z = 0, pressed into it: ``az`` ≥ 0 m/s² down).

        The ground supplies what the rotors do not: the normal force N = m·az, Coulomb friction
        up to μN against sliding (so a vehicle near hover thrust slides as the x500 does in gz),
        a righting moment up to N × the skid's lever about roll and pitch (beyond it, the
        vehicle pivots on a skid; tilted, the same moment turns it back, and it settles level when
        both skids are down again), and friction torque up to μN × arm about yaw. ``ax``, ``ay``
        (m/s², NED) and ``mx``..``mz`` (Nm, FRD) are the rotors' and drag's share; the
        orientation is integrated as roll/pitch/yaw angles (tilts on the ground are small)."""
        mu, lever_roll, lever_pitch, arm_yaw = self._contact
        n = self._mass * az
        px, py, _ = self.position_ned
        vx, vy, _ = self.velocity_ned
        wx, wy, wz = self.rates_frd
        roll, pitch, yaw = q_to_euler(self.q)

        ux, uy = vx + ax * dt_s, vy + ay * dt_s
        speed = math.hypot(ux, uy)
        slow = mu * n / self._mass * dt_s
        k = (speed - slow) / speed if speed > slow else 0.0
        ux, uy = ux * k, uy * k
        self.accel_ned = ((ux - vx) / dt_s, (uy - vy) / dt_s, 0.0)
        self.velocity_ned = (ux, uy, 0.0)
        self.position_ned = (px + ux * dt_s, py + uy * dt_s, 0.0)

        ixx, iyy, izz = self._i
        roll, wx = _ground_axis(roll, wx, mx, n * lever_roll, ixx, dt_s)
        pitch, wy = _ground_axis(pitch, wy, my, n * lever_pitch, iyy, dt_s)
        yaw_rate = _friction_rate(wz, mz, mu * n * arm_yaw, izz, dt_s)
        yaw += 0.5 * (wz + yaw_rate) * dt_s
        self.rates_frd = (wx, wy, yaw_rate)
        self.q = q_from_euler(roll, pitch, yaw)
        self.on_ground = True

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


def _ground_axis(angle: float, rate: float, moment: float, righting: float, inertia: float,
                 dt_s: float) -> tuple[float, float]:
    """(angle rad, rate rad/s) of one tilt axis after ``dt_s`` on the ground: level and still, a
    ``moment`` (Nm) within the ``righting`` capacity (Nm) is held; otherwise the capacity acts
    against the tilt (or, level, against the moment) and the axis settles at level when it
    swings back through it."""
    if angle == 0.0 and rate == 0.0:
        if abs(moment) <= righting:
            return 0.0, 0.0
        net = moment - math.copysign(righting, moment)
    else:
        net = moment - math.copysign(righting, angle if angle != 0.0 else rate)
    new_rate = rate + net / inertia * dt_s
    new_angle = angle + 0.5 * (rate + new_rate) * dt_s
    if angle != 0.0 and (new_angle == 0.0 or (new_angle > 0.0) != (angle > 0.0)):
        return 0.0, 0.0
    return new_angle, new_rate


def _friction_rate(rate: float, moment: float, friction: float, inertia: float, dt_s: float) -> float:
    """Yaw rate (rad/s) after ``dt_s`` with Coulomb friction torque up to ``friction`` Nm."""
    if rate == 0.0 and abs(moment) <= friction:
        return 0.0
    new_rate = rate + (moment - math.copysign(friction, rate if rate != 0.0 else moment)) / inertia * dt_s
    if rate != 0.0 and (new_rate > 0.0) != (rate > 0.0) and abs(moment) <= friction:
        return 0.0
    return new_rate


def esc_mapping_from_params(params: Parameters) -> GzEscMapping:
    """SIM_GZ_EC_FUNCn/MINn/MAXn/DISn for n = 1..8 (PX4 defaults for undeclared ones: the
    4001_gz_x500 values on channels 1-4, no function on the others)."""
    d = GzEscMapping()
    funcs, mins, maxs, dis = [], [], [], []
    for n in range(1, NUM_ESC_CHANNELS + 1):
        k = n - 1
        funcs.append(int(params[f"SIM_GZ_EC_FUNC{n}"]) if f"SIM_GZ_EC_FUNC{n}" in params
                     else (d.functions[k] if k < 4 else 0))
        mins.append(float(params[f"SIM_GZ_EC_MIN{n}"]) if f"SIM_GZ_EC_MIN{n}" in params
                    else (d.minimum[k] if k < 4 else 0.0))
        maxs.append(float(params[f"SIM_GZ_EC_MAX{n}"]) if f"SIM_GZ_EC_MAX{n}" in params
                    else (d.maximum[k] if k < 4 else 1000.0))
        dis.append(float(params[f"SIM_GZ_EC_DIS{n}"]) if f"SIM_GZ_EC_DIS{n}" in params else 0.0)
    return GzEscMapping(tuple(funcs), tuple(mins), tuple(maxs), tuple(dis))


def gz_config_from_params(params: Parameters) -> GzMulticopterConfig:
    """The x500 with the SIM_GZ_EC output mapping of ``params``."""
    return GzMulticopterConfig(esc=esc_mapping_from_params(params))


def x500_from_params(params: Parameters | None = None) -> GzMulticopter:
    """Factory of the ``x500`` vehicle: a resting x500 at the origin, ESC mapping from
    ``params`` (PX4's 4001_gz_x500 values when None)."""
    return GzMulticopter(gz_config_from_params(params) if params is not None else None)


X500_PARAM_DEFAULTS: dict[str, float | int] = {
    "MAV_TYPE": 2, "SIM_GZ_EN": 1, "CA_AIRFRAME": 0, "CA_ROTOR_COUNT": 4,
    "CA_ROTOR0_PX": 0.13, "CA_ROTOR0_PY": 0.22, "CA_ROTOR0_KM": 0.05,
    "CA_ROTOR1_PX": -0.13, "CA_ROTOR1_PY": -0.20, "CA_ROTOR1_KM": 0.05,
    "CA_ROTOR2_PX": 0.13, "CA_ROTOR2_PY": -0.22, "CA_ROTOR2_KM": -0.05,
    "CA_ROTOR3_PX": -0.13, "CA_ROTOR3_PY": 0.20, "CA_ROTOR3_KM": -0.05,
    **{f"SIM_GZ_EC_FUNC{n}": 100 + n for n in range(1, 5)},
    **{f"SIM_GZ_EC_MIN{n}": 150 for n in range(1, 5)},
    **{f"SIM_GZ_EC_MAX{n}": 1000 for n in range(1, 5)},
    "MPC_THR_HOVER": 0.60,
}
"""What PX4's ``4001_gz_x500`` sets for this model (used when ``--vehicle x500`` runs against
another airframe)."""

X500 = VehicleEntry(
    name="x500",
    vehicle_type="multicopter",
    description="PX4 SITL's Gazebo x500 (airframe 4001): gz motor model, 2.06 kg, rotor drag only",
    factory=x500_from_params,
    param_defaults=X500_PARAM_DEFAULTS,
)
"""Registry entry ``x500`` (entry point group ``fcu_emu.vehicles``)."""
