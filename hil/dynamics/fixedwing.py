"""PX4 SIH's airplane (SIH_VEHICLE_TYPE 1, airframe 10041 ``sihsim_airplane``) as a VehicleModel.

Actuator interface (what the control allocator publishes for airframe 10041: CA_AIRFRAME 1,
CA_ROTOR_COUNT 1, CA_SV_CS_COUNT 3):

========== =============================== ===================================================
slot        PX4 configuration               meaning of a positive command
========== =============================== ===================================================
motors[0]   CA_ROTOR0 (propeller, +x)       throttle u in [0, 1]: the forward thruster (SIH_F_*)
servos[0]   CA_SV_CS0_TYPE 1 (Left Aileron) left aileron trailing edge up, right aileron down
            CA_SV_CS0_TRQ_R −0.5            (SIH links both): rolls LEFT (negative roll)
servos[1]   CA_SV_CS1_TYPE 3 (Elevator)     trailing edge up: pitches nose UP
            CA_SV_CS1_TRQ_P +1
servos[2]   CA_SV_CS2_TYPE 4 (Rudder)       trailing edge right: yaws nose RIGHT
            CA_SV_CS2_TRQ_Y +1
========== =============================== ===================================================

This is PX4's control-surface convention (horizontal surfaces: positive = trailing edge up;
vertical surfaces: positive = trailing edge right), so the signs of the CA_SV_CS*_TRQ_* values
above hold: an allocator using that effectiveness gets a negative servos[0] for a positive
(right) roll demand. Full scale ±1 is ±15° of deflection (SIH's FLAP_MAX). NaN motor = stopped,
NaN servo = centred; values outside the range are clamped.

Model (SIH's fixed-wing branch, ``sih.cpp`` / ``aero.hpp``: the airframe and aerodynamics of PX4
v1.15, the propeller of PX4 main since PR #26720 "feat(sih): add propeller model with advance
ratio" as airframe 10041 configures it since PR #28362), per step of dt s:

* Throttle: first-order lag SIH_T_TAU (exact discretisation) to u. Propeller:
  :class:`ForwardThruster` (SIH's ``Thruster``): with 10041's SIH_F_* the UIUC APC 8x6" fit at
  SIH_F_RPM_MAX 13000, thrust C_T(J)·ρ·n²·D⁴ along body +x through the centre of mass, falling
  with the advance ratio J of the air-relative body-x speed, and the shaft torque
  C_P(J)/(2π)·ρ·n²·D⁵ as a body +x (roll) moment, both at ρ 1.225 as sih.cpp calls them;
  without propeller coefficients SIH's static T = SIH_F_T_MAX·u, Q = SIH_F_Q_MAX·u. SIH_T_MAX
  is not used (as PX4 main: it is the multicopter rotors' constant).
* Aerodynamics: five flat-plate segments (:data:`SIH_AIRPLANE_SEGMENTS`: wing halves, tailplane,
  fin, fuselage), each seeing the body air-relative velocity (wind SIH_WIND_N/E) plus ω × r at
  its aerodynamic centre, turned into the plate's frame by its dihedral; the tailplane and fin
  also see the propeller slipstream √(2T/(ρπR²)). Per plate: angle of attack from the
  zero-lift angle, a low-angle lift/drag/moment model (lift slope from the aspect ratio plus
  vortex lift, flap effectiveness shifting the zero-lift angle) blended near the stall angle
  (flat-plate table against aspect ratio, shifted by the flap) into a flat-plate high-angle
  model, so lift falls beyond the stall. ρ from the ISA at ``origin_alt_amsl_m`` − z.
  Plus linear drag −SIH_KDV·v_air and angular damping −SIH_KDW·ω. Control deflection = command
  × 15°: left wing −aileron, right wing +aileron, tailplane −elevator, fin +rudder (in the
  plates' "more lift" sense), i.e. PX4's positive-deflection convention above.
* Rigid body: Euler's equations with the full SIH_I* inertia (gyroscopic term included), rates
  clamped to ±6π rad/s as SIH; semi-implicit Euler (v and ω first, then p and q), the
  quaternion advanced by the exact rotation of ω·dt.
* Ground (z = 0; SIH only keeps the airplane level and on the plane, so the wheels are this
  model's): while the net vertical force points down the ground carries it: wings level, yaw
  held (rates 0, as SIH), the nose free to pitch up to EMU_FW_GND_PMAX when the aerodynamic
  pitching moment beats the weight's moment about the main wheels (rotation for a runway
  takeoff; the nose settles back otherwise), the wheels rolling along the heading without
  side slip against rolling resistance EMU_FW_WHL_MU·N, held at rest while the force along the
  heading is below EMU_FW_WHL_MUS·N. When lift exceeds weight it leaves the ground; reaching the
  ground clamps z and the sink rate to 0 and levels the wings. PX4's 10041 takes off from the
  runway (RWTO_TKOFF 1); a hand launch is a :meth:`FixedWing.set_state` in the air.

Deliberate differences from SIH's code: SIH's Newton iteration for the stall limits starts on
the far side of the root and lands anywhere (−178° for the undeflected wing, i.e. no stall, and
a different value for every deflection, which makes the ailerons lift asymmetrically); here the
same equation is solved from the near side. SIH's stall table interpolation reads 12 entries of
a 10-entry aspect-ratio table; here the 10 defined pairs are used. Drag uses the air-relative
velocity (SIH v1.15: the ground velocity; newer SIH: air-relative). With propeller coefficients
PX4 rewrites SIH_F_T_MAX / SIH_F_Q_MAX at start with the model's static values; here the
parameters stay as set (:attr:`ForwardThruster.static_thrust_max_n` gives the value).

Performance of these constants (ρ at 488 m), wings level with the propeller torque held by the
ailerons (≈ 0.08 aileron): level flight needs ≈ 0.35 throttle at 10 m/s, 0.45 at 12 m/s and 0.64 at
PX4's FW_AIRSPD_TRIM of 15 m/s (6.7 N of the 11.3 N available there); full throttle holds level at
≈ 19.7 m/s (PR #28362's figure). Most added thrust returns as slipstream drag on tail and fin.
Static thrust 12.8 N (4.4 × the weight): the airplane lifts off near 8.5 m/s with neutral
elevator, and with up elevator rotates early and climbs on its thrust.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

from fcu.msg._types import IDENTITY_Q, ZERO3, Quat, Vec3
from fcu.params import Parameters, param_float
from fcu.params.registry import fcu_definitions
from hil.dynamics.base import RigidBodyState, lag_alpha
from hil.dynamics.params import PARAMS as SIH_PARAMS
from hil.vehicles.entry import VehicleEntry

GRAVITY = 9.80665
"""m/s², standard gravity (PX4 CONSTANTS_ONE_G)."""

FLAP_MAX_RAD = math.pi / 12.0
"""Deflection of a control surface at a normalised command of ±1 (SIH's FLAP_MAX, 15°)."""

SIH_SPAN_M = 0.86
SIH_MAC_M = 0.21
SIH_PROP_RADIUS_M = 0.1
"""SIH's airplane: wing span, wing mean aerodynamic chord, propeller radius (sih.hpp)."""

ISA_P0_PA = 101325.0
ISA_T0_K = 288.15
ISA_LAPSE_K_PER_M = 0.0065
ISA_EXPONENT = 5.2561
AIR_GAS_CONSTANT = 287.04
"""The ISA model of SIH's AeroSeg (Pa, K, K/m, -, J/(kg K))."""

RATE_LIMIT_RADPS = 6.0 * math.pi
"""SIH clamps each body rate to ±6π rad/s."""


def isa_density(alt_amsl_m: float) -> float:
    """Air density, kg/m³, of SIH's ISA troposphere at ``alt_amsl_m`` (clamped to −1 km..20 km)."""
    alt_amsl_m = -1000.0 if not alt_amsl_m > -1000.0 else min(alt_amsl_m, 20000.0)
    p = ISA_P0_PA * (1.0 - ISA_LAPSE_K_PER_M * alt_amsl_m / ISA_T0_K) ** ISA_EXPONENT
    return p / (AIR_GAS_CONSTANT * (ISA_T0_K - ISA_LAPSE_K_PER_M * alt_amsl_m))


_STALL_AR = (0.1666, 0.333, 0.4, 0.5, 1.0, 1.25, 2.0, 3.0, 4.0, 6.0)
_STALL_DEG = (49.0, 54.0, 56.0, 48.0, 40.0, 29.0, 27.0, 25.0, 24.0, 22.0)
"""Flat-plate stall angle against aspect ratio (Khan & Nahon, table 3.1, as SIH's AeroSeg)."""

_KV = math.pi
_CD0 = 0.04
_CD90 = 1.98
_ALPHA_BLEND = math.pi / 18.0
_ETA = (0.0535, -0.2688, 0.5817)
_MAX_FLAP_RAD = math.radians(70.0)
_TABLE_HALF = 120


def stall_angle_rad(aspect_ratio: float) -> float:
    """Flat-plate stall angle of attack (rad) for ``aspect_ratio``, interpolated in the table
    (clamped at its ends)."""
    if aspect_ratio <= _STALL_AR[0]:
        return math.radians(_STALL_DEG[0])
    for k in range(1, len(_STALL_AR)):
        if aspect_ratio <= _STALL_AR[k]:
            a0, a1 = _STALL_AR[k - 1], _STALL_AR[k]
            d0, d1 = _STALL_DEG[k - 1], _STALL_DEG[k]
            return math.radians(d0 + (d1 - d0) * (aspect_ratio - a0) / (a1 - a0))
    return math.radians(_STALL_DEG[-1])


def _zero_lift_shift(kp: float, kv: float, dcl: float, start: float) -> float:
    """Angle a with −CLflat(a) = dcl (three Newton steps from ``start``), CLflat the lift
    curve kp·sin·cos² + kv·|sin|·sin·cos."""
    a = start
    for _ in range(3):
        s = math.sin(a)
        c = math.cos(a)
        sa = abs(s)
        f = -kp * s * c * c - kv * sa * s * c - dcl
        sign = (s > 0.0) - (s < 0.0)
        df = (kv * sa * s * s - kv * sa * c * c - kp * c * c * c + 2.0 * kp * c * s * s
              - kv * sign * c * c * s)
        if df == 0.0:
            break
        a -= f / df
    return a


@dataclass(frozen=True, slots=True)
class AeroSegment:
    """One lifting plate of SIH's segment model (a wing half, the tailplane, the fin, the
    fuselage), after Khan & Nahon's flat-plate model as PX4's ``AeroSeg``.

    Attributes:
        span_m, chord_m: segment span and mean aerodynamic chord, m.
        zero_lift_alpha_deg: zero-lift angle of attack, deg (negative = set at an incidence).
        position_frd: aerodynamic centre relative to the centre of mass, m, body FRD.
        dihedral_deg: rotation of the plate about body x, deg (−90 = a fin).
        aspect_ratio: of the whole surface; ≤ 0 = span/chord.
        flap_chord_m: control-surface chord, m (0 = none; ≥ the chord = all-moving).
        prop_radius_m: > 0 if the segment sits in the propeller's slipstream.
        cl_alpha: 2-D lift-curve slope, 1/rad.
    """

    span_m: float
    chord_m: float
    zero_lift_alpha_deg: float
    position_frd: Vec3
    dihedral_deg: float = 0.0
    aspect_ratio: float = -1.0
    flap_chord_m: float = 0.0
    prop_radius_m: float = -1.0
    cl_alpha: float = 2.0 * math.pi


_TABLES: dict[AeroSegment, tuple[tuple[float, float, float, float, float], ...]] = {}
"""Flap-term tables by segment (pure functions of the segment's constants), shared by models."""


class _Plate:
    """An :class:`AeroSegment`'s constants and its deflection-dependent terms (recomputed only
    when the deflection changes); :meth:`loads` is the per-step evaluation."""

    __slots__ = ("px", "py", "pz", "c", "s", "area", "mac", "alpha0", "kp", "kn", "cf",
                 "full_flap", "alpha_max", "alpha_min", "tau_f", "wash_k", "_def", "_terms", "_table")

    def __init__(self, seg: AeroSegment) -> None:
        self.px, self.py, self.pz = seg.position_frd
        phi = math.radians(seg.dihedral_deg)
        self.c = math.cos(phi)
        self.s = math.sin(phi)
        self.area = seg.span_m * seg.chord_m
        self.mac = seg.chord_m
        self.alpha0 = math.radians(seg.zero_lift_alpha_deg)
        ar = seg.aspect_ratio if seg.aspect_ratio > 0.0 else seg.span_m / seg.chord_m
        self.kp = seg.cl_alpha / (1.0 + 2.0 * (ar + 4.0) / (ar * (ar + 2.0)))
        self.kn = 0.41 * (1.0 - math.exp(-17.0 / ar))
        stall = stall_angle_rad(ar)
        self.alpha_max = stall
        self.alpha_min = -stall
        self.cf = min(max(seg.flap_chord_m, 0.0), seg.chord_m)
        self.full_flap = self.cf / self.mac >= 0.999
        theta_f = math.acos(min(max(2.0 * self.cf / self.mac - 1.0, -1.0), 1.0))
        self.tau_f = 1.0 - (theta_f - math.sin(theta_f)) / math.pi
        r = seg.prop_radius_m
        self.wash_k = 2.0 / (math.pi * r * r) if r > 1e-4 else 0.0
        self._def = math.nan
        self._terms = (0.0, 0.0, 0.0, 0.0, 0.0)
        table = _TABLES.get(seg)
        if table is None:
            step = FLAP_MAX_RAD / _TABLE_HALF
            table = _TABLES[seg] = tuple(self._deflection_terms(k * step)
                                         for k in range(-_TABLE_HALF, _TABLE_HALF + 1))
        self._table = table

    def _interpolated_terms(self, d: float) -> tuple[float, float, float, float, float]:
        """:meth:`_deflection_terms` interpolated linearly in a table over ±FLAP_MAX (steps of
        FLAP_MAX/120, built with the plate; exact outside the table): the Newton solves cost
        ~20 µs, a new deflection arrives every step."""
        table = self._table
        x = d / FLAP_MAX_RAD * _TABLE_HALF + _TABLE_HALF
        if not 0.0 <= x <= 2 * _TABLE_HALF:
            return self._deflection_terms(d)
        k = min(int(x), 2 * _TABLE_HALF - 1)
        f = x - k
        a, b = table[k], table[k + 1]
        return (a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2]),
                a[3] + f * (b[3] - a[3]), a[4] + f * (b[4] - a[4]))

    def _flat_cl(self, a: float) -> float:
        s = math.sin(a)
        return self.kp * s * math.cos(a) ** 2 + _KV * abs(s) * s * math.cos(a)

    def _deflection_terms(self, d: float) -> tuple[float, float, float, float, float]:
        """(zero-lift shift, stall α_eff max, stall α_eff min, high-α angle offset, CD90)."""
        if self.full_flap:
            shift, amax, amin = -d, self.alpha_max, self.alpha_min
        else:
            da = min(abs(d), _MAX_FLAP_RAD)
            eta = da * da * _ETA[0] + da * _ETA[1] + _ETA[2]
            dcl = self.kp * self.tau_f * eta * d
            dcl_max = (1.0 - self.cf / self.mac) * dcl
            shift = _zero_lift_shift(self.kp, _KV, dcl, self.alpha0)
            a_hi = self.alpha_max - self.alpha0
            a_lo = self.alpha_min - self.alpha0
            amax = shift - _zero_lift_shift(self.kp, _KV, self._flat_cl(a_hi) + dcl_max, -a_hi)
            amin = shift - _zero_lift_shift(self.kp, _KV, self._flat_cl(a_lo) + dcl_max, -a_lo)
        cf, rest = self.cf, self.mac - self.cf
        mac_eff = math.sqrt(rest * rest + cf * cf + 2.0 * rest * cf * math.cos(d))
        offset = math.asin(min(max(cf / mac_eff * math.sin(d), -1.0), 1.0)) if mac_eff > 0.0 else 0.0
        return shift, amax, amin, offset, _CD90 + 0.21 * d - 0.0426 * d * d

    def loads(self, ux: float, uy: float, uz: float, wx: float, wy: float, wz: float, rho: float,
              deflection: float, thrust_n: float) -> tuple[float, float, float, float, float, float]:
        """Force (N) and moment about the centre of mass (Nm), body FRD, for the body
        air-relative velocity u (m/s), rates w (rad/s), density rho (kg/m³), control
        deflection (rad, positive = more lift) and propeller thrust (N, for the slipstream)."""
        px, py, pz = self.px, self.py, self.pz
        bx = ux + wy * pz - wz * py
        by = uy + wz * px - wx * pz
        bz = uz + wx * py - wy * px
        c, s = self.c, self.s
        sx = bx
        sz = c * bz - s * by
        if self.wash_k > 0.0 and thrust_n > 0.0:
            sx += math.sqrt(self.wash_k * thrust_n / rho)
        vxz2 = sx * sx + sz * sz
        if vxz2 < 0.01:
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        alpha = math.atan2(sz, sx) - self.alpha0
        if alpha > math.pi:
            alpha -= 2.0 * math.pi
        elif alpha < -math.pi:
            alpha += 2.0 * math.pi
        if deflection != self._def:
            self._def = deflection
            self._terms = self._interpolated_terms(deflection)
        shift, amax, amin, offset, cd90 = self._terms
        a = alpha - shift if not self.full_flap else alpha + deflection

        ah = a + offset
        sh = math.sin(ah)
        ch = math.cos(ah)
        cn = cd90 * sh * (1.0 / (0.56 + 0.44 * abs(sh)) - self.kn)
        ct = 0.5 * _CD0 * ch
        cl_hi = cn * ch - ct * sh
        cd_hi = cn * sh + ct * ch
        cm_hi = -cn * (0.25 - 0.175 * (1.0 - 2.0 / math.pi * abs(ah)))

        sa = math.sin(a)
        ca = math.cos(a)
        cl_lo = self.kp * sa * ca * ca + _KV * abs(sa) * sa * ca
        cd_lo = _CD0 + abs(cl_hi * math.tan(a))
        cm_lo = -0.17 * _KV * abs(sa) * sa
        if a > 0.0:
            f = 0.5 * (1.0 - math.tanh(4.0 * (a - amax) / _ALPHA_BLEND))
        else:
            f = 0.5 * (1.0 - math.tanh(-4.0 * (a - amin) / _ALPHA_BLEND))
        g = 1.0 - f
        cl = cl_lo * f + cl_hi * g
        cd = cd_lo * f + cd_hi * g
        cm = cm_lo * f + cm_hi * g

        qs = 0.5 * rho * vxz2 * self.area
        sal = math.sin(alpha)
        cal = math.cos(alpha)
        fsx = qs * (cl * sal - cd * cal)
        fsz = qs * (-cl * cal - cd * sal)
        fx = fsx
        fy = -s * fsz
        fz = c * fsz
        m = qs * self.mac * cm
        return (fx, fy, fz,
                py * fz - pz * fy,
                c * m + pz * fx - px * fz,
                s * m + px * fy - py * fx)


