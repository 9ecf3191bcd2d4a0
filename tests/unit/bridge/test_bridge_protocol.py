"""Simulator protocol conversions (hil.bridge.protocol), URL parsing and the link's time mapping."""

from __future__ import annotations

import math

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from drivers.url import BadDriverOption
from hil.bridge.link import MAX_STEP_US, REBASE_AFTER, SimulatorLink
from hil.bridge.protocol import (
    ACCEL,
    BARO,
    DIFF_PRESS,
    GYRO,
    MAG,
    Decoder,
    channel_functions,
    controls_from_outputs,
    mode_flags,
)
from hil.bridge.url import SimulatorURL

NAN = float("nan")
mav = mavlink2.MAVLink(None, 1, 51)
ALL = ACCEL | GYRO | MAG | BARO | DIFF_PRESS


def sensor(t=4000, fields=ALL, acc=(0.1, -0.2, -9.8), gyro=(0.01, 0.02, -0.03), mag=(0.2, 0.01, 0.4),
           p_hpa=954.61, dp_hpa=0.5, temp=21.5, sid=0):
    return mavlink2.MAVLink_hil_sensor_message(t, *acc, *gyro, *mag, p_hpa, dp_hpa, 488.0, temp, fields, sid)


def topics(pairs):
    return {name: msg for name, msg in pairs}


def test_hil_sensor_all_fields_si_units_frd() -> None:
    out = topics(Decoder().sensor_messages(sensor(), 5000, 4000))
    acc, gyr, mag, baro, dp = (out[k] for k in ("sensor_accel", "sensor_gyro", "sensor_mag", "sensor_baro",
                                                "differential_pressure"))
    assert (acc.x, acc.y, acc.z) == pytest.approx((0.1, -0.2, -9.8))
    assert (gyr.x, gyr.y, gyr.z) == pytest.approx((0.01, 0.02, -0.03))
    assert (mag.x, mag.y, mag.z) == pytest.approx((0.2, 0.01, 0.4))
    assert baro.pressure == pytest.approx(95461.0)  # hPa -> Pa
    assert baro.temperature == pytest.approx(21.5)
    assert dp.differential_pressure_pa == pytest.approx(50.0)
    assert acc.timestamp_us == 5000 and acc.timestamp_sample_us == 4000
    assert acc.temperature == pytest.approx(21.5)  # temperature from the BARO group, as PX4
    assert out["vehicle_angular_velocity_groundtruth"].xyz == pytest.approx((0.01, 0.02, -0.03))


@pytest.mark.parametrize("fields, expected", [
    (ACCEL | GYRO, {"sensor_accel", "sensor_gyro"}),
    (ACCEL | MAG, {"sensor_accel", "sensor_mag"}),
    (BARO, {"sensor_baro"}),
    (BARO & ~(1 << 11), set()),  # pressure_alt bit missing: PX4 needs the whole group
    (0b11, set()),  # only accel x/y: not the whole group
    (DIFF_PRESS, {"differential_pressure"}),
])
def test_fields_updated_is_honoured(fields, expected) -> None:
    names = {n for n, _ in Decoder().sensor_messages(sensor(fields=fields), 1, 1)}
    names.discard("vehicle_angular_velocity_groundtruth")
    assert names == expected


def test_temperature_only_updated_with_baro() -> None:
    d = Decoder()
    d.sensor_messages(sensor(fields=ALL, temp=30.0), 1, 1)
    out = topics(d.sensor_messages(sensor(fields=ACCEL, temp=99.0), 2, 2))
    assert out["sensor_accel"].temperature == pytest.approx(30.0)


def test_nan_fields_drop_only_their_group() -> None:
    d = Decoder()
    out = topics(d.sensor_messages(sensor(acc=(NAN, 0.0, -9.8), p_hpa=NAN), 1, 1))
    assert "sensor_accel" not in out and "sensor_baro" not in out
    assert {"sensor_gyro", "sensor_mag", "differential_pressure"} <= set(out)
    assert d.rejected == {"accel": 1, "baro": 1}


def test_sensor_id_other_than_zero_is_counted_not_published() -> None:
    d = Decoder()
    assert d.sensor_messages(sensor(sid=1), 1, 1) == []
    assert d.ignored_ids == 1


def gps(**kw):
    f = dict(time_usec=1_700_000_000_000_000, fix_type=3, lat=473977420, lon=85455940, alt=488123, eph=120,
             epv=250, vel=354, vn=300, ve=-200, vd=-50, cog=27000, satellites_visible=11, id=0, yaw=0)
    f.update(kw)
    return mavlink2.MAVLink_hil_gps_message(**f)


