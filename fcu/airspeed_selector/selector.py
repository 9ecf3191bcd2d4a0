"""The airspeed selector (PX4 v1.15 ``airspeed_selector_main.cpp`` / ``AirspeedValidator.cpp``),
simplified honestly for one sensor.

Per update (10 Hz, PX4's 100 ms schedule):

* A new ``differential_pressure`` sample gives IAS = sign(dp)·√(2|dp|/ρ0) (ρ0 = 1.225 kg/m³,
  PX4's ``calc_IAS``; no pitot-tube correction), CAS = IAS·ASPD_SCALE_1 (no scale estimation:
  the scale stays the parameter), TAS = CAS·√(ρ0/ρ) with ρ = p/(R·T) from the latest
  ``sensor_baro`` (static pressure; temperature of the airspeed sample, else the baro's); without
  a baro TAS = CAS.
* Checks (ASPD_DO_CHECKS bits): data missing (always: no sample for 1 s declares the sensor
  invalid at once), data stuck (bit 1: IAS exactly unchanged for 2 s in fixed-wing flight).
  The innovation check (bit 2) needs PX4's airspeed wind estimator and the load-factor check
  (bit 3, off by default) the accelerometer; neither is modelled here, so they never fail.
  A failed check makes the sensor invalid after ASPD_FS_T_STOP s (stuck data at once); it is
  valid again after ASPD_FS_T_START s of passing checks, never when that is negative (PX4's
  default −1: a failed sensor stays failed).
* "Fixed-wing flight": not landed, vehicle_status says fixed wing, the current position
  setpoint is not a landing, and the takeoff situation is over (IAS has exceeded
  FW_AIRSPD_STALL since the last time on the ground).
* Selection: the sensor while valid (ASPD_PRIMARY ≥ 1); otherwise, with ASPD_FALLBACK_GW or
  ASPD_PRIMARY 0, "groundspeed minus wind" from a local position younger than 1 s (no wind
  estimate exists here, so the ground speed itself, TAS, and CAS = TAS·√(ρ/ρ0)); else
  disabled (all NaN, source −1). Switching away from a sensor that was in use sends PX4's
  "Airspeed sensor failure detected. ..." text.
"""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.msg.airspeed import (
    AIRSPEED_SOURCE_DISABLED,
    AIRSPEED_SOURCE_GROUND_MINUS_WIND,
    AIRSPEED_SOURCE_SENSOR_1,
    AirspeedValidated,
)
from fcu.msg.commands import MavlinkLog, Severity
from fcu.msg.position_setpoint import SETPOINT_TYPE_LAND
from fcu.msg.status import VEHICLE_TYPE_FIXED_WING
from fcu.msg.topics import (
    airspeed_validated,
    differential_pressure,
    mavlink_log,
    position_setpoint_triplet,
    sensor_baro,
    vehicle_land_detected,
    vehicle_local_position,
    vehicle_status,
)
from fcu.params import Parameters

RHO_SEA_LEVEL = 1.225
"""kg/m³, PX4 CONSTANTS_AIR_DENSITY_SEA_LEVEL_15C."""
AIR_GAS_CONSTANT = 287.1
"""J/(kg K), PX4 CONSTANTS_AIR_GAS_CONST."""
DATA_TIMEOUT_US = 1_000_000
DATA_STUCK_TIMEOUT_US = 2_000_000
LPOS_TIMEOUT_US = 1_000_000
CHECK_DATA_STUCK = 1 << 1

_DEFAULTS = {"ASPD_PRIMARY": 1, "ASPD_DO_CHECKS": 7, "ASPD_FALLBACK_GW": 0, "ASPD_SCALE_1": 1.0,
             "ASPD_FS_T_STOP": 2, "ASPD_FS_T_START": -1, "FW_AIRSPD_STALL": 7.0}


def indicated_airspeed(differential_pressure_pa: float) -> float:
    """IAS, m/s, of a pitot differential pressure (Pa): sign(dp)·√(2|dp|/ρ0)."""
    v = math.sqrt(2.0 * abs(differential_pressure_pa) / RHO_SEA_LEVEL)
    return v if differential_pressure_pa >= 0.0 else -v