SIH_AIRPLANE_SEGMENTS: tuple[AeroSegment, ...] = (
    AeroSegment(SIH_SPAN_M / 2.0, SIH_MAC_M, -4.0, (0.0, -SIH_SPAN_M / 4.0, 0.0), 3.0,
                SIH_SPAN_M / SIH_MAC_M, SIH_MAC_M / 3.0),
    AeroSegment(SIH_SPAN_M / 2.0, SIH_MAC_M, -4.0, (0.0, SIH_SPAN_M / 4.0, 0.0), -3.0,
                SIH_SPAN_M / SIH_MAC_M, SIH_MAC_M / 3.0),
    AeroSegment(0.3, 0.1, 0.0, (-0.4, 0.0, 0.0), 0.0, -1.0, 0.05, SIH_PROP_RADIUS_M),
    AeroSegment(0.25, 0.18, 0.0, (-0.45, 0.0, -0.1), -90.0, -1.0, 0.12, SIH_PROP_RADIUS_M),
    AeroSegment(0.2, 0.8, 0.0, (0.0, 0.0, 0.0), -90.0),
)
"""SIH's airplane (sih.hpp): left wing, right wing (4° incidence, 3° dihedral, ailerons of a
third of the chord), tailplane with elevator and fin with rudder (both in the slipstream of a
0.1 m propeller), fuselage (a vertical plate at the centre of mass)."""