def test_hil_gps_units() -> None:
    g = Decoder().gps_messages(gps(), 10, 9)[0][1]
    assert (g.latitude_deg, g.longitude_deg) == pytest.approx((47.397742, 8.545594))
    assert g.altitude_msl_m == pytest.approx(488.123)
    assert (g.eph, g.epv) == pytest.approx((1.2, 2.5))
    assert (g.vel_n_m_s, g.vel_e_m_s, g.vel_d_m_s, g.vel_m_s) == pytest.approx((3.0, -2.0, -0.5, 3.54))
    assert g.cog_rad == pytest.approx(-math.pi / 2)  # 270° wrapped to (-pi, pi]
    assert g.fix_type == 3 and g.satellites_used == 11 and g.vel_ned_valid
    assert g.time_utc_usec == 1_700_000_000_000_000


def test_hil_gps_unknown_values() -> None:
    g = Decoder().gps_messages(gps(eph=65535, epv=65535, vel=65535, cog=65535), 1, 1)[0][1]
    assert math.isnan(g.eph) and math.isnan(g.epv) and math.isnan(g.cog_rad)
    assert g.vel_m_s == pytest.approx(math.hypot(3.0, -2.0))


def state(lat=473977420, lon=85455940, alt=488000, q=(1.0, 0.0, 0.0, 0.0), v=(0, 0, 0)):
    return mavlink2.MAVLink_hil_state_quaternion_message(1, q, 0.5, 0.6, 0.7, lat, lon, alt, *v,
                                                         0, 0, 0, 0, -1000)


def test_groundtruth_local_ned_around_first_position() -> None:
    d = Decoder()
    d.groundtruth_messages(state(), 1, 1)
    out = topics(d.groundtruth_messages(state(lat=473977420 + 900, alt=491000, v=(100, -50, -20)), 2, 2))
    lp = out["vehicle_local_position_groundtruth"]
    assert lp.x == pytest.approx(10.0, abs=0.05) and lp.y == pytest.approx(0.0, abs=1e-6)
    assert lp.z == pytest.approx(-3.0) and lp.dist_bottom == pytest.approx(3.0)
    assert (lp.vx, lp.vy, lp.vz) == pytest.approx((1.0, -0.5, -0.2))
    assert (lp.ref_lat, lp.ref_lon, lp.ref_alt) == pytest.approx((47.397742, 8.545594, 488.0))
    assert out["vehicle_global_position_groundtruth"].alt == pytest.approx(491.0)
    # no gyro yet: HIL_STATE_QUATERNION's rates are used
    assert out["vehicle_angular_velocity_groundtruth"].xyz == pytest.approx((0.5, 0.6, 0.7))


def test_groundtruth_rates_come_from_the_gyro_once_it_arrives() -> None:
    d = Decoder()
    d.sensor_messages(sensor(), 1, 1)
    names = [n for n, _ in d.groundtruth_messages(state(), 2, 2)]
    assert "vehicle_angular_velocity_groundtruth" not in names


def test_groundtruth_kinematic_acceleration_from_the_imu() -> None:
    d = Decoder()
    d.sensor_messages(sensor(acc=(0.0, 0.0, -9.80665 - 1.0)), 1, 1)  # level, 1 m/s² up
    lp = topics(d.groundtruth_messages(state(), 2, 2))["vehicle_local_position_groundtruth"]
    assert (lp.ax, lp.ay, lp.az) == pytest.approx((0.0, 0.0, -1.0))
    # yawed 90°: body x force 1 m/s² is east
    d.sensor_messages(sensor(acc=(1.0, 0.0, -9.80665)), 3, 3)
    c = math.sqrt(0.5)
    lp = topics(d.groundtruth_messages(state(q=(c, 0.0, 0.0, c)), 4, 4))["vehicle_local_position_groundtruth"]
    assert (lp.ax, lp.ay, lp.az) == pytest.approx((0.0, 1.0, 0.0), abs=1e-9)
    assert lp.heading == pytest.approx(math.pi / 2)


def test_groundtruth_rejects_a_bad_quaternion() -> None:
    d = Decoder()
    assert d.groundtruth_messages(state(q=(NAN, 0.0, 0.0, 0.0)), 1, 1) == []
    assert d.groundtruth_messages(state(q=(0.0, 0.0, 0.0, 0.0)), 1, 1) == []
    assert d.rejected["hil_state_quaternion"] == 2


def test_distance_and_flow() -> None:
    dist = mavlink2.MAVLink_distance_sensor_message(1, 10, 4000, 325, 0, 0, 25, 4, 0.0, 0.0, [0.0] * 4, 0)
    m = Decoder().distance_messages(dist, 1, 1)[0][1]
    assert (m.min_distance, m.max_distance, m.current_distance) == pytest.approx((0.1, 40.0, 3.25))
    assert m.variance == pytest.approx(4e-4) and m.signal_quality == -1 and m.orientation == 25
    flow = mavlink2.MAVLink_hil_optical_flow_message(1, 0, 10000, 0.01, -0.02, NAN, 0.0, 0.0, 0, 200, 0, -1.0)
    f = Decoder().optical_flow_messages(flow, 1, 1)[0][1]
    assert f.pixel_flow == pytest.approx((0.01, -0.02)) and f.quality == 200
    assert math.isnan(f.delta_angle[0]) and math.isnan(f.distance_m)