class AirspeedSelector:
    """Publishes ``airspeed_validated`` every update (see the module docstring).

    Args:
        bus, params: bus and parameter store (ASPD_* and FW_AIRSPD_STALL; undeclared ones take
            PX4's defaults).

    Attributes after each update: ``ias``, ``cas``, ``tas`` (m/s of the sensor, NaN before the
    first sample), ``sensor_valid``, ``in_fixed_wing_flight``, ``source``.
    """

    name = "airspeed_selector"
    rate_hz = 10.0

    def __init__(self, bus: Bus, params: Parameters) -> None:
        self.bus = bus
        self.params = params
        self._dp = bus.subscribe(differential_pressure)
        self._baro = bus.subscribe(sensor_baro)
        self._lpos = bus.subscribe(vehicle_local_position)
        self._land = bus.subscribe(vehicle_land_detected)
        self._status = bus.subscribe(vehicle_status)
        self._triplet = bus.subscribe(position_setpoint_triplet)
        self._pub = bus.advertise(airspeed_validated)
        self.ias = self.cas = self.tas = math.nan
        self.sensor_valid = True
        self.in_fixed_wing_flight = False
        self.source = AIRSPEED_SOURCE_DISABLED
        self._prev_source = AIRSPEED_SOURCE_DISABLED
        self._have_sensor = False
        self._in_takeoff = True
        self._last_sample_us: int | None = None
        self._last_change_us = 0
        self._ias_prev = math.nan
        self._checks_failed_us = 0
        self._checks_passed_us = 0

    def _p(self, name: str) -> float:
        p = self.params
        return p[name] if name in p else _DEFAULTS[name]

    def _density(self, temperature_c: float) -> float:
        baro = self._baro.peek()
        if baro is None:
            return RHO_SEA_LEVEL
        t = temperature_c if math.isfinite(temperature_c) else baro.temperature
        return baro.pressure / (AIR_GAS_CONSTANT * (t + 273.15))

    def _in_air_fixed_wing(self) -> bool:
        land = self._land.peek()
        status = self._status.peek()
        triplet = self._triplet.peek()
        landing = triplet is not None and triplet.current.valid and triplet.current.type == SETPOINT_TYPE_LAND
        return (land is not None and not land.landed and not landing and status is not None
                and status.vehicle_type == VEHICLE_TYPE_FIXED_WING)

    def update(self, now_us: int) -> None:
        sample = None
        while (m := self._dp.update()) is not None:
            sample = m
        if sample is not None:
            self._have_sensor = True
            self._last_sample_us = now_us
            self._validate(now_us, sample.differential_pressure_pa, sample.temperature)
        elif self._last_sample_us is not None and now_us - self._last_sample_us > DATA_TIMEOUT_US:
            self.sensor_valid = False
            self._checks_failed_us = now_us
        self._select_and_publish(now_us)

    def _validate(self, now_us: int, dp_pa: float, temperature_c: float) -> None:
        self.ias = indicated_airspeed(dp_pa)
        self.cas = self.ias * self._p("ASPD_SCALE_1")
        self.tas = self.cas * math.sqrt(RHO_SEA_LEVEL / self._density(temperature_c))
        in_air = self._in_air_fixed_wing()
        if self._in_takeoff and self.ias > self._p("FW_AIRSPD_STALL"):
            self._in_takeoff = False
        if not in_air:
            self._in_takeoff = True
        self.in_fixed_wing_flight = in_air and not self._in_takeoff

        stuck = False
        if int(self._p("ASPD_DO_CHECKS")) & CHECK_DATA_STUCK:
            if abs(self.ias - self._ias_prev) > 1.1920929e-07 or self._last_change_us == 0:
                self._last_change_us = now_us
                self._ias_prev = self.ias
            stuck = now_us - self._last_change_us > DATA_STUCK_TIMEOUT_US and self.in_fixed_wing_flight
        if stuck:
            self._checks_failed_us = now_us
        else:
            self._checks_passed_us = now_us
        if self.sensor_valid:
            if stuck or now_us - self._checks_passed_us > self._p("ASPD_FS_T_STOP") * 1_000_000:
                self.sensor_valid = False
        else:
            clear = self._p("ASPD_FS_T_START")
            if clear > 0 and now_us - self._checks_failed_us > clear * 1_000_000:
                self.sensor_valid = True

    def _ground_minus_wind(self, now_us: int) -> tuple[float, float] | None:
        lpos = self._lpos.peek()
        if lpos is None or not lpos.v_xy_valid or now_us - lpos.timestamp_us >= LPOS_TIMEOUT_US:
            return None
        tas = math.sqrt(lpos.vx * lpos.vx + lpos.vy * lpos.vy + lpos.vz * lpos.vz)
        return tas * math.sqrt(self._density(math.nan) / RHO_SEA_LEVEL), tas

    def _select_and_publish(self, now_us: int) -> None:
        primary = int(self._p("ASPD_PRIMARY"))
        source = AIRSPEED_SOURCE_DISABLED
        if primary >= AIRSPEED_SOURCE_SENSOR_1 and self._have_sensor and self.sensor_valid:
            source = AIRSPEED_SOURCE_SENSOR_1
        gw = self._ground_minus_wind(now_us)
        if source == AIRSPEED_SOURCE_DISABLED and gw is not None and (
                self._p("ASPD_FALLBACK_GW") or primary == AIRSPEED_SOURCE_GROUND_MINUS_WIND):
            source = AIRSPEED_SOURCE_GROUND_MINUS_WIND
        if source != self._prev_source and self._prev_source >= AIRSPEED_SOURCE_SENSOR_1:
            status = self._status.peek()
            advice = ("Return to launch (RTL) is advised" if status is not None and status.armed
                      else "Check connection and reboot")
            self.bus.publish(mavlink_log, MavlinkLog(now_us, f"Airspeed sensor failure detected. {advice}.",
                                                     Severity.CRITICAL))
        self._prev_source = source
        self.source = source
        msg = AirspeedValidated(now_us, airspeed_source=source)
        if source == AIRSPEED_SOURCE_SENSOR_1:
            msg.indicated_airspeed_m_s = self.ias
            msg.calibrated_airspeed_m_s = self.cas
            msg.true_airspeed_m_s = self.tas
            msg.airspeed_sensor_measurement_valid = True
        elif source == AIRSPEED_SOURCE_GROUND_MINUS_WIND and gw is not None:
            msg.indicated_airspeed_m_s = msg.calibrated_airspeed_m_s = gw[0]
            msg.true_airspeed_m_s = gw[1]
        self._pub.publish(msg)
