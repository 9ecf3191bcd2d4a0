"""hil.sensors IMU/mag/baro/GPS models: truth + seeded noise on sensor_*; failures off/stuck."""

from __future__ import annotations

import math
import random
import statistics

import pytest

from fcu.bus import Bus
from fcu.estimator.geomag import SITL_HOME_FIELD
from fcu.msg.topics import sensor_accel, sensor_baro, sensor_gps, sensor_gyro, sensor_mag
from fcu.params import Parameters
from fcu.system_params import PARAMS as SYS_PARAMS
from hil.dynamics import Multicopter
from hil.sensors.baro import BaroSimModule, isa_altitude_m, isa_pressure_pa
from hil.sensors.gps import GpsSimModule
from hil.sensors.imu import NO_NOISE, ImuNoise, ImuSimModule
from hil.sensors.mag import MagSimModule
from hil.sensors.params import PARAMS as SENSOR_PARAMS

G = 9.80665
TICK = 2500
HOME = (47.397742, 8.545594, 488.0)


def rig(seed: int = 1):
    bus = Bus()
    params = Parameters([*SYS_PARAMS, *SENSOR_PARAMS])
    model = Multicopter()
    return bus, params, model, random.Random(seed)


def collect(bus, topic, module, n: int, period_us: int = TICK):
    sub = bus.subscribe(topic)
    out = []
    for i in range(n):
        module.update(i * period_us)
        m = sub.update()
        if m is not None:
            out.append(m)
    return out


def test_imu_at_rest_reads_minus_g_with_the_configured_noise():
    bus, params, model, rng = rig()
    imu = ImuSimModule(bus, params, model, rng)
    acc = collect(bus, sensor_accel, imu, 8000)
    assert len(acc) == 4000 and imu.rate_hz == 400.0 and imu.accel_rate_hz == 200.0  # IMU_INTEG_RATE
    zs = [m.z for m in acc]
    sigma = 0.004 * math.sqrt(200.0)  # density × √rate
    assert statistics.fmean(zs) == pytest.approx(-G, abs=0.06)  # + the bias random walk
    assert statistics.pstdev(zs) == pytest.approx(sigma, rel=0.1)
    assert acc[-1].timestamp_sample_us == acc[-1].timestamp_us == 7998 * TICK


def test_gyro_has_a_turn_on_bias_and_white_noise():
    bus, params, model, rng = rig(3)
    imu = ImuSimModule(bus, params, model, rng)
    gyr = collect(bus, sensor_gyro, imu, 4000)
    bias = imu.gyro_bias
    for axis, b in zip("xyz", bias, strict=True):
        vals = [getattr(m, axis) for m in gyr]
        assert statistics.fmean(vals) == pytest.approx(b, abs=0.001)
        assert statistics.pstdev(vals) == pytest.approx(0.0003394 * 20.0, rel=0.1)
    assert max(abs(b) for b in bias) > 1e-4  # a turn-on bias was drawn (σ 0.1 °/s)


def test_ideal_imu_reads_specific_force_and_rates_exactly():
    bus, params, model, rng = rig()
    model.rates_frd = (0.1, -0.2, 0.3)
    imu = ImuSimModule(bus, params, model, rng, NO_NOISE)
    imu.update(0)
    a, g = bus.latest(sensor_accel), bus.latest(sensor_gyro)
    assert (a.x, a.y, a.z) == pytest.approx(model.specific_force_frd())
    assert (g.x, g.y, g.z) == (0.1, -0.2, 0.3)


def test_same_seed_same_samples_other_seed_other_samples():
    def run(seed):
        bus, params, model, rng = rig(seed)
        return [(m.x, m.y, m.z) for m in collect(bus, sensor_gyro, ImuSimModule(bus, params, model, rng), 50)]
    assert run(5) == run(5) and run(5) != run(6)


@pytest.mark.parametrize("sensor, topic", [("accel", sensor_accel), ("gyro", sensor_gyro)])
def test_imu_failures_off_stuck_ok(sensor, topic):
    bus, params, model, rng = rig()
    imu = ImuSimModule(bus, params, model, rng, ImuNoise())
    sub = bus.subscribe(topic)

    def step(k: int) -> None:  # two ticks: one accel sample (200 Hz), two gyro samples
        imu.update(2 * k * TICK)
        imu.update((2 * k + 1) * TICK)

    step(0)
    first = sub.update()
    imu.inject_failure(sensor, "off")
    step(1)
    assert sub.update() is None
    imu.inject_failure(sensor, "stuck")
    step(2)
    stuck = sub.update()
    assert (stuck.x, stuck.y, stuck.z) == (first.x, first.y, first.z) and stuck.timestamp_us >= 4 * TICK
    imu.inject_failure(sensor, "ok")
    step(3)
    assert sub.update().z != first.z
    with pytest.raises(ValueError):
        imu.inject_failure(sensor, "broken")
    with pytest.raises(KeyError):
        imu.inject_failure("mag", "off")


