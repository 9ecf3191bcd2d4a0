"""Actuator effectiveness of a multirotor from its CA_* geometry (PX4
``ActuatorEffectivenessRotors``).

The matrix maps normalised actuator commands u (motor i in [0, 1]) to the body-frame wrench
``[τx, τy, τz, Fx, Fy, Fz]`` (FRD): for rotor i with unit thrust axis a, position p (m), thrust
coefficient CT and moment ratio KM, its column is ``[CT·(p × a) − CT·KM·a ; CT·a]``. Built with
numpy once, when parameters change.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fcu.allocation.params import MAX_ROTORS
from fcu.params import Parameters

NUM_AXES = 6
ROLL, PITCH, YAW, THRUST_X, THRUST_Y, THRUST_Z = range(NUM_AXES)


@dataclass(frozen=True)
class Rotor:
    """One rotor: position_frd m, axis_frd (unit thrust direction), ct, km (+ = CCW)."""

    position_frd: tuple[float, float, float]
    axis_frd: tuple[float, float, float]
    ct: float
    km: float


def rotors_from_params(params: Parameters) -> list[Rotor]:
    """The CA_ROTOR_COUNT rotors of the parameter set.

    For CA_AIRFRAME 0 (multirotor) PX4 fixes every axis to (0, 0, −1) ("FixedUpwards") and
    ignores CA_ROTORn_AX/AY/AZ; other airframes use the normalised parameter axis.
    """
    n = min(int(params["CA_ROTOR_COUNT"]), MAX_ROTORS)
    fixed_up = int(params["CA_AIRFRAME"]) == 0
    out = []
    for i in range(n):
        k = f"CA_ROTOR{i}_"
        pos = (float(params[k + "PX"]), float(params[k + "PY"]), float(params[k + "PZ"]))
        if fixed_up:
            axis = (0.0, 0.0, -1.0)
        else:
            a = np.array([params[k + "AX"], params[k + "AY"], params[k + "AZ"]], dtype=float)
            norm = float(np.linalg.norm(a))
            axis = tuple(float(x) for x in a / norm) if norm > 1e-6 else (0.0, 0.0, 0.0)
        out.append(Rotor(pos, axis, float(params[k + "CT"]), float(params[k + "KM"])))
    return out


def effectiveness_matrix(rotors: list[Rotor]) -> np.ndarray:
    """6 × N effectiveness matrix (rows roll, pitch, yaw torque, thrust x, y, z).

    A rotor with a zero axis or CT ≈ 0 gets a zero column. Rows whose entries are all ≤ 0.05 in
    magnitude are zeroed, as PX4's ControlAllocator does (so a quad's Fx/Fy rows are 0).
    """
    b = np.zeros((NUM_AXES, len(rotors)))
    for i, r in enumerate(rotors):
        a = np.array(r.axis_frd)
        if np.linalg.norm(a) < 1e-6 or abs(r.ct) < 1e-7:
            continue
        p = np.array(r.position_frd)
        b[0:3, i] = r.ct * np.cross(p, a) - r.ct * r.km * a
        b[3:6, i] = r.ct * a
    for row in range(NUM_AXES):
        if np.all(np.abs(b[row]) <= 0.05):
            b[row] = 0.0
    return b
