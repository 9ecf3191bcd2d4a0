"""The hexacopter: fcu-emu's multicopter rigid body with its own physics parameters (HX_*)
and PX4's Hex X rotor geometry.

Geometry is the autopilot's: the model reads CA_ROTOR_COUNT and CA_ROTORn_PX/PY/PZ/AX/AY/AZ/KM,
exactly what the control allocator mixes for, so the two can never disagree. The plugin ships
those values as ``param_defaults`` (like the lines of PX4's airframe 6001 "Hex X"), so
``fcu-emu sim --vehicle hexa_x`` flies on any airframe; an airframe file that names this model
(``set PX4_SIM_MODEL hexa_x``) may still change them, and ``--param`` always wins.
"""

from __future__ import annotations

import math

from fcu.params import Parameters, param_float
from hil.dynamics import Multicopter, MulticopterConfig, Rotor
from hil.vehicles import VehicleEntry

ARM_LENGTH_M = 0.275
"""Centre to rotor axis, m (PX4's Hex X: 0.275 m)."""


def _hex_x(arm_m: float) -> tuple[Rotor, ...]:
    """PX4 Hex X motor order: 1 right CW, 2 left CCW, 3 front-left CW, 4 rear-right CCW,
    5 front-right CCW, 6 rear-left CW (angle from the nose, clockwise seen from above)."""
    layout = ((90.0, -1), (270.0, 1), (330.0, -1), (150.0, 1), (30.0, 1), (210.0, -1))
    rotors = []
    for angle_deg, spin in layout:
        a = math.radians(angle_deg)
        position_frd = (round(arm_m * math.cos(a), 4), round(arm_m * math.sin(a), 4), 0.0)
        rotors.append(Rotor(position_frd, km=0.05 * spin))
    return tuple(rotors)


HEXA_X_ROTORS = _hex_x(ARM_LENGTH_M)
"""(0, 0.275), (0, −0.275), (0.2382, −0.1375), (−0.2382, 0.1375), (0.2382, 0.1375),
(−0.2382, −0.1375) m FRD; KM −0.05 (CW) / +0.05 (CCW)."""

PARAMS = (
    param_float("HX_MASS", 1.5, 0.1, 20.0, "kg", "Hexacopter mass"),
    param_float("HX_IXX", 0.03, 0.001, 10.0, "kg m^2", "Hexacopter inertia about X"),
    param_float("HX_IYY", 0.03, 0.001, 10.0, "kg m^2", "Hexacopter inertia about Y"),
    param_float("HX_IZZ", 0.05, 0.001, 10.0, "kg m^2", "Hexacopter inertia about Z"),
    param_float("HX_T_MAX", 6.0, 0.1, 100.0, "N", "Thrust of one rotor at full command"),
    param_float("HX_T_TAU", 0.04, 0.0, 1.0, "s", "Motor time constant"),
    param_float("HX_KDV", 0.4, 0.0, 10.0, "N/(m/s)", "Linear drag coefficient"),
    param_float("HX_KDW", 0.02, 0.0, 1.0, "Nm/(rad/s)", "Angular damping coefficient"),
)
"""The model's own parameters (declared in fcu-emu's store: ``--param HX_MASS=2``, PARAM_SET)."""


def _config(params: Parameters) -> MulticopterConfig:
    n = int(params["CA_ROTOR_COUNT"])
    rotors = tuple(
        Rotor(tuple(float(params[f"CA_ROTOR{i}_P{a}"]) for a in "XYZ"),  # type: ignore[arg-type]
              tuple(float(params[f"CA_ROTOR{i}_A{a}"]) for a in "XYZ"),  # type: ignore[arg-type]
              float(params[f"CA_ROTOR{i}_KM"]))
        for i in range(n))
    return MulticopterConfig(
        rotors=rotors,
        mass_kg=params["HX_MASS"],
        inertia=((params["HX_IXX"], 0.0, 0.0), (0.0, params["HX_IYY"], 0.0), (0.0, 0.0, params["HX_IZZ"])),
        thrust_max_n=params["HX_T_MAX"],
        motor_tau_s=params["HX_T_TAU"],
        drag_n_per_mps=params["HX_KDV"],
        damping_nm_per_radps=params["HX_KDW"],
    )


def _defaults() -> dict[str, float | int]:
    d: dict[str, float | int] = {"MAV_TYPE": 13, "CA_AIRFRAME": 0, "CA_ROTOR_COUNT": len(HEXA_X_ROTORS)}
    for i, r in enumerate(HEXA_X_ROTORS):
        d |= {f"CA_ROTOR{i}_PX": r.position_frd[0], f"CA_ROTOR{i}_PY": r.position_frd[1],
              f"CA_ROTOR{i}_PZ": 0.0, f"CA_ROTOR{i}_KM": r.km}
    hover = PARAMS[0].default * 9.80665 / (PARAMS[4].default * len(HEXA_X_ROTORS))
    d["MPC_THR_HOVER"] = round(hover, 3)
    return d


class Hexacopter(Multicopter):
    """A PX4 Hex X hexacopter (HX_* physics, CA_ROTORn_* geometry).

    ``PARAMS`` and ``PARAM_DEFAULTS`` make the class usable as ``--vehicle
    hexacopter_vehicle.model:Hexacopter`` too (read as a registry entry).
    """

    PARAMS = PARAMS
    PARAM_DEFAULTS = _defaults()

    @classmethod
    def from_params(cls, params: Parameters) -> Hexacopter:
        return cls(_config(params))

    def apply_params(self, params: Parameters) -> None:
        self.set_config(_config(params))


HEXA_X = VehicleEntry(
    name="hexa_x",
    vehicle_type="multicopter",
    description="example plugin: PX4 Hex X hexacopter, 1.5 kg (HX_* physics, CA_ROTORn_* geometry)",
    factory=Hexacopter.from_params,
    params=PARAMS,
    param_defaults=Hexacopter.PARAM_DEFAULTS,
)
