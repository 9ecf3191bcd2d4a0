"""Registry entries of the three rovers (names = PX4_SIM_MODEL of PX4's SIH rover airframes).

Each entry's ``param_defaults`` are its airframe's physics (SIH_MASS, SIH_I*, SIH_KDV, SIH_KDW as
``10045/10048/10049_sihsim_rover_*`` set them), the EMU_RV_* constants of its model and what
PX4's ``rc.rover_*_defaults`` sets for the autopilot (MAV_TYPE 10, CA_AIRFRAME, CA_R_REV) and the
airframe's output functions.

Differential and mecanum: SIH has no model, so the drive constants are chosen here: the same
400 N drive and friction as SIH's Ackermann and a no-load wheel speed of 2.4 m/s, which gives a
top speed at full command of 2.0 m/s, the airframes' RO_MAX_THR_SPEED.
"""

from __future__ import annotations

from collections.abc import Callable

from fcu.params import Parameters
from hil.dynamics.rover.ackermann import AckermannRover
from hil.dynamics.rover.differential import DifferentialRover
from hil.dynamics.rover.mecanum import MecanumRover
from hil.dynamics.rover.params import PARAMS
from hil.dynamics.rover.planar import PlanarRover, rover_config_from_params
from hil.vehicles.entry import VehicleEntry

ACKERMANN_DEFAULTS: dict[str, float | int] = {
    "MAV_TYPE": 10, "CA_AIRFRAME": 5, "CA_R_REV": 1, "PWM_MAIN_FUNC1": 201, "PWM_MAIN_FUNC2": 101,
    "SIH_MASS": 20.0, "SIH_IXX": 0.4333, "SIH_IYY": 1.6833, "SIH_IZZ": 2.0833, "SIH_IXZ": 0.0,
    "SIH_KDV": 50.0, "SIH_KDW": 10.0,
    "EMU_RV_F_MAX": 400.0, "EMU_RV_V_MAX": 0.0, "EMU_RV_WHL_BASE": 0.321, "EMU_RV_STR_MAX": 0.5236,
}
"""Airframe 10045 ``sihsim_rover_ackermann`` and SIH's Ackermann constants."""

DIFFERENTIAL_DEFAULTS: dict[str, float | int] = {
    "MAV_TYPE": 10, "CA_AIRFRAME": 6, "CA_R_REV": 3, "PWM_MAIN_FUNC1": 101, "PWM_MAIN_FUNC2": 102,
    "SIH_MASS": 20.0, "SIH_IXX": 0.75, "SIH_IYY": 1.2167, "SIH_IZZ": 1.6667, "SIH_IXZ": 0.0, "SIH_KDW": 1.0,
    "EMU_RV_F_MAX": 400.0, "EMU_RV_V_MAX": 2.4, "EMU_RV_WHL_TRACK": 0.6,
}
"""Airframe 10048 ``sihsim_rover_differential`` (RD_WHEEL_TRACK 0.6 m) and this model's drive."""

MECANUM_DEFAULTS: dict[str, float | int] = {
    "MAV_TYPE": 10, "CA_AIRFRAME": 13, "CA_R_REV": 15,
    "PWM_MAIN_FUNC1": 101, "PWM_MAIN_FUNC2": 102, "PWM_MAIN_FUNC3": 103, "PWM_MAIN_FUNC4": 104,
    "SIH_MASS": 20.0, "SIH_IXX": 0.75, "SIH_IYY": 1.2167, "SIH_IZZ": 1.6667, "SIH_IXZ": 0.0, "SIH_KDW": 1.0,
    "EMU_RV_F_MAX": 400.0, "EMU_RV_V_MAX": 2.4, "EMU_RV_WHL_TRACK": 0.6, "EMU_RV_WHL_BASE": 0.5,
}
"""Airframe 10049 ``sihsim_rover_mecanum`` (RM_WHEEL_TRACK 0.6 m; wheelbase 0.5 m chosen here)
and this model's drive."""


def _factory(cls: type[PlanarRover]) -> Callable[[Parameters], PlanarRover]:
    def make(params: Parameters) -> PlanarRover:
        return cls(rover_config_from_params(params))
    make.__name__ = f"{cls.__name__.lower()}_from_params"
    make.__doc__ = f"A resting :class:`{cls.__name__}` at the origin built from ``params``."
    return make


ackermann_from_params = _factory(AckermannRover)
differential_from_params = _factory(DifferentialRover)
mecanum_from_params = _factory(MecanumRover)

ROVER_ACKERMANN = VehicleEntry(
    name="rover_ackermann",
    vehicle_type="rover",
    description="PX4 SIH's Ackermann rover (airframe 10045): bicycle model, 20 kg, steering servo",
    factory=ackermann_from_params,
    params=PARAMS,
    param_defaults=ACKERMANN_DEFAULTS,
)
"""Registry entry ``rover_ackermann``: :class:`AckermannRover`."""

ROVER_DIFFERENTIAL = VehicleEntry(
    name="rover_differential",
    vehicle_type="rover",
    description="skid-steer rover on SIH's rover body (airframe 10048): two reversible wheel sides, 20 kg",
    factory=differential_from_params,
    params=PARAMS,
    param_defaults=DIFFERENTIAL_DEFAULTS,
)
"""Registry entry ``rover_differential``: :class:`DifferentialRover`."""

ROVER_MECANUM = VehicleEntry(
    name="rover_mecanum",
    vehicle_type="rover",
    description="mecanum rover on SIH's rover body (airframe 10049): four reversible wheels, holonomic",
    factory=mecanum_from_params,
    params=PARAMS,
    param_defaults=MECANUM_DEFAULTS,
)
"""Registry entry ``rover_mecanum``: :class:`MecanumRover`."""
