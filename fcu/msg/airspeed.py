"""Validated airspeed (PX4 ``msg/AirspeedValidated.msg``): published by the airspeed selector from
``differential_pressure``, read by the fixed-wing controllers (TECS, rate-controller airspeed
scaling), VFR_HUD and the logger."""

from __future__ import annotations

import math
from dataclasses import dataclass

NAN = math.nan

AIRSPEED_SOURCE_DISABLED = -1
"""No airspeed in use (PX4: the controllers then fly airspeed-less with FW_AIRSPD_TRIM)."""
AIRSPEED_SOURCE_GROUND_MINUS_WIND = 0
AIRSPEED_SOURCE_SENSOR_1 = 1
AIRSPEED_SOURCE_SYNTHETIC = 4


@dataclass(slots=True)
class AirspeedValidated:
    """Topic ``airspeed_validated``.

    Attributes:
        indicated_airspeed_m_s: IAS, m/s (NaN = invalid).
        calibrated_airspeed_m_s: CAS, m/s; the controllers' "equivalent airspeed" (NaN = invalid).
        true_airspeed_m_s: TAS, m/s (NaN = invalid).
        airspeed_sensor_measurement_valid: the selected sensor passes its checks.
        airspeed_source: AIRSPEED_SOURCE_* (PX4 ``selected_airspeed_index``).
    """

    timestamp_us: int
    indicated_airspeed_m_s: float = NAN
    calibrated_airspeed_m_s: float = NAN
    true_airspeed_m_s: float = NAN
    airspeed_sensor_measurement_valid: bool = False
    airspeed_source: int = AIRSPEED_SOURCE_DISABLED
