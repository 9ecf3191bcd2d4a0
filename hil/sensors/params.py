"""Parameters of the sensor models (PX4's SIM_* names)."""

from fcu.params import param_int

PARAMS = (
    param_int("SIM_GPS_USED", 10, 0, 50, description="Number of simulated GPS satellites used "
              "(fewer than 4: no fix)"),
)
