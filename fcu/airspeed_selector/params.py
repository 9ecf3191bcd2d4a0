"""Airspeed selector parameters (PX4 v1.15 ``airspeed_selector_params.c``) that this
simplified selector reads; the wind-estimator ones (ASPD_WIND_NSD, ASPD_TAS_NOISE, ...) and the
scale estimation (ASPD_SCALE_APPLY) are not declared, because it has neither.

ASPD_PRIMARY: 0 groundspeed minus windspeed, 1..3 airspeed sensor 1..3. ASPD_DO_CHECKS bits:
0 data missing, 1 data stuck, 2 innovation, 3 load factor."""

from fcu.params import param_bool, param_float, param_int

PARAMS = (
    param_int("ASPD_PRIMARY", 1, 0, 3, "",
              "Index or primary airspeed measurement source"),
    param_int("ASPD_DO_CHECKS", 7, 0, 15, "",
              "Enable checks on airspeed sensors"),
    param_bool("ASPD_FALLBACK_GW", False, "Enable fallback to sensor-less airspeed estimation"),
    param_float("ASPD_SCALE_1", 1.0, 0.5, 2.0, "", "Scale of airspeed sensor 1 (IAS to CAS)"),
    param_int("ASPD_FS_T_STOP", 2, 1, 10, "s", "Airspeed failsafe stop delay"),
    param_int("ASPD_FS_T_START", -1, -1, 1000, "s", "Airspeed failsafe start delay"),
)