INCH_M = 0.0254
"""m per inch (SIH_F_DIA_INCH is in inches)."""

THRUSTER_RHO_KG_M3 = 1.225
"""Air density SIH's forward thruster is evaluated at (sih.cpp passes none, so the Thruster's
sea-level default applies at any altitude; the slipstream on the tail uses the local density)."""


@dataclass(frozen=True, slots=True)
class ForwardThruster:
    """SIH's forward thruster (class ``Thruster`` of ``aero.hpp``, PX4 main since PR #26720
    "feat(sih): add propeller model with advance ratio"; the airplane flies it since PR #28362).

    With SIH_F_CT0 > 0 and SIH_F_CP0 > 0 (``dynamic``) it is the propeller model of the UIUC
    propeller database: rotational speed n = SIH_F_RPM_MAX·√u / 60 rev/s (u the lagged throttle
    in [0, 1], so the static thrust is proportional to u), diameter D = SIH_F_DIA_INCH·0.0254 m,
    advance ratio J = v_x / (n·D) with v_x the air-relative body-x speed (m/s), thrust
    T = max(CT0 + CT1·J + CT2·J², 0)·ρ·n²·D⁴ (no windmilling) and shaft torque
    Q = max(CP0 + CP1·J + CP2·J², 0)/(2π)·ρ·n²·D⁵, ρ = :data:`THRUSTER_RHO_KG_M3`; n ≤ 1e-4 rev/s
    gives nothing. Otherwise it is SIH's static model T = SIH_F_T_MAX·u, Q = SIH_F_Q_MAX·u.
    SIH applies T along body +x through the centre of mass and Q as a body +x (roll) moment.

    Attributes:
        thrust_max_n: N, SIH_F_T_MAX (static model only; PX4 overwrites the parameter with
            :attr:`static_thrust_max_n` of the dynamic model at start).
        torque_max_nm: Nm, SIH_F_Q_MAX (static model only, likewise overwritten).
        ct: (SIH_F_CT0, SIH_F_CT1, SIH_F_CT2), thrust coefficient polynomial in J.
        cp: (SIH_F_CP0, SIH_F_CP1, SIH_F_CP2), power coefficient polynomial in J.
        diameter_inch: SIH_F_DIA_INCH.
        rpm_max: rev/min at full throttle, SIH_F_RPM_MAX.
    """

    thrust_max_n: float = 2.0
    torque_max_nm: float = 0.0165
    ct: tuple[float, float, float] = (0.0, 0.0, 0.0)
    cp: tuple[float, float, float] = (0.0, 0.0, 0.0)
    diameter_inch: float = 0.1
    rpm_max: float = 6000.0

    @property
    def dynamic(self) -> bool:
        """True when the advance-ratio model runs (SIH_F_CT0 > 0 and SIH_F_CP0 > 0, as sih.cpp)."""
        return self.ct[0] > 0.0 and self.cp[0] > 0.0

    @property
    def diameter_m(self) -> float:
        return self.diameter_inch * INCH_M

    def thrust_torque(self, u: float, vx_mps: float = 0.0) -> tuple[float, float]:
        """(thrust N, torque Nm) at throttle ``u`` in [0, 1] and air-relative body-x speed
        ``vx_mps`` (m/s)."""
        if not self.dynamic:
            return self.thrust_max_n * u, self.torque_max_nm * u
        n = self.rpm_max * math.sqrt(u) / 60.0 if u > 0.0 else 0.0
        if n <= 1e-4:
            return 0.0, 0.0
        d = self.diameter_inch * INCH_M
        j = vx_mps / (n * d)
        c0, c1, c2 = self.ct
        ct = c0 + (c1 + c2 * j) * j
        p0, p1, p2 = self.cp
        cp = p0 + (p1 + p2 * j) * j
        k = THRUSTER_RHO_KG_M3 * n * n * d * d * d * d
        return (ct if ct > 0.0 else 0.0) * k, (cp if cp > 0.0 else 0.0) / (2.0 * math.pi) * k * d

    @property
    def static_thrust_max_n(self) -> float:
        """N, thrust at full throttle standing still (what PX4 writes to SIH_F_T_MAX)."""
        return self.thrust_torque(1.0)[0]

    @property
    def static_torque_max_nm(self) -> float:
        """Nm, torque at full throttle standing still (what PX4 writes to SIH_F_Q_MAX)."""
        return self.thrust_torque(1.0)[1]


