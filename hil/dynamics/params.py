"""Simulator parameters, with PX4 SIH's names and defaults
(``src/modules/simulation/simulator_sih/sih_params.yaml``).

Rotor geometry is not here: the multicopter model reads PX4's control-allocation parameters
(CA_ROTOR_COUNT, CA_ROTORn_PX/PY/PZ/AX/AY/AZ/KM), so the simulated airframe is the one the
allocator mixes for. SIH_T_MAX is the thrust of every rotor at full command; the yaw torque of a
rotor is CA_ROTORn_KM times its thrust (SIH's own SIH_Q_MAX / SIH_L_ROLL / SIH_L_PITCH are
therefore not used and not declared).
"""

from fcu.params import param_float

PARAMS = (
    param_float("SIH_MASS", 1.0, 0.0, None, "kg", "Vehicle mass"),
    param_float("SIH_IXX", 0.025, 0.0, None, "kg m^2", "Vehicle inertia about X axis"),
    param_float("SIH_IYY", 0.025, 0.0, None, "kg m^2", "Vehicle inertia about Y axis"),
    param_float("SIH_IZZ", 0.03, 0.0, None, "kg m^2", "Vehicle inertia about Z axis"),
    param_float("SIH_IXY", 0.0, None, None, "kg m^2", "Vehicle cross term inertia xy"),
    param_float("SIH_IXZ", 0.0, None, None, "kg m^2", "Vehicle cross term inertia xz"),
    param_float("SIH_IYZ", 0.0, None, None, "kg m^2", "Vehicle cross term inertia yz"),
    param_float("SIH_T_MAX", 5.0, 0.0, None, "N", "Max multicopter propeller thrust force"),
    param_float("SIH_T_TAU", 0.05, None, None, "s", "thruster time constant tau"),
    param_float("SIH_KDV", 1.0, 0.0, None, "N/(m/s)", "First order drag coefficient"),
    param_float("SIH_KDW", 0.025, 0.0, None, "Nm/(rad/s)", "First order angular damper coefficient"),
    param_float("SIH_WIND_N", 0.0, None, None, "m/s", "Wind velocity from north direction"),
    param_float("SIH_WIND_E", 0.0, None, None, "m/s", "Wind velocity from east direction"),
)
