"""Actuator effectiveness of a fixed-wing (CA_AIRFRAME 1): forward motors plus control surfaces
(PX4 ``ActuatorEffectivenessFixedWing`` = ``ActuatorEffectivenessRotors`` with the fixed
forward axis and no propeller torque, then ``ActuatorEffectivenessControlSurfaces``).

Actuator order: the CA_ROTOR_COUNT motors, then the CA_SV_CS_COUNT surfaces (servos 0..n−1).
A motor's column is ``[CT·(p × x̂) ; CT·x̂]`` with x̂ = body +x (CA_ROTORn_AX/AY/AZ and KM are
ignored, as PX4; the position counts: PX4's CA_ROTORn_PX/PY default to 0, this emulator's to
the quad's arms, so a fixed-wing airframe without them gets a throttle-dependent rudder); a
surface's column is ``[TRQ_R, TRQ_P, TRQ_Y ; 0, 0, 0]``, zero for flaps,
airbrakes and spoilers. PX4 allocates a fixed-wing with the pseudo-inverse and output clipping
and normalises only the thrust axes (not roll/pitch/yaw), and adds each surface's
CA_SV_CSn_TRIM to its output.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fcu.allocation.allocation import AllocationMethod, ControlAllocation, normalized_mix
from fcu.allocation.effectiveness import NUM_AXES
from fcu.allocation.params import MAX_CONTROL_SURFACES, MAX_ROTORS
from fcu.params import Parameters

CS_LEFT_FLAP, CS_RIGHT_FLAP, CS_AIRBRAKE = 9, 10, 11
CS_LEFT_SPOILER, CS_RIGHT_SPOILER = 17, 18
_NO_TORQUE_TYPES = (CS_LEFT_FLAP, CS_RIGHT_FLAP, CS_AIRBRAKE, CS_LEFT_SPOILER, CS_RIGHT_SPOILER)


@dataclass(frozen=True)
class ControlSurface:
    """One servo-driven surface: CA_SV_CSn_TYPE, torque_rpy (normalised torque per unit
    deflection about body FRD x, y, z) and trim (added to the output)."""

    type: int
    torque_rpy: tuple[float, float, float]
    trim: float


@dataclass(frozen=True)
class ForwardMotor:
    """One motor of a fixed-wing: position_frd m, thrust coefficient ct (thrust along +x)."""

    position_frd: tuple[float, float, float]
    ct: float


def control_surfaces_from_params(params: Parameters) -> list[ControlSurface]:
    """The CA_SV_CS_COUNT surfaces; flaps, airbrakes and spoilers get a zero torque, as PX4."""
    n = min(int(params["CA_SV_CS_COUNT"]), MAX_CONTROL_SURFACES)
    out = []
    for i in range(n):
        k = f"CA_SV_CS{i}_"
        t = int(params[k + "TYPE"])
        torque = (0.0, 0.0, 0.0) if t in _NO_TORQUE_TYPES else (
            float(params[k + "TRQ_R"]), float(params[k + "TRQ_P"]), float(params[k + "TRQ_Y"]))
        out.append(ControlSurface(t, torque, float(params[k + "TRIM"])))
    return out


def forward_motors_from_params(params: Parameters) -> list[ForwardMotor]:
    """The CA_ROTOR_COUNT motors with their CA_ROTORn_PX/PY/PZ and CT."""
    n = min(int(params["CA_ROTOR_COUNT"]), MAX_ROTORS)
    return [ForwardMotor((float(params[f"CA_ROTOR{i}_PX"]), float(params[f"CA_ROTOR{i}_PY"]),
                          float(params[f"CA_ROTOR{i}_PZ"])), float(params[f"CA_ROTOR{i}_CT"]))
            for i in range(n)]


def fixedwing_effectiveness(motors: list[ForwardMotor], surfaces: list[ControlSurface]) -> np.ndarray:
    """6 × (motors + surfaces) effectiveness matrix (rows roll, pitch, yaw torque, thrust x, y, z)."""
    b = np.zeros((NUM_AXES, len(motors) + len(surfaces)))
    axis = np.array((1.0, 0.0, 0.0))
    for i, m in enumerate(motors):
        if abs(m.ct) < 1e-7:
            continue
        b[0:3, i] = m.ct * np.cross(np.array(m.position_frd), axis)
        b[3:6, i] = m.ct * axis
    for j, s in enumerate(surfaces):
        b[0:3, len(motors) + j] = s.torque_rpy
    return b


def fixedwing_allocation(motors: list[ForwardMotor], surfaces: list[ControlSurface],
                         reversible_mask: int = 0) -> ControlAllocation:
    """PX4's fixed-wing allocation: pseudo-inverse with clipping, thrust-axis normalisation only.

    Motor limits [0, 1] ([−1, 1] for a CA_R_REV motor), surfaces [−1, 1] shifted by minus their
    trim, so that ``trim + allocate(...)`` is the clipped PX4 output ``trim + M·c``.
    """
    b = fixedwing_effectiveness(motors, surfaces)
    _, scale = normalized_mix(b)
    scale[0:3] = 1.0
    lo = [-1.0 if reversible_mask >> i & 1 else 0.0 for i in range(len(motors))]
    hi = [1.0] * len(motors)
    lo += [-1.0 - s.trim for s in surfaces]
    hi += [1.0 - s.trim for s in surfaces]
    return ControlAllocation(b, lo, hi, AllocationMethod.PSEUDO_INVERSE, scale=scale)
