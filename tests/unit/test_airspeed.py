"""Airspeed: the simulated pitot (hil.sensors.airspeed), PX4's airspeed selector
(fcu.airspeed_selector) and VFR_HUD's airspeed, on the real bus."""

import math
import random
import statistics
import struct

import pytest

from fcu.airspeed_selector import AirspeedSelector
from fcu.airspeed_selector.params import PARAMS as ASPD_PARAMS
from fcu.airspeed_selector.selector import indicated_airspeed
from fcu.bus import Bus
from fcu.control.fw.params import PARAMS as FW_PARAMS
from fcu.mavlink.streams import StreamEncoder
from fcu.msg import topics
from fcu.msg.airspeed import (
    AIRSPEED_SOURCE_DISABLED,
    AIRSPEED_SOURCE_GROUND_MINUS_WIND,
    AIRSPEED_SOURCE_SENSOR_1,
    AirspeedValidated,
)
from fcu.msg.estimate import VehicleLocalPosition
from fcu.msg.sensors import DifferentialPressure, SensorBaro
from fcu.msg.status import VEHICLE_TYPE_FIXED_WING, ArmingState, VehicleLandDetected, VehicleStatus
from fcu.params import Parameters
from fcu.params.registry import fcu_definitions
from hil.dynamics.fixedwing import FixedWing, FixedWingConfig
from hil.dynamics.multicopter import Multicopter
from hil.sensors.airspeed import AirspeedSimModule, isa_air_density

TICK_US = 50_000


def collect(bus, topic):
    sub = bus.subscribe(topic)
    out = []

    def drain():
        while (m := sub.update()) is not None:
            out.append(m)
        return out
    return drain


# --- the sensor ---------------------------------------------------------------------------------
def test_pitot_measures_dynamic_pressure_with_sih_noise():
    bus = Bus()
    model = FixedWing()
    model.set_state((0.0, 0.0, -100.0), (12.0, 0.0, 0.0))
    sensor = AirspeedSimModule(bus, Parameters([]), model, random.Random(1), home_alt_m=488.0)
    got = collect(bus, topics.differential_pressure)
    for k in range(400):
        sensor.update(k * TICK_US)
        msgs = got()
    assert len(msgs) == 400 and msgs[0].device_id == 1377548
    rho = isa_air_density(588.0)
    speeds = [math.copysign(math.sqrt(2.0 * abs(m.differential_pressure_pa) / rho),
                            m.differential_pressure_pa) for m in msgs]
    assert statistics.fmean(speeds) == pytest.approx(12.0, abs=0.03)
    assert 0.17 < statistics.stdev(speeds) < 0.23
    assert msgs[0].temperature == pytest.approx(15.0 - 0.0065 * 588.0, abs=1e-9)


def test_pitot_sees_the_air_not_the_ground_and_only_along_the_nose():
    bus = Bus()
    model = FixedWing(FixedWingConfig(wind_ne=(5.0, 0.0)))
    model.set_state((0.0, 0.0, -100.0), (12.0, 3.0, 0.0))
    sensor = AirspeedSimModule(bus, Parameters([]), model, random.Random(1), noise_mps=0.0)
    assert sensor.pitot_speed() == pytest.approx(7.0, abs=1e-12)
    sensor.update(0)
    dp = bus.latest(topics.differential_pressure).differential_pressure_pa
    assert dp == pytest.approx(0.5 * isa_air_density(588.0) * 49.0, rel=1e-12)


def test_no_airspeed_for_a_multicopter_and_its_random_stream_is_untouched():
    bus = Bus()
    rng = random.Random(3)
    state = rng.getstate()
    sensor = AirspeedSimModule(bus, Parameters([]), Multicopter(), rng)
    for k in range(40):
        sensor.update(k * TICK_US)
    assert bus.latest(topics.differential_pressure) is None and rng.getstate() == state


def test_airspeed_failure_off_and_stuck():
    bus = Bus()
    model = FixedWing()
    model.set_state((0.0, 0.0, -100.0), (12.0, 0.0, 0.0))
    sensor = AirspeedSimModule(bus, Parameters([]), model, random.Random(1))
    got = collect(bus, topics.differential_pressure)
    sensor.update(0)
    got()
    sensor.inject_failure("airspeed", "stuck")
    sensor.update(TICK_US)
    got()
    sensor.inject_failure("airspeed", "off")
    sensor.update(2 * TICK_US)
    msgs = got()
    assert len(msgs) == 2 and msgs[0].differential_pressure_pa == msgs[1].differential_pressure_pa
    with pytest.raises(KeyError):
        sensor.inject_failure("baro", "off")