AIRFRAME_10041_THRUSTER = ForwardThruster(
    ct=(0.131, 0.004, -0.146), cp=(0.0777, 0.0498, -0.11), diameter_inch=8.0, rpm_max=13000.0)
"""PX4 main's airframe 10041 propeller (PR #28362): the UIUC APC 8x6" fit of 10043 at
13000 rpm: 12.8 N and 0.25 Nm static, 11.3 N at 15 m/s."""


@dataclass(frozen=True, slots=True)
class FixedWingConfig:
    """Physical constants of the airplane (defaults: PX4 airframe 10041's SIH values).

    Attributes:
        segments: the aerodynamic plates, in the order left wing, right wing, tailplane, fin,
            then any others (no control surface); the first four take the aileron, aileron,
            elevator and rudder deflections.
        mass_kg: kg (SIH_MASS), > 0.
        inertia: kg m², symmetric 3×3 about body FRD (SIH_I*), positive definite.
        thruster: the propeller (SIH's forward thruster, SIH_F_*), along body +x.
        motor_tau_s: s, throttle first-order lag (SIH_T_TAU); ≤ 0 = none.
        drag_n_per_mps: N/(m/s), linear drag on the air-relative velocity (SIH_KDV).
        damping_nm_per_radps: Nm/(rad/s), angular damping (SIH_KDW).
        wind_ne: m/s, wind (north, east) (SIH_WIND_N/E).
        origin_alt_amsl_m: m, altitude of z = 0 for the air density (PX4 SITL's home, 488 m).
        rolling_friction: wheel rolling-resistance coefficient on the ground (−).
        static_friction: coefficient the horizontal force must exceed to start rolling (−).
        ground_pitch_max_deg: deg, highest nose-up attitude on the ground (tail on the runway).
        gear_arm_m: m, main wheels behind the centre of mass: on the ground the weight pushes
            the nose down with N·gear_arm until the tail's lift rotates it.
        gravity: m/s².
    """

    segments: tuple[AeroSegment, ...] = SIH_AIRPLANE_SEGMENTS
    mass_kg: float = 0.3
    inertia: tuple[Vec3, Vec3, Vec3] = ((0.00402, 0.0, 0.00046), (0.0, 0.0144, 0.0), (0.00046, 0.0, 0.0177))
    thruster: ForwardThruster = AIRFRAME_10041_THRUSTER
    motor_tau_s: float = 0.05
    drag_n_per_mps: float = 0.2
    damping_nm_per_radps: float = 0.025
    wind_ne: tuple[float, float] = (0.0, 0.0)
    origin_alt_amsl_m: float = 488.0
    rolling_friction: float = 0.04
    static_friction: float = 0.08
    ground_pitch_max_deg: float = 15.0
    gear_arm_m: float = 0.03
    gravity: float = GRAVITY

    def __post_init__(self) -> None:
        if not self.mass_kg > 0.0:
            raise ValueError(f"mass must be > 0 kg, not {self.mass_kg!r}")
        m = self.inertia
        det = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
               - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
               + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))
        if not det > 0.0 or min(m[i][i] for i in range(3)) <= 0.0:
            raise ValueError(f"inertia {self.inertia!r} is not positive definite")
        if len(self.segments) < 4:
            raise ValueError("the airplane needs at least its two wing halves, tailplane and fin")


