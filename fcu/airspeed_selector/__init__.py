"""PX4's airspeed selector (``src/modules/airspeed_selector``): ``differential_pressure`` →
``airspeed_validated``."""

from fcu.airspeed_selector.selector import AirspeedSelector

__all__ = ["AirspeedSelector"]