def test_mag_is_the_home_field_rotated_into_body():
    bus, params, model, rng = rig()
    mag = MagSimModule(bus, params, model, rng, noise_gauss=(0.0, 0.0, 0.0))
    mag.update(0)
    m = bus.latest(sensor_mag)
    n, e, d = SITL_HOME_FIELD.ned()
    assert (m.x, m.y, m.z) == pytest.approx((n, e, d))
    assert math.degrees(math.atan2(e, n)) == pytest.approx(3.27)
    assert math.degrees(math.atan2(d, math.hypot(n, e))) == pytest.approx(63.15)
    model.reset(yaw=math.pi / 2)  # nose east: north is to the left (−y)
    mag.update(20_000)
    m = bus.latest(sensor_mag)
    assert (m.x, m.y, m.z) == pytest.approx((e, -n, d))


def test_mag_noise_and_rate():
    bus, params, model, rng = rig()
    mag = MagSimModule(bus, params, model, rng)
    assert mag.rate_hz == 50.0
    zs = [m.z for m in collect(bus, sensor_mag, mag, 2000, 20_000)]
    assert statistics.pstdev(zs) == pytest.approx(0.0075, rel=0.1)


def test_baro_isa_pressure_and_temperature():
    bus, params, model, rng = rig()
    baro = BaroSimModule(bus, params, model, rng, HOME[2], noise_pa=0.0)
    baro.update(0)
    b = bus.latest(sensor_baro)
    assert b.pressure == pytest.approx(isa_pressure_pa(488.0))
    assert b.pressure == pytest.approx(95598.3, abs=1.0)
    assert b.temperature == pytest.approx(15.0 - 0.0065 * 488.0)
    assert isa_altitude_m(isa_pressure_pa(1234.5)) == pytest.approx(1234.5)
    assert isa_pressure_pa(0.0) == 101325.0
    model.position_ned = (0.0, 0.0, -10.0)
    baro.update(20_000)
    assert isa_altitude_m(bus.latest(sensor_baro).pressure) == pytest.approx(498.0)


def test_baro_noise_is_one_pascal():
    bus, params, model, rng = rig()
    baro = BaroSimModule(bus, params, model, rng, HOME[2])
    ps = [m.pressure for m in collect(bus, sensor_baro, baro, 2000, 20_000)]
    assert statistics.pstdev(ps) == pytest.approx(1.0, rel=0.1)


def test_gps_fields_as_px4_sim():
    bus, params, model, rng = rig()
    gps = GpsSimModule(bus, params, model, rng, *HOME)
    assert gps.rate_hz == 10.0
    gps.update(0)
    m = bus.latest(sensor_gps)
    assert (m.fix_type, m.satellites_used, m.eph, m.epv, m.hdop, m.vdop) == (3, 10, 0.9, 1.78, 0.7, 1.1)
    assert m.vel_ned_valid and m.s_variance_m_s == 0.4
    assert m.latitude_deg == pytest.approx(HOME[0], abs=1e-6)
    assert m.longitude_deg == pytest.approx(HOME[1], abs=1e-6)
    assert m.altitude_msl_m == pytest.approx(HOME[2], abs=0.2)
    params.set("SIM_GPS_USED", 3)
    gps.update(100_000)
    m = bus.latest(sensor_gps)
    assert (m.fix_type, m.eph, m.satellites_used) == (0, 100.0, 3)


def test_gps_error_is_centimetre_level_and_correlated():
    bus, params, model, rng = rig()
    model.position_ned = (10.0, -5.0, -20.0)
    model.velocity_ned = (1.0, 2.0, -0.5)
    gps = GpsSimModule(bus, params, model, rng, *HOME)
    msgs = collect(bus, sensor_gps, gps, 3000, 100_000)
    from fcu.geo import MapProjection
    proj = MapProjection(HOME[0], HOME[1])
    errs = [proj.project(m.latitude_deg, m.longitude_deg)[0] - 10.0 for m in msgs]
    assert statistics.fmean(errs) == pytest.approx(0.0, abs=0.005)
    assert statistics.pstdev(errs) == pytest.approx(0.0246, rel=0.15)
    lag1 = statistics.correlation(errs[:-1], errs[1:])
    assert lag1 == pytest.approx(math.exp(-0.1 / 0.455), abs=0.06)
    alts = [m.altitude_msl_m - 508.0 for m in msgs]
    assert statistics.pstdev(alts) == pytest.approx(0.0369, rel=0.15)
    vns = [m.vel_n_m_s - 1.0 for m in msgs]
    assert statistics.pstdev(vns) == pytest.approx(0.0238, rel=0.15)
    assert statistics.fmean(m.vel_m_s for m in msgs) == pytest.approx(math.hypot(1.0, 2.0), abs=0.01)


def test_gps_stuck_repeats_the_fix_with_new_timestamps():
    bus, params, model, rng = rig()
    gps = GpsSimModule(bus, params, model, rng, *HOME)
    gps.update(0)
    first = bus.latest(sensor_gps)
    gps.inject_failure("gps", "stuck")
    model.position_ned = (50.0, 0.0, 0.0)
    gps.update(100_000)
    m = bus.latest(sensor_gps)
    assert (m.latitude_deg, m.timestamp_us) == (first.latitude_deg, 100_000)
    gps.inject_failure("gps", "off")
    n = bus.generation(sensor_gps)
    gps.update(200_000)
    assert bus.generation(sensor_gps) == n
