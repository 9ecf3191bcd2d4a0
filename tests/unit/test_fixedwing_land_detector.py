"""PX4's fixed-wing land detector (fcu.land_detector.fixedwing) alone and inside the
land_detector module, on the real bus."""

import pytest

from fcu.bus import Bus
from fcu.land_detector.fixedwing import FixedwingLandDetector
from fcu.land_detector.module import LandDetectorModule
from fcu.land_detector.params import PARAMS as LND_PARAMS
from fcu.msg import topics
from fcu.msg.airspeed import AIRSPEED_SOURCE_SENSOR_1, AirspeedValidated
from fcu.msg.estimate import VehicleLocalPosition
from fcu.msg.outputs import ActuatorArmed
from fcu.params import Parameters

TICK = 10_000  # the module's 100 Hz


def rig(**values):
    params = Parameters(LND_PARAMS)
    for k, v in values.items():
        params.set(k, v)
    bus = Bus()
    return bus, params, FixedwingLandDetector(params, bus)


def state(bus, now, speed=0.0, vz=0.0, airspeed=None, ax=0.0):
    lpos = VehicleLocalPosition(now, xy_valid=True, z_valid=True, v_xy_valid=True, v_z_valid=True,
                                vx=speed, vz=vz, ax=ax)
    bus.publish(topics.vehicle_local_position, lpos)
    if airspeed is not None:
        bus.publish(topics.airspeed_validated,
                    AirspeedValidated(now, airspeed, airspeed, airspeed, True, AIRSPEED_SOURCE_SENSOR_1))
    return lpos


def run(bus, det, start, seconds, armed=True, **kw):
    """Returns the time (µs) of the first landed=True (None if never) and the end time."""
    first = None
    now = start
    for _ in range(round(seconds * 1e6 / TICK)):
        lpos = state(bus, now, **kw)
        if det.update(now, armed, lpos, (0.0, 0.0, 0.0)) and first is None:
            first = now
        now += TICK
    return first, now


def test_disarmed_is_landed_and_the_stages_stay_false():
    bus, _, det = rig()
    assert det.update(0, False, None, None)
    assert (det.ground_contact, det.maybe_landed, det.freefall, det.in_ground_effect) == (False,) * 4


def test_flying_at_airspeed_is_not_landed_at_once():
    bus, _, det = rig()
    run(bus, det, 0, 1.0, armed=False)
    assert det.landed
    first, t = run(bus, det, 1_000_000, 0.3, speed=12.0, airspeed=12.0, ax=12.0)
    assert det.landed, "the filtered signals need a few 50 ms cycles"
    run(bus, det, t, 0.5, speed=12.0, airspeed=12.0, ax=12.0)
    assert not det.landed, "landed -> flying takes no hysteresis (filtered acceleration above 8 m/s²)"


def test_landed_after_lndfw_trig_time_of_slow_still_flight():
    bus, _, det = rig()
    _, t = run(bus, det, 0, 1.0, speed=15.0, airspeed=15.0, ax=12.0)
    assert not det.landed
    first, _ = run(bus, det, t, 10.0, speed=0.0, airspeed=0.0)
    assert first is not None
    # the filters must first fall below the thresholds, then LNDFW_TRIG_TIME (2 s) must pass
    assert first - t >= 2_000_000
    bus, _, det = rig(LNDFW_TRIG_TIME=4.0)
    _, t = run(bus, det, 0, 1.0, speed=15.0, airspeed=15.0, ax=12.0)
    first4, _ = run(bus, det, t, 12.0, speed=0.0, airspeed=0.0)
    assert first4 - t == pytest.approx(first - t + 2_000_000, abs=60_000)


@pytest.mark.parametrize("kw, landed", [
    ({"speed": 4.0, "airspeed": 4.0}, True),     # below 5 m/s ground speed and 6 m/s airspeed
    ({"speed": 4.0}, False),                     # no airspeed: 0.7 x 5 = 3.5 m/s
    ({"speed": 2.0, "airspeed": 8.0}, False),    # airspeed above LNDFW_AIRSPD_MAX
    ({"speed": 0.0, "vz": 1.5}, False),          # sinking faster than LNDFW_VEL_Z_MAX
    ({"speed": 0.0, "ax": 9.0}, False),          # accelerating more than LNDFW_XYACC_MAX
])
def test_each_threshold(kw, landed):
    bus, _, det = rig()
    _, t = run(bus, det, 0, 1.0, speed=15.0, airspeed=15.0, ax=12.0)
    assert not det.landed
    run(bus, det, t, 30.0, **kw)
    assert det.landed == landed


def test_lost_local_position_means_landed():
    bus, _, det = rig()
    run(bus, det, 0, 1.0, speed=15.0, airspeed=15.0, ax=12.0)
    assert not det.landed
    lpos = bus.latest(topics.vehicle_local_position)
    for k in range(400):
        det.update(1_000_000 + k * TICK, True, lpos, None)
    assert det.landed


def test_in_the_land_detector_module():
    bus, params, _ = rig()
    module = LandDetectorModule(bus, params, detector=FixedwingLandDetector(params, bus))
    bus.publish(topics.actuator_armed, ActuatorArmed(0, armed=True))
    now = 0
    for _ in range(100):
        state(bus, now, speed=14.0, airspeed=14.0, ax=12.0)
        module.update(now)
        now += TICK
    assert not bus.latest(topics.vehicle_land_detected).landed
    for _ in range(1500):
        state(bus, now, speed=0.0, airspeed=0.0)
        module.update(now)
        now += TICK
    out = bus.latest(topics.vehicle_land_detected)
    assert out.landed and not out.ground_contact and not out.maybe_landed