# --- the selector -------------------------------------------------------------------------------
def rig(**values):
    params = Parameters([*ASPD_PARAMS, *FW_PARAMS])
    for k, v in values.items():
        params.set(k, v)
    bus = Bus()
    return bus, params, AirspeedSelector(bus, params)


def fly(bus, now_us, armed=True, landed=False):
    bus.publish(topics.vehicle_status, VehicleStatus(
        now_us, arming_state=ArmingState.ARMED if armed else ArmingState.DISARMED,
        vehicle_type=VEHICLE_TYPE_FIXED_WING))
    bus.publish(topics.vehicle_land_detected, VehicleLandDetected(now_us, landed=landed))


def dp_of(ias):
    return 0.5 * 1.225 * ias * ias


def pitot(bus, now_us, ias):
    bus.publish(topics.differential_pressure, DifferentialPressure(now_us, 0, 1, dp_of(ias)))


def test_ias_cas_tas_from_differential_pressure_and_baro_density():
    bus, params, sel = rig(ASPD_SCALE_1=1.1)
    p, t = 95000.0, 10.0
    bus.publish(topics.sensor_baro, SensorBaro(0, 0, 1, p, t))
    bus.publish(topics.differential_pressure, DifferentialPressure(0, 0, 1, dp_of(12.0), t))
    sel.update(0)
    out = bus.latest(topics.airspeed_validated)
    rho = p / (287.1 * (t + 273.15))
    assert out.airspeed_source == AIRSPEED_SOURCE_SENSOR_1 and out.airspeed_sensor_measurement_valid
    assert out.indicated_airspeed_m_s == pytest.approx(12.0, rel=1e-12)
    assert out.calibrated_airspeed_m_s == pytest.approx(13.2, rel=1e-12)
    assert out.true_airspeed_m_s == pytest.approx(13.2 * math.sqrt(1.225 / rho), rel=1e-12)
    assert indicated_airspeed(-dp_of(3.0)) == pytest.approx(-3.0)


def test_missing_data_disables_the_sensor_for_good_with_px4s_text():
    bus, params, sel = rig()
    log = collect(bus, topics.mavlink_log)
    bus.publish(topics.differential_pressure, DifferentialPressure(0, 0, 1, dp_of(10.0)))
    sel.update(0)
    for k in range(1, 21):
        sel.update(k * 100_000)
    out = bus.latest(topics.airspeed_validated)
    assert out.airspeed_source == AIRSPEED_SOURCE_DISABLED and math.isnan(out.calibrated_airspeed_m_s)
    assert [m.text for m in log()] == ["Airspeed sensor failure detected. Check connection and reboot."]
    for k in range(21, 200):  # data is back, ASPD_FS_T_START -1: never re-enabled
        pitot(bus, k * 100_000, 10.0 + 0.01 * k)
        sel.update(k * 100_000)
    assert bus.latest(topics.airspeed_validated).airspeed_source == AIRSPEED_SOURCE_DISABLED


def test_recovers_after_fs_t_start_when_positive():
    bus, params, sel = rig(ASPD_FS_T_START=2)
    sel.update(0)
    bus.publish(topics.differential_pressure, DifferentialPressure(0, 0, 1, dp_of(10.0)))
    sel.update(100_000)
    sel.update(1_300_000)
    assert not sel.sensor_valid
    sources = []
    for k in range(14, 60):
        pitot(bus, k * 100_000, 10.0 + 0.01 * k)
        sel.update(k * 100_000)
        sources.append(bus.latest(topics.airspeed_validated).airspeed_source)
    first = sources.index(AIRSPEED_SOURCE_SENSOR_1)
    assert 19 <= first <= 21, "valid again ASPD_FS_T_START = 2 s after the last failed check"


@pytest.mark.parametrize("flying, stuck_detected", [(True, True), (False, False)])
def test_stuck_data_in_fixed_wing_flight_fails_the_sensor(flying, stuck_detected):
    bus, params, sel = rig()
    for k in range(0, 60):
        now = k * 100_000
        fly(bus, now, landed=not flying)
        ias = 10.0 + 0.1 * k if k < 10 else 11.0
        bus.publish(topics.differential_pressure, DifferentialPressure(now, 0, 1, dp_of(ias)))
        sel.update(now)
        if k == 30:
            assert sel.sensor_valid
    assert sel.in_fixed_wing_flight == flying
    assert sel.sensor_valid != stuck_detected


def test_stuck_check_off_by_aspd_do_checks():
    bus, params, sel = rig(ASPD_DO_CHECKS=1)
    for k in range(0, 60):
        now = k * 100_000
        fly(bus, now)
        bus.publish(topics.differential_pressure, DifferentialPressure(now, 0, 1, dp_of(11.0)))
        sel.update(now)
    assert sel.sensor_valid


