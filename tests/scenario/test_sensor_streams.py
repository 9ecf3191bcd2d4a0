"""Sensor telemetry as PX4 sends it, decoded by pymavlink over a real link, against the truth:
HIGHRES_IMU (onboard 50 Hz), SCALED_PRESSURE (1 Hz), GPS_RAW_INT (sensor_gps), SCALED_IMU (on
request only), GPS2_RAW (never: one receiver)."""

from __future__ import annotations

import math

import pytest

from hil.sensors.baro import isa_pressure_pa
from tests.scenario.harness import Scenario

G = 9.80665
HOME_ALT = 488.0


@pytest.fixture
def s():
    sc = Scenario()
    yield sc
    sc.close()


def count(s: Scenario, mtype: str) -> int:
    return len(s.client.of_type(mtype))


def test_onboard_rates(s):
    s.run(0.5)
    n0 = {m: count(s, m) for m in ("HIGHRES_IMU", "SCALED_PRESSURE", "GPS_RAW_INT", "GPS2_RAW", "SCALED_IMU")}
    s.run(4.0)
    n = {m: count(s, m) - n0[m] for m in n0}
    assert 195 <= n["HIGHRES_IMU"] <= 205  # 50 Hz
    assert 3 <= n["SCALED_PRESSURE"] <= 5  # 1 Hz
    assert 38 <= n["GPS_RAW_INT"] <= 42  # the receiver's 10 Hz
    assert n["GPS2_RAW"] == 0 and n["SCALED_IMU"] == 0


def test_highres_imu_at_rest_reads_gravity_field_and_pressure(s):
    s.run(1.0)
    m = s.client.of_type("HIGHRES_IMU")[-1]
    assert m.zacc == pytest.approx(-G, abs=0.3) and abs(m.xacc) < 0.3 and abs(m.yacc) < 0.3
    assert max(abs(m.xgyro), abs(m.ygyro), abs(m.zgyro)) < 0.05
    assert math.degrees(math.atan2(m.ymag, m.xmag)) == pytest.approx(-3.27, abs=25.0)  # noisy
    field = math.sqrt(m.xmag ** 2 + m.ymag ** 2 + m.zmag ** 2)
    assert field == pytest.approx(0.482, abs=0.1) and m.zmag > 0.3  # inclination 63° down
    assert m.abs_pressure == pytest.approx(isa_pressure_pa(HOME_ALT), abs=5.0)  # Pa, as PX4
    assert m.pressure_alt == pytest.approx(HOME_ALT, abs=0.5)
    assert m.temperature == pytest.approx(15.0 - 0.0065 * HOME_ALT, abs=0.1)
    assert m.fields_updated & 0b111111 == 0b111111
    assert abs(m.time_usec - s.vehicle.now_us) < 30_000


def test_highres_imu_mean_matches_truth_in_hover(s):
    s.run(0.5)
    for _ in range(10):
        s.send(s.position_sp(0, 0, -3.0, yaw=0.0))
        s.run(0.05)
    s.set_mode(6)
    s.arm()
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 8.0)
    before = count(s, "HIGHRES_IMU")
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 2.0)
    msgs = s.client.of_type("HIGHRES_IMU")[before:]
    assert len(msgs) >= 95
    zacc = sum(m.zacc for m in msgs) / len(msgs)
    assert zacc == pytest.approx(-G, abs=0.15)  # hover: thrust = weight
    pa = sum(m.pressure_alt for m in msgs) / len(msgs)
    assert pa == pytest.approx(HOME_ALT - s.vehicle.model.position_ned[2], abs=0.2)


def test_scaled_pressure_units(s):
    s.run(2.5)
    m = s.client.of_type("SCALED_PRESSURE")[-1]
    assert m.press_abs == pytest.approx(isa_pressure_pa(HOME_ALT) / 100.0, abs=0.05)  # hPa
    assert m.press_diff == 0.0
    assert m.temperature == pytest.approx(100 * (15.0 - 0.0065 * HOME_ALT), abs=10)  # cdegC


def test_gps_raw_int_fields_and_units(s):
    s.run(1.0)
    m = s.client.of_type("GPS_RAW_INT")[-1]
    assert (m.fix_type, m.satellites_visible) == (3, 10)
    assert m.lat == pytest.approx(473977420, abs=20) and m.lon == pytest.approx(85455940, abs=20)
    assert m.alt == pytest.approx(488000, abs=200) and m.alt_ellipsoid == pytest.approx(m.alt, abs=1)
    assert (m.eph, m.epv) == (70, 110)  # PX4 sends hdop/vdop × 100 there
    assert (m.h_acc, m.v_acc, m.vel_acc) == (900, 1780, 400)  # mm, mm, mm/s
    assert m.vel < 20


def test_gps_raw_int_follows_a_flight(s):
    s.run(0.5)
    for _ in range(10):
        s.send(s.position_sp(0, 0, -3.0, yaw=0.0))
        s.run(0.05)
    s.set_mode(6)
    s.arm()
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 5.0)
    s.stream(lambda: s.velocity_sp(3.0, 0.0, 0.0), 4.0)
    m = s.client.of_type("GPS_RAW_INT")[-1]
    x, y, z = s.vehicle.model.position_ned
    vn, ve, _ = s.vehicle.model.velocity_ned
    assert m.lat == pytest.approx(473977420 + x / 6371000.0 * 180 / math.pi * 1e7, abs=30)
    assert m.alt == pytest.approx((HOME_ALT - z) * 1000, abs=150)
    assert m.vel == pytest.approx(100 * math.hypot(vn, ve), abs=15)
    assert m.cog == pytest.approx(0, abs=300) or m.cog > 35700  # heading north


def test_gps_off_stops_gps_raw_int(s):
    s.run(1.0)
    gps = next(m for m in s.vehicle.world.sense_modules if type(m).__name__ == "GpsSimModule")
    gps.inject_failure("gps", "off")
    s.run(0.2)
    n = count(s, "GPS_RAW_INT")
    s.run(2.0)
    assert count(s, "GPS_RAW_INT") == n
    gps.inject_failure("gps", "ok")
    s.run(1.0)
    assert count(s, "GPS_RAW_INT") - n >= 9


def test_scaled_imu_on_request_and_by_interval(s):
    s.run(0.5)
    acks = s.command(512, 26)  # MAV_CMD_REQUEST_MESSAGE SCALED_IMU
    assert acks and acks[-1].result == 0
    s.run(0.1)
    m = s.client.of_type("SCALED_IMU")[-1]
    assert m.zacc == pytest.approx(-1000, abs=40)  # mG
    assert m.zmag == pytest.approx(430, abs=100)  # mgauss
    assert m.temperature == 2500  # cdegC
    acks = s.command(511, 26, 40000)  # 25 Hz
    assert acks and acks[-1].result == 0
    n = count(s, "SCALED_IMU")
    s.run(2.0)
    assert 45 <= count(s, "SCALED_IMU") - n <= 55


def test_highres_imu_interval_can_be_changed(s):
    acks = s.command(511, 105, 100000)  # HIGHRES_IMU at 10 Hz
    assert acks and acks[-1].result == 0
    n = count(s, "HIGHRES_IMU")
    s.run(2.0)
    assert 18 <= count(s, "HIGHRES_IMU") - n <= 22