# -- HIL_ACTUATOR_CONTROLS --------------------------------------------------------------------

def test_default_channels_motors_then_servos() -> None:
    assert channel_functions([0] * 8, 4, 2)[:7] == (101, 102, 103, 104, 201, 202, 0)
    assert channel_functions([0] * 8, 6)[:6] == (101, 102, 103, 104, 105, 106)
    assert channel_functions([103, 0, 101, 201], 4)[:4] == (103, 0, 101, 201)  # PWM_MAIN_FUNCn as set
    assert len(channel_functions([0] * 8, 4)) == 16


def test_controls_from_outputs() -> None:
    funcs = channel_functions([0] * 8, 4, 1)
    motors = (0.5, NAN, -0.2, 1.3) + (NAN,) * 8
    servos = (-1.5,) + (NAN,) * 14
    c = controls_from_outputs(funcs, motors, 0, servos, True)
    assert c[:5] == pytest.approx((0.5, 0.0, 0.0, 1.0, -1.0)) and c[5:] == (0.0,) * 11
    rev = controls_from_outputs(funcs, motors, 0b0100, servos, True)
    assert rev[2] == pytest.approx(-0.2)  # reversible motor keeps its sign
    assert controls_from_outputs(funcs, motors, 0, servos, False) == (0.0,) * 16
    curved = controls_from_outputs(funcs, (0.25,) * 12, 0, None, True, thr_mdl_fac=1.0)
    assert curved[0] == pytest.approx(0.5)  # rel. thrust 0.25 -> sqrt with THR_MDL_FAC 1


def test_mode_flags() -> None:
    assert mode_flags(False) == 1 and mode_flags(True) == 129


# -- URLs -------------------------------------------------------------------------------------

def test_urls() -> None:
    u = SimulatorURL.parse("tcp://localhost:4560")
    assert (u.scheme, u.address, u.lockstep, u.timeout_s) == ("tcp", "localhost:4560", True, 1.0)
    u = SimulatorURL.parse("tcpin://0.0.0.0:4561?lockstep=0&timeout=0.5")
    assert (u.scheme, u.lockstep, u.timeout_s) == ("tcpin", False, 0.5)
    assert SimulatorURL.parse("udp://:14560").scheme == "udp"
    assert SimulatorURL.parse("tcp://10.0.0.2").address == "10.0.0.2:4560"
    assert SimulatorURL.parse("tcp://10.0.0.2", instance=2).address == "10.0.0.2:4562"
    assert SimulatorURL.parse("tcp://10.0.0.2:5000", instance=2).address == "10.0.0.2:5000"
    for bad in ("serial:///dev/ttyACM0", "tcp://h:1?speed=2", "tcp://h:1?lockstep=maybe", "nothing",
                "tcp://h:1?timeout=0"):
        with pytest.raises(BadDriverOption):
            SimulatorURL.parse(bad)


# -- time mapping -----------------------------------------------------------------------------

class _NoConnection:
    description = "test"
    generation = 0
    connected = True

    def read(self) -> bytes:
        return b""

    def write(self, data: bytes) -> bool:
        return True

    def wait(self, timeout_s: float) -> None:
        pass

    def close(self) -> None:
        pass


def test_time_mapping_offset_backwards_and_jumps() -> None:
    link = SimulatorLink(SimulatorURL.parse("tcp://127.0.0.1:1"), connection=_NoConnection())
    m = link._map_time
    assert m(5_000_000_000, 0) == 0  # first sample maps to the clock's time, whatever the epoch
    assert m(5_000_004_000, 0) == 4000
    assert m(5_000_002_000, 0) is None  # backwards: dropped
    assert link.stats.time_backwards == 1
    assert m(5_000_008_000, 0) == 8000
    assert m(5_000_008_000 + MAX_STEP_US + 1, 0) == 12000  # jump: re-based to one step
    assert link.stats.time_jumps == 1
    assert m(5_000_008_000 + MAX_STEP_US + 4001, 0) == 16000
    # a simulator whose clock restarted: after REBASE_AFTER samples time moves on
    results = [m(1000 + 4000 * i, 0) for i in range(REBASE_AFTER)]
    assert results[:-1] == [None] * (REBASE_AFTER - 1) and results[-1] == 20000
    assert m(1000 + 4000 * REBASE_AFTER, 0) == 24000