def test_ground_minus_wind_fallback_and_primary_zero():
    bus, params, sel = rig(ASPD_FALLBACK_GW=1)
    lpos = VehicleLocalPosition(0, v_xy_valid=True, vx=9.0, vy=12.0)
    bus.publish(topics.vehicle_local_position, lpos)
    sel.update(0)
    out = bus.latest(topics.airspeed_validated)
    assert out.airspeed_source == AIRSPEED_SOURCE_GROUND_MINUS_WIND
    assert out.true_airspeed_m_s == pytest.approx(15.0)
    assert not out.airspeed_sensor_measurement_valid
    bus2, _, sel2 = rig(ASPD_PRIMARY=0)
    bus2.publish(topics.vehicle_local_position, lpos)
    bus2.publish(topics.differential_pressure, DifferentialPressure(0, 0, 1, dp_of(10.0)))
    sel2.update(0)
    assert bus2.latest(topics.airspeed_validated).airspeed_source == AIRSPEED_SOURCE_GROUND_MINUS_WIND
    bus3, _, sel3 = rig()
    bus3.publish(topics.vehicle_local_position, lpos)
    sel3.update(0)
    assert bus3.latest(topics.airspeed_validated).airspeed_source == AIRSPEED_SOURCE_DISABLED


def test_selector_parameters_are_registered_with_px4_defaults():
    defs = {d.name: d for d in fcu_definitions()}
    assert {n: defs[n].default for n in ("ASPD_PRIMARY", "ASPD_DO_CHECKS", "ASPD_FALLBACK_GW", "ASPD_SCALE_1",
                                         "ASPD_FS_T_STOP", "ASPD_FS_T_START")} == {
        "ASPD_PRIMARY": 1, "ASPD_DO_CHECKS": 7, "ASPD_FALLBACK_GW": 0, "ASPD_SCALE_1": 1.0,
        "ASPD_FS_T_STOP": 2, "ASPD_FS_T_START": -1}


# --- VFR_HUD ------------------------------------------------------------------------------------
def vfr_airspeed_groundspeed(bus):
    payload = StreamEncoder(bus, Parameters(fcu_definitions())).vfr_hud(0)
    return struct.unpack("<ff", (payload + bytes(20))[:8])


def test_vfr_hud_airspeed_is_the_validated_calibrated_airspeed():
    bus = Bus()
    bus.publish(topics.vehicle_local_position, VehicleLocalPosition(0, vx=3.0, vy=4.0))
    assert vfr_airspeed_groundspeed(bus) == (5.0, 5.0)
    aspd = AirspeedValidated(0, 11.0, 12.5, 13.0, True, AIRSPEED_SOURCE_SENSOR_1)
    bus.publish(topics.airspeed_validated, aspd)
    assert vfr_airspeed_groundspeed(bus) == (12.5, 5.0)
    bus.publish(topics.airspeed_validated, AirspeedValidated(0))
    assert math.isnan(vfr_airspeed_groundspeed(bus)[0])


# --- in the built-in world ----------------------------------------------------------------------
@pytest.mark.parametrize("airframe, has_airspeed", [(10041, True), (4001, False)])
def test_lockstep_airframe_has_airspeed_only_as_fixed_wing(airframe, has_airspeed):
    from hil.runner import VehicleConfig
    from hil.testing.lockstep import LockstepVehicle

    with LockstepVehicle(VehicleConfig(airframe=airframe)) as v:
        v.advance(3.0)
        dp = v.topic("differential_pressure")
        out = v.topic("airspeed_validated")
        assert (dp is not None) == has_airspeed and (out is not None) == has_airspeed
        if has_airspeed:
            assert out.airspeed_source == AIRSPEED_SOURCE_SENSOR_1 and out.timestamp_us >= 2_900_000
            assert abs(out.indicated_airspeed_m_s) < 1.0
            assert v.topic("vehicle_land_detected").landed


def test_the_airplane_and_its_pitot_share_the_home_altitude():
    from hil.runner import VehicleConfig
    from hil.testing.lockstep import LockstepVehicle

    with LockstepVehicle(VehicleConfig(airframe=10041, home=(47.0, 8.0, 2000.0))) as v:
        model = v.vehicle.world.model
        assert model.config.origin_alt_amsl_m == 2000.0
        assert model.air_density == pytest.approx(1.0066, abs=2e-3)
        v.advance(0.2)
        assert v.topic("differential_pressure").temperature == pytest.approx(15.0 - 13.0, abs=1e-9)