def _inv3(m: tuple[Vec3, Vec3, Vec3]) -> tuple[float, ...]:
    (a, b, c), (d, e, f), (g, h, i) = m
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    return ((e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det,
            (f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det,
            (d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det)


def _servo(servos: Sequence[float], i: int) -> float:
    if i >= len(servos):
        return 0.0
    v = servos[i]
    if v > 1.0:
        return 1.0
    if v < -1.0:
        return -1.0
    return v if v == v else 0.0


class FixedWing(RigidBodyState):
    """PX4 SIH's airplane; see the module docstring for the model and the actuator layout.

    Args:
        config: physical constants (default: airframe 10041's SIH values).

    State attributes are those of :class:`hil.dynamics.base.VehicleModel` (tuples, replaced
    every step), plus ``motor_outputs`` (the lagged throttle), ``angles_of_attack_rad`` (of
    the segments at the last step, for tests and plots), ``thrust_n`` (the propeller's thrust at
    the last evaluation, N) and ``air_density`` (kg/m³).
    """

    vehicle_type = "fixedwing"
    hover_thrust = None

    def __init__(self, config: FixedWingConfig | None = None) -> None:
        super().__init__()
        self._u = 0.0
        self.thrust_n = 0.0
        self.air_density = isa_density(488.0)
        self.set_config(config or FixedWingConfig())

    @property
    def motor_outputs(self) -> tuple[float, ...]:
        return (self._u,)

    def apply_params(self, params: Parameters) -> None:
        """Rebuild the constants from SIH_* (state kept); ValueError if impossible."""
        self.set_config(fixedwing_config_from_params(params, self.config))

    def set_config(self, config: FixedWingConfig) -> None:
        """Change the physical constants, keeping the state."""
        old = getattr(self, "config", None)
        self.config = config
        if old is None or old.segments != config.segments:
            self._plates = tuple(_Plate(s) for s in config.segments)
        self._mass = config.mass_kg
        self._inertia = tuple(v for row in config.inertia for v in row)
        self._inertia_inv = _inv3(config.inertia)
        self._alpha_dt = -1.0
        self._alpha = 1.0
        self._pitch_max = math.radians(config.ground_pitch_max_deg)
        self.air_density = isa_density(config.origin_alt_amsl_m - self.position_ned[2])

    def set_origin_altitude(self, alt_amsl_m: float) -> None:
        """Altitude AMSL (m) of z = 0, for the air density (the run's home altitude)."""
        if not math.isfinite(alt_amsl_m):
            raise ValueError(f"origin altitude {alt_amsl_m!r} is not finite")
        self.set_config(replace(self.config, origin_alt_amsl_m=float(alt_amsl_m)))

    def reset(self, position_ned: Vec3 = ZERO3, yaw: float = 0.0) -> None:
        """At rest at ``position_ned`` (m NED; z ≥ 0 means on the ground at z = 0), level,
        heading ``yaw`` rad, throttle stopped. Raises ValueError for non-finite values."""
        self._rest(position_ned, yaw)
        self._u = 0.0
        for p in self._plates:
            p._def = math.nan

    def set_state(self, position_ned: Vec3, velocity_ned: Vec3, q: Quat = IDENTITY_Q,
                  rates_frd: Vec3 = ZERO3, throttle: float = 0.0) -> None:
        """Put the airplane in a given flight state (e.g. trimmed cruise for a test); z < 0
        is in the air. Values as the state attributes; ValueError for non-finite ones."""
        vals = (*position_ned, *velocity_ned, *q, *rates_frd, throttle)
        if not all(math.isfinite(float(v)) for v in vals):
            raise ValueError("set_state with non-finite values")
        n = math.sqrt(sum(c * c for c in q))
        self.position_ned = tuple(float(v) for v in position_ned)  # type: ignore[assignment]
        self.velocity_ned = tuple(float(v) for v in velocity_ned)  # type: ignore[assignment]
        self.q = tuple(float(c) / n for c in q)  # type: ignore[assignment]
        self.rates_frd = tuple(float(v) for v in rates_frd)  # type: ignore[assignment]
        self.accel_ned = ZERO3
        self.on_ground = self.position_ned[2] >= 0.0
        self._u = min(max(float(throttle), 0.0), 1.0)

    def loads_frd(self, servos: Sequence[float] = ()) -> tuple[float, ...]:
        """(Fx, Fy, Fz, Mx, My, Mz): aerodynamic + thrust force (N) and moment (Nm) in body
        FRD at the current state with the current (lagged) throttle, without gravity."""
        return self._loads(_servo(servos, 0), _servo(servos, 1), _servo(servos, 2))

    def _loads(self, ail: float, elev: float, rud: float) -> tuple[float, ...]:
        cfg = self.config
        qw, qx, qy, qz = self.q
        wn, we = cfg.wind_ne
        vx = self.velocity_ned[0] - wn
        vy = self.velocity_ned[1] - we
        vz = self.velocity_ned[2]
        xx, yy, zz = qx * qx, qy * qy, qz * qz
        xy, xz, yz = qx * qy, qx * qz, qy * qz
        sx, sy, sz = qw * qx, qw * qy, qw * qz
        r00, r01, r02 = 1.0 - 2.0 * (yy + zz), 2.0 * (xy - sz), 2.0 * (xz + sy)
        r10, r11, r12 = 2.0 * (xy + sz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - sx)
        r20, r21, r22 = 2.0 * (xz - sy), 2.0 * (yz + sx), 1.0 - 2.0 * (xx + yy)
        ux = r00 * vx + r10 * vy + r20 * vz
        uy = r01 * vx + r11 * vy + r21 * vz
        uz = r02 * vx + r12 * vy + r22 * vz
        wx, wy, wz = self.rates_frd
        rho = isa_density(cfg.origin_alt_amsl_m - self.position_ned[2])
        self.air_density = rho
        thrust, torque = cfg.thruster.thrust_torque(self._u, ux)
        self.thrust_n = thrust
        plates = self._plates
        kdv = cfg.drag_n_per_mps
        fx, fy, fz = thrust - kdv * ux, -kdv * uy, -kdv * uz
        kdw = cfg.damping_nm_per_radps
        mx, my, mz = torque - kdw * wx, -kdw * wy, -kdw * wz
        d = FLAP_MAX_RAD
        defl = (-ail * d, ail * d, -elev * d, rud * d)
        for k, plate in enumerate(plates):
            ax, ay, az, bx, by, bz = plate.loads(ux, uy, uz, wx, wy, wz, rho,
                                                 defl[k] if k < 4 else 0.0, thrust)
            fx += ax
            fy += ay
            fz += az
            mx += bx
            my += by
            mz += bz
        return fx, fy, fz, mx, my, mz

    def step(self, motors: Sequence[float], dt_s: float, servos: Sequence[float] = ()) -> None:
        """Advance by ``dt_s`` s (0 = no-op; negative or NaN raises ValueError) with the
        throttle ``motors[0]`` (clamped to [0, 1]; NaN or missing = stopped) and the servos
        ``servos[0..2]`` (aileron, elevator, rudder; clamped to [−1, 1]; NaN or missing =
        centred)."""
        if not dt_s > 0.0:
            if dt_s == 0.0:
                return
            raise ValueError(f"dt_s must be >= 0, not {dt_s!r}")
        cfg = self.config
        if dt_s != self._alpha_dt:
            self._alpha_dt = dt_s
            self._alpha = lag_alpha(dt_s, cfg.motor_tau_s)
        c = motors[0] if motors else 0.0
        c = 0.0 if not c > 0.0 else (1.0 if c > 1.0 else c)
        self._u += self._alpha * (c - self._u)
        fx, fy, fz, mx, my, mz = self._loads(_servo(servos, 0), _servo(servos, 1), _servo(servos, 2))

        qw, qx, qy, qz = self.q
        xx, yy, zz = qx * qx, qy * qy, qz * qz
        xy, xz, yz = qx * qy, qx * qz, qy * qz
        sx, sy, sz = qw * qx, qw * qy, qw * qz
        m = self._mass
        g = cfg.gravity
        an = ((1.0 - 2.0 * (yy + zz)) * fx + 2.0 * (xy - sz) * fy + 2.0 * (xz + sy) * fz) / m
        ae = (2.0 * (xy + sz) * fx + (1.0 - 2.0 * (xx + zz)) * fy + 2.0 * (yz - sx) * fz) / m
        ad = (2.0 * (xz - sy) * fx + 2.0 * (yz + sx) * fy + (1.0 - 2.0 * (xx + yy)) * fz) / m + g
        self.time_s += dt_s
        if self.on_ground and ad >= 0.0:
            self._roll_on_ground(an, ae, ad, my, dt_s)
            return
        self._fly(an, ae, ad, mx, my, mz, dt_s)

    def _fly(self, an: float, ae: float, ad: float, mx: float, my: float, mz: float, dt: float) -> None:
        wx, wy, wz = self.rates_frd
        i00, i01, i02, i10, i11, i12, i20, i21, i22 = self._inertia
        hx = i00 * wx + i01 * wy + i02 * wz
        hy = i10 * wx + i11 * wy + i12 * wz
        hz = i20 * wx + i21 * wy + i22 * wz
        tx = mx - (wy * hz - wz * hy)
        ty = my - (wz * hx - wx * hz)
        tz = mz - (wx * hy - wy * hx)
        j00, j01, j02, j10, j11, j12, j20, j21, j22 = self._inertia_inv
        lim = RATE_LIMIT_RADPS
        wx = min(max(wx + (j00 * tx + j01 * ty + j02 * tz) * dt, -lim), lim)
        wy = min(max(wy + (j10 * tx + j11 * ty + j12 * tz) * dt, -lim), lim)
        wz = min(max(wz + (j20 * tx + j21 * ty + j22 * tz) * dt, -lim), lim)
        vx, vy, vz = self.velocity_ned
        px, py, pz = self.position_ned
        vx += an * dt
        vy += ae * dt
        vz += ad * dt
        px += vx * dt
        py += vy * dt
        pz += vz * dt
        qw, qx, qy, qz = self.q
        w2 = wx * wx + wy * wy + wz * wz
        if w2 > 0.0:
            wn = math.sqrt(w2)
            half = 0.5 * wn * dt
            s = math.sin(half) / wn
            c = math.cos(half)
            rx, ry, rz = wx * s, wy * s, wz * s
            qw, qx, qy, qz = (qw * c - qx * rx - qy * ry - qz * rz, qw * rx + qx * c + qy * rz - qz * ry,
                              qw * ry - qx * rz + qy * c + qz * rx, qw * rz + qx * ry - qy * rx + qz * c)
            inv = 1.0 / math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
            qw, qx, qy, qz = qw * inv, qx * inv, qy * inv, qz * inv
        self.accel_ned = (an, ae, ad)
        if pz >= 0.0:
            self._touch_down(px, py, vx, vy, (qw, qx, qy, qz))
            return
        self.on_ground = False
        self.position_ned = (px, py, pz)
        self.velocity_ned = (vx, vy, vz)
        self.rates_frd = (wx, wy, wz)
        self.q = (qw, qx, qy, qz)

    def _touch_down(self, px: float, py: float, vx: float, vy: float, q: Quat) -> None:
        """Reaching the ground: z = 0, no vertical speed, wings levelled, pitch kept within
        [0, ground_pitch_max], heading kept, rates stopped; the wheels then take the
        horizontal speed along the heading."""
        qw, qx, qy, qz = q
        yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        pitch = math.asin(min(max(2.0 * (qw * qy - qz * qx), -1.0), 1.0))
        pitch = min(max(pitch, 0.0), self._pitch_max)
        ch, sh = math.cos(yaw), math.sin(yaw)
        v = vx * ch + vy * sh
        self.position_ned = (px, py, 0.0)
        self.velocity_ned = (v * ch, v * sh, 0.0)
        self.rates_frd = ZERO3
        self.q = _attitude(pitch, yaw)
        self.on_ground = True

    def _roll_on_ground(self, an: float, ae: float, ad: float, my: float, dt: float) -> None:
        """Wheels on the runway: the ground carries the net downward force N = m·ad; the
        wheels roll along the heading (no side slip) against rolling resistance μr·N and stay
        put while the force along the heading is below μs·N; wings level, yaw held (as SIH),
        the nose free to rotate up to ground_pitch_max about the pitch axis when the
        aerodynamic pitching moment beats the weight's N·gear_arm."""
        cfg = self.config
        m = self._mass
        normal = m * ad
        qw, qx, qy, qz = self.q
        yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        pitch = math.asin(min(max(2.0 * (qw * qy - qz * qx), -1.0), 1.0))
        ch, sh = math.cos(yaw), math.sin(yaw)
        vx, vy, _ = self.velocity_ned
        v = vx * ch + vy * sh
        push = m * (an * ch + ae * sh)
        if abs(v) < 1e-3 and abs(push) <= cfg.static_friction * normal:
            a_long = 0.0
            v_new = 0.0
        else:
            direction = v if v != 0.0 else push
            friction = cfg.rolling_friction * normal
            a_long = (push - (friction if direction > 0.0 else -friction)) / m
            v_new = v + a_long * dt
            if v != 0.0 and v_new * v < 0.0:
                v_new = 0.0
                a_long = -v / dt
        wy = self.rates_frd[1] + (my - normal * cfg.gear_arm_m) / self._inertia[4] * dt
        pitch += wy * dt
        if pitch <= 0.0:
            pitch = 0.0
            wy = max(wy, 0.0)
        elif pitch >= self._pitch_max:
            pitch = self._pitch_max
            wy = min(wy, 0.0)
        px, py, _ = self.position_ned
        vn, ve = v_new * ch, v_new * sh
        self.position_ned = (px + vn * dt, py + ve * dt, 0.0)
        self.velocity_ned = (vn, ve, 0.0)
        self.accel_ned = (a_long * ch, a_long * sh, 0.0)
        self.rates_frd = (0.0, wy, 0.0)
        if pitch != 0.0 or qx != 0.0 or qy != 0.0:
            self.q = _attitude(pitch, yaw)
        self.on_ground = True

    def specific_force_frd(self) -> Vec3:
        """What an ideal accelerometer reads (m/s², body FRD): R(q)ᵀ·(accel_ned − g_ned)."""
        qw, qx, qy, qz = self.q
        ax, ay, az = self.accel_ned
        az -= self.config.gravity
        xx, yy, zz = qx * qx, qy * qy, qz * qz
        xy, xz, yz = qx * qy, qx * qz, qy * qz
        wx, wy, wz = qw * qx, qw * qy, qw * qz
        return (
            (1.0 - 2.0 * (yy + zz)) * ax + 2.0 * (xy + wz) * ay + 2.0 * (xz - wy) * az,
            2.0 * (xy - wz) * ax + (1.0 - 2.0 * (xx + zz)) * ay + 2.0 * (yz + wx) * az,
            2.0 * (xz + wy) * ax + 2.0 * (yz - wx) * ay + (1.0 - 2.0 * (xx + yy)) * az,
        )


def _attitude(pitch: float, yaw: float) -> Quat:
    """Quaternion of zero roll, ``pitch`` and ``yaw`` (rad)."""
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
    return (cp * cy, -sp * sy, sp * cy, cp * sy)


_SIH_DEFAULTS = {d.name: d.default for d in SIH_PARAMS}


SIH_F_PARAMS = (
    param_float("SIH_F_T_MAX", 2.0, 0.0, None, "N", "Forward thruster max thrust (N)"),
    param_float("SIH_F_Q_MAX", 0.0165, 0.0, None, "Nm", "Forward thruster max torque (Nm)"),
    param_float("SIH_F_CT0", 0.0, 0.0, None, "", "Forward thruster static thrust coefficient"),
    param_float("SIH_F_CT1", 0.0, None, None, "", "Forward thruster thrust coefficient 1"),
    param_float("SIH_F_CT2", 0.0, None, 0.0, "", "Forward thruster thrust coefficient 2"),
    param_float("SIH_F_CP0", 0.0, 0.0, None, "", "Forward thruster static power coefficient"),
    param_float("SIH_F_CP1", 0.0, None, None, "", "Forward thruster power coefficient 1"),
    param_float("SIH_F_CP2", 0.0, None, 0.0, "", "Forward thruster power coefficient 2"),
    param_float("SIH_F_DIA_INCH", 0.1, 0.1, None, "inch", "Forward thruster propeller diameter in inches"),
    param_float("SIH_F_RPM_MAX", 6000.0, 0.1, None, "rpm", "Forward thruster max RPM"),
)
"""SIH's forward-thruster parameters as PX4 main's ``sih_params.yaml`` (names, defaults, ranges,
short descriptions): the static model (SIH_F_T_MAX, SIH_F_Q_MAX) unless SIH_F_CT0 > 0 and
SIH_F_CP0 > 0 select the advance-ratio model (:class:`ForwardThruster`)."""

PARAMS = (
    *SIH_F_PARAMS,
    param_float("EMU_FW_WHL_MU", 0.04, 0.0, 1.0, "",
                "Fixed-wing model: wheel rolling-resistance coefficient on the runway"),
    param_float("EMU_FW_WHL_MUS", 0.08, 0.0, 2.0, "",
                "Fixed-wing model: force/weight ratio needed to start rolling"),
    param_float("EMU_FW_GND_PMAX", 15.0, 0.0, 45.0, "deg",
                "Fixed-wing model: highest nose-up attitude on the ground (tail strike)"),
)
"""The model's parameters, declared by the vehicle entry: SIH's forward thruster and the model's own
constants where SIH is silent (the wheels)."""

_OWN_DEFAULTS = {d.name: d.default for d in PARAMS}


def fixedwing_config_from_params(params: Parameters, base: FixedWingConfig | None = None) -> FixedWingConfig:
    """``base`` (default :class:`FixedWingConfig`) with SIH_MASS, SIH_I*, SIH_F_* (the forward
    thruster), SIH_T_TAU, SIH_KDV, SIH_KDW, SIH_WIND_N/E and the EMU_FW_* wheel constants from ``params``
    (undeclared ones: their defaults). ValueError for a physically impossible mass or inertia."""
    b = base or FixedWingConfig()
    s = {n: (params[n] if n in params else v) for n, v in (_SIH_DEFAULTS | _OWN_DEFAULTS).items()}
    return FixedWingConfig(
        segments=b.segments,
        mass_kg=s["SIH_MASS"],
        inertia=((s["SIH_IXX"], s["SIH_IXY"], s["SIH_IXZ"]),
                 (s["SIH_IXY"], s["SIH_IYY"], s["SIH_IYZ"]),
                 (s["SIH_IXZ"], s["SIH_IYZ"], s["SIH_IZZ"])),
        thruster=ForwardThruster(
            thrust_max_n=s["SIH_F_T_MAX"], torque_max_nm=s["SIH_F_Q_MAX"],
            ct=(s["SIH_F_CT0"], s["SIH_F_CT1"], s["SIH_F_CT2"]),
            cp=(s["SIH_F_CP0"], s["SIH_F_CP1"], s["SIH_F_CP2"]),
            diameter_inch=s["SIH_F_DIA_INCH"], rpm_max=s["SIH_F_RPM_MAX"]),
        motor_tau_s=s["SIH_T_TAU"],
        drag_n_per_mps=s["SIH_KDV"],
        damping_nm_per_radps=s["SIH_KDW"],
        wind_ne=(s["SIH_WIND_N"], s["SIH_WIND_E"]),
        origin_alt_amsl_m=b.origin_alt_amsl_m,
        rolling_friction=s["EMU_FW_WHL_MU"],
        static_friction=s["EMU_FW_WHL_MUS"],
        ground_pitch_max_deg=s["EMU_FW_GND_PMAX"],
        gear_arm_m=b.gear_arm_m,
        gravity=b.gravity,
    )


def fixedwing_from_params(params: Parameters) -> FixedWing:
    """A resting :class:`FixedWing` at the origin built from ``params``
    (see :func:`fixedwing_config_from_params`)."""
    return FixedWing(fixedwing_config_from_params(params))


AIRFRAME_10041_DEFAULTS: dict[str, float | int] = {
    "MAV_TYPE": 1, "CA_AIRFRAME": 1, "CA_ROTOR_COUNT": 1, "CA_ROTOR0_PX": 0.0, "CA_ROTOR0_PY": 0.0,
    "CA_SV_CS_COUNT": 3, "CA_SV_CS0_TYPE": 1, "CA_SV_CS0_TRQ_R": -0.5,
    "CA_SV_CS1_TYPE": 3, "CA_SV_CS1_TRQ_P": 1.0, "CA_SV_CS2_TYPE": 4, "CA_SV_CS2_TRQ_Y": 1.0,
    "PWM_MAIN_FUNC3": 201, "PWM_MAIN_FUNC4": 202, "PWM_MAIN_FUNC5": 203, "PWM_MAIN_FUNC6": 101,
    "SIH_MASS": 0.3, "SIH_IXX": 0.00402, "SIH_IYY": 0.0144, "SIH_IZZ": 0.0177,
    "SIH_IXZ": 0.00046, "SIH_KDV": 0.2,
    "SIH_F_CT0": 0.131, "SIH_F_CT1": 0.004, "SIH_F_CT2": -0.146,
    "SIH_F_CP0": 0.0777, "SIH_F_CP1": 0.0498, "SIH_F_CP2": -0.11,
    "SIH_F_DIA_INCH": 8.0, "SIH_F_RPM_MAX": 13000.0,
    "RWTO_TKOFF": 1, "FW_T_CLMB_MAX": 8.0,
}
"""What PX4 main's airframe 10041 (with rc.fw_defaults' MAV_TYPE 1) sets for the autopilot and
SIH, as of PR #28362: the control-surface layout of the module docstring, the output functions,
the physics with the advance-ratio propeller (SIH_F_*, no SIH_T_MAX any more) and
FW_T_CLMB_MAX 8 m/s (a 30° climb at the 15 m/s trim airspeed). The
propeller sits on the centre line (CA_ROTOR0_PX/PY 0: PX4's defaults, which 10041 relies on;
this emulator's CA_ROTOR defaults are the x500's arms, whose offset would mix rudder with
throttle)."""


def _declared(values: dict[str, float | int]) -> dict[str, float | int]:
    known = {d.name for d in (*fcu_definitions(), *SIH_PARAMS, *PARAMS)}
    return {n: v for n, v in values.items() if n in known}


SIHSIM_AIRPLANE = VehicleEntry(
    name="sihsim_airplane",
    vehicle_type="fixedwing",
    description="PX4 SIH's airplane (airframe 10041): AeroSeg wing, tail and fin, propeller, wheels",
    factory=fixedwing_from_params,
    params=PARAMS,
    param_defaults=_declared(AIRFRAME_10041_DEFAULTS),
)
"""PX4's ``sihsim_airplane`` (airframe 10041): :class:`FixedWing` from SIH_* and EMU_FW_*.
Its defaults are :data:`AIRFRAME_10041_DEFAULTS` as far as the autopilot declares them (the
CA_SV_* control-surface parameters join once the fixed-wing allocation declares them)."""
