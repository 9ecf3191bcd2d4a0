"""Land detector parameters (PX4 ``src/modules/land_detector/module.yaml`` and
``land_detector_params_mc.yaml``, ``land_detector_params_fw.c``).

LND_FLIGHT_T_LO holds the low 32 bits as a signed int32 (PX4 stores the uint32 bit pattern in
an int32 parameter), so it has no minimum here.
"""

from fcu.params import param_float, param_int

PARAMS = (
    param_float("LNDMC_TRIG_TIME", 1.0, 0.1, 10.0, "s", "Multicopter land detection trigger time"),
    param_float("LNDMC_Z_VEL_MAX", 0.25, 0.0, None, "m/s", "Multicopter vertical velocity threshold"),
    param_float("LNDMC_XY_VEL_MAX", 1.5, None, None, "m/s", "Multicopter max horizontal velocity"),
    param_float("LNDMC_ROT_MAX", 20.0, None, None, "deg/s", "Multicopter max rotational speed"),
    param_float("LNDMC_ALT_GND", 2.0, -1.0, None, "m", "Ground effect altitude for multicopters"),
    param_float("LNDFW_VEL_XY_MAX", 5.0, 0.5, 10.0, "m/s",
                "Fixed-wing land detector: Max horizontal velocity threshold"),
    param_float("LNDFW_VEL_Z_MAX", 1.0, 0.1, 20.0, "m/s",
                "Fixed-wing land detector: Max vertiacal velocity threshold"),
    param_float("LNDFW_XYACC_MAX", 8.0, 2.0, 15.0, "m/s^2",
                "Fixed-wing land detector: Max horizontal acceleration"),
    param_float("LNDFW_AIRSPD_MAX", 6.0, 2.0, 20.0, "m/s", "Fixed-wing land detector: Max airspeed"),
    param_float("LNDFW_TRIG_TIME", 2.0, 0.1, None, "s", "Fixed-wing land detection trigger time"),
    param_int("LND_FLIGHT_T_HI", 0, 0, None, "", "Total flight time in microseconds (high 32 bits)"),
    param_int("LND_FLIGHT_T_LO", 0, None, None, "", "Total flight time in microseconds (low 32 bits)"),
)
