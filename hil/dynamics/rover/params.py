"""The rover models' own parameters (emulator names: PX4 SIH hard-codes these constants).

Mass, yaw inertia, drag, angular damping and the actuator lag are PX4 SIH's parameters
(SIH_MASS, SIH_IZZ, SIH_KDV, SIH_KDW, SIH_T_TAU, declared by :mod:`hil.dynamics.params`); the
constants below are ``static constexpr`` in SIH's Ackermann model
(``Sih::generate_rover_ackermann_dynamics``), exposed here so an airframe can change them. Each
vehicle entry sets its own defaults with ``param_defaults``.
"""

from fcu.params import param_bool, param_float

PARAMS = (
    param_float("EMU_RV_F_MAX", 400.0, 0.0, 10000.0, "N",
                "Rover drive force at full command (all wheels; SIH MAX_THROTTLE_FORCE)"),
    param_float("EMU_RV_V_MAX", 0.0, 0.0, 100.0, "m/s",
                "Rover wheel ground speed at full command without load (0 = pure force drive)"),
    param_float("EMU_RV_WHL_BASE", 0.321, 0.01, 10.0, "m",
                "Rover distance between front and rear axle (SIH WHEEL_BASE)"),
    param_float("EMU_RV_WHL_TRACK", 0.6, 0.01, 10.0, "m", "Rover distance between left and right wheels"),
    param_float("EMU_RV_STR_MAX", 0.5236, 0.0, 1.5, "rad",
                "Rover steering angle at full servo command (SIH MAX_STEER_ANGLE)"),
    param_float("EMU_RV_STR_RATE", 10.47, 0.0, 100.0, "rad/s",
                "Rover steering servo slew rate (0 = unlimited)"),
    param_float("EMU_RV_CORNER", 500.0, 0.0, 100000.0, "N/rad", "Rover cornering stiffness per axle (SIH C)"),
    param_float("EMU_RV_MU_S", 0.5, 0.0, 2.0, "", "Rover static coefficient of friction (SIH MU_S)"),
    param_float("EMU_RV_MU_K", 0.4, 0.0, 2.0, "", "Rover kinetic coefficient of friction (SIH MU_K)"),
    param_float("EMU_RV_MU_R", 0.3, 0.0, 2.0, "", "Rover rolling coefficient of friction (SIH MU_R)"),
    param_bool("EMU_RV_SIH_LAT", True,
               "Ackermann lateral dynamics: 1 = PX4 SIH's equations as they are, 0 = corrected"),
)
