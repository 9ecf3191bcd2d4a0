"""HEARTBEAT, SYS_STATUS and the telemetry streams, read by a pymavlink peer over UDP."""

from __future__ import annotations

import math

import pytest
from mavlink_harness import Harness

from fcu.msg import topics
from fcu.msg.actuators import ActuatorMotors
from fcu.msg.commands import MavlinkLog, Severity
from fcu.msg.estimate import VehicleAttitude, VehicleGlobalPosition, VehicleLocalPosition
from fcu.msg.sensors import SensorGps
from fcu.msg.status import (
    ArmingState,
    HomePosition,
    NavState,
    VehicleControlMode,
    VehicleLandDetected,
    VehicleStatus,
)

ARMED = ArmingState.ARMED


def last(h: Harness, mtype: str):
    h.peer.poll(0.05)
    msgs = h.peer.of_type(mtype)
    assert msgs, f"no {mtype} received"
    return msgs[-1]


def heartbeat_after(h: Harness, status: VehicleStatus, control: VehicleControlMode | None = None):
    h.bus.publish(topics.vehicle_status, status)
    if control is not None:
        h.bus.publish(topics.vehicle_control_mode, control)
    h.peer.poll(0.05)
    h.peer.inbox.clear()
    h.tick(400)  # 1 s
    return last(h, "HEARTBEAT")


def test_heartbeat_before_commander_is_uninit(h):
    h.tick(1)
    hb = last(h, "HEARTBEAT")
    assert (hb.type, hb.autopilot, hb.base_mode, hb.custom_mode, hb.system_status) == (2, 12, 1, 0, 0)
    assert hb.get_srcSystem() == 1 and hb.get_srcComponent() == 1
    assert bytes(hb.get_msgbuf())[0] == 0xFD  # MAVLink 2


@pytest.mark.parametrize("nav_state, custom_mode", [
    (NavState.OFFBOARD, 393216), (NavState.AUTO_LOITER, 50593792), (NavState.POSCTL, 196608),
    (NavState.AUTO_TAKEOFF, 33816576), (NavState.AUTO_LAND, 100925440), (NavState.AUTO_RTL, 84148224),
    (NavState.ALTCTL, 131072), (NavState.STAB, 458752), (NavState.DESCEND, 100925440),
])
def test_heartbeat_custom_mode(h, nav_state, custom_mode):
    hb = heartbeat_after(h, VehicleStatus(h.now_us, nav_state=nav_state))
    assert hb.custom_mode == custom_mode


def test_heartbeat_base_mode_and_system_status(h):
    hb = heartbeat_after(h, VehicleStatus(h.now_us, nav_state=NavState.OFFBOARD))
    assert (hb.base_mode, hb.system_status) == (1, 3)
    hb = heartbeat_after(h, VehicleStatus(h.now_us, arming_state=ARMED, nav_state=NavState.OFFBOARD))
    assert (hb.base_mode, hb.system_status) == (129, 4)
    hb = heartbeat_after(h, VehicleStatus(h.now_us, arming_state=ARMED, nav_state=NavState.OFFBOARD),
                         VehicleControlMode(h.now_us, flag_control_attitude_enabled=True))
    assert hb.base_mode == 145
    hb = heartbeat_after(h, VehicleStatus(h.now_us, arming_state=ARMED, nav_state=NavState.AUTO_LOITER),
                         VehicleControlMode(h.now_us, flag_control_attitude_enabled=True))
    assert hb.base_mode == 157
    hb = heartbeat_after(h, VehicleStatus(h.now_us, arming_state=ARMED, nav_state=NavState.POSCTL,
                                          failsafe=True),
                         VehicleControlMode(h.now_us, flag_control_attitude_enabled=True,
                                            flag_control_manual_enabled=True))
    assert (hb.base_mode, hb.system_status) == (209, 5)


def test_heartbeat_is_1hz_and_mav_type_param(h):
    h.params.set("MAV_TYPE", 13)
    h.peer.poll(0.05)
    h.peer.inbox.clear()
    h.tick(400 * 5)
    hbs = h.peer.poll(0.05) and h.peer.of_type("HEARTBEAT")
    assert len(hbs) == 5
    assert hbs[-1].type == 13


def test_sys_status_gps_bits(h):
    h.bus.publish(topics.vehicle_attitude, VehicleAttitude(h.now_us))
    h.tick(400)
    s = last(h, "SYS_STATUS")
    assert s.onboard_control_sensors_present & 0x2F == 0x2F
    assert s.onboard_control_sensors_health & 0x0F == 0x0F
    assert not s.onboard_control_sensors_health & 0x20
    h.bus.publish(topics.vehicle_global_position, VehicleGlobalPosition(h.now_us, lat=47.0, lon=8.0,
                                                                        lat_lon_valid=True, alt_valid=True))
    h.tick(400)
    s = last(h, "SYS_STATUS")
    assert s.onboard_control_sensors_present & 0x20 and s.onboard_control_sensors_enabled & 0x20
    assert s.onboard_control_sensors_health & 0x20


def test_extended_sys_state_landed_state(h):
    h.tick(400)
    assert last(h, "EXTENDED_SYS_STATE").landed_state == 0
    h.bus.publish(topics.vehicle_land_detected, VehicleLandDetected(h.now_us, landed=True))
    h.tick(400)
    assert last(h, "EXTENDED_SYS_STATE").landed_state == 1
    h.bus.publish(topics.vehicle_land_detected, VehicleLandDetected(h.now_us, landed=False))
    h.tick(400)
    assert last(h, "EXTENDED_SYS_STATE").landed_state == 2
    h.bus.publish(topics.vehicle_status, VehicleStatus(h.now_us, nav_state=NavState.AUTO_TAKEOFF))
    h.tick(400)
    assert last(h, "EXTENDED_SYS_STATE").landed_state == 3
    h.bus.publish(topics.vehicle_status, VehicleStatus(h.now_us, nav_state=NavState.AUTO_LAND))
    h.tick(400)
    assert last(h, "EXTENDED_SYS_STATE").landed_state == 4


def test_position_streams(h):
    h.bus.publish(topics.vehicle_local_position, VehicleLocalPosition(
        h.now_us, xy_valid=True, z_valid=True, x=1.5, y=-2.0, z=-10.0, vx=0.5, vy=0.25, vz=-1.0,
        heading=math.pi / 2))
    h.bus.publish(topics.vehicle_global_position, VehicleGlobalPosition(
        h.now_us, lat=47.3977419, lon=8.5455938, alt=498.0, lat_lon_valid=True, alt_valid=True))
    h.bus.publish(topics.home_position, HomePosition(h.now_us, lat=47.3977, lon=8.5456, alt=488.0,
                                                     valid_alt=True, valid_hpos=True, valid_lpos=True))
    h.tick(400)
    lp = last(h, "LOCAL_POSITION_NED")
    assert (lp.x, lp.y, lp.z, lp.vx, lp.vy, lp.vz) == (1.5, -2.0, -10.0, 0.5, 0.25, -1.0)
    gp = last(h, "GLOBAL_POSITION_INT")
    assert (gp.lat, gp.lon, gp.alt, gp.relative_alt) == (473977419, 85455938, 498000, 10000)
    assert (gp.vx, gp.vy, gp.vz, gp.hdg) == (50, 25, -100, 9000)
    assert not h.peer.of_type("GPS_RAW_INT")  # PX4 sends it from sensor_gps only
    h.bus.publish(topics.sensor_gps, SensorGps(h.now_us, latitude_deg=47.3977419, longitude_deg=8.5455938,
                                               altitude_msl_m=498.0, fix_type=3, hdop=0.7,
                                               satellites_used=10))
    h.tick(40)
    gps = last(h, "GPS_RAW_INT")
    assert (gps.fix_type, gps.satellites_visible, gps.lat, gps.alt, gps.eph) == (3, 10, 473977419, 498000, 70)
    home = last(h, "HOME_POSITION")
    assert (home.latitude, home.altitude) == (473977000, 488000)
    hud = last(h, "VFR_HUD")
    assert hud.heading == 90 and hud.climb == pytest.approx(1.0)


def test_servo_output_raw_scaling(h):
    h.bus.publish(topics.actuator_motors, ActuatorMotors(h.now_us, control=(0.0, 0.5, 1.0, float("nan"))
                                                         + (float("nan"),) * 8))
    h.tick(400)
    s = last(h, "SERVO_OUTPUT_RAW")
    pwm = (s.servo1_raw, s.servo2_raw, s.servo3_raw, s.servo4_raw, s.servo5_raw)
    assert pwm == (1000, 1500, 2000, 900, 900)


def test_stream_rates_follow_profile_and_updates():
    h = Harness(("onboard", "normal"))
    try:
        for _ in range(400):  # attitude published at 400 Hz for 1 s
            h.bus.publish(topics.vehicle_attitude, VehicleAttitude(h.now_us, q=(1.0, 0.0, 0.0, 0.0)))
            h.tick(1)
        onboard, normal = (p.poll(0.1) and p.of_type("ATTITUDE") for p in h.peers)
        assert 99 <= len(onboard) <= 101
        assert 14 <= len(normal) <= 16
        assert 49 <= len(h.peers[0].of_type("ATTITUDE_QUATERNION")) <= 51
        assert not h.peers[1].of_type("ATTITUDE_QUATERNION")
        # no new attitude data: no more ATTITUDE
        for p in h.peers:
            p.inbox.clear()
        h.tick(400)
        assert not h.peers[0].poll(0.05) or not h.peers[0].of_type("ATTITUDE")
    finally:
        h.close()


def test_statustext_from_mavlink_log_on_every_link():
    h = Harness(("onboard", "normal"))
    try:
        h.bus.publish(topics.mavlink_log, MavlinkLog(h.now_us, "Failsafe activated", Severity.CRITICAL))
        long_text = "x" * 70
        h.bus.publish(topics.mavlink_log, MavlinkLog(h.now_us, long_text, Severity.INFO))
        h.tick(1)
        for p in h.peers:
            p.poll(0.05)
            texts = p.of_type("STATUSTEXT")
            assert (texts[0].severity, texts[0].text) == (2, "Failsafe activated")
            assert texts[1].id == texts[2].id != 0 and texts[1].text + texts[2].text == long_text
    finally:
        h.close()


def test_timesync_answered(h):
    out = h.send(h.peer.mav.timesync_encode(0, 123456789))
    ts = [m for m in out if m.get_type() == "TIMESYNC" and m.ts1 == 123456789]
    assert ts and ts[0].tc1 > 0


def test_nan_and_huge_topic_values_never_break_encoding(h):
    nan = float("nan")
    h.bus.publish(topics.vehicle_local_position, VehicleLocalPosition(h.now_us, x=nan, vx=1e30, heading=nan))
    h.bus.publish(topics.vehicle_global_position, VehicleGlobalPosition(
        h.now_us, lat=nan, lon=1e20, alt=-1e12, eph=nan, lat_lon_valid=True))
    h.bus.publish(topics.home_position, HomePosition(h.now_us, lat=nan, valid_hpos=True, valid_alt=True))
    h.bus.publish(topics.actuator_motors, ActuatorMotors(h.now_us, control=(2.0, -1.0) + (nan,) * 10))
    h.tick(400)
    assert h.link.stats.tx_encode_errors == 0
    gp = last(h, "GLOBAL_POSITION_INT")
    assert gp.lat == 0 and gp.lon == 2**31 - 1 and gp.hdg == 65535
    s = last(h, "SERVO_OUTPUT_RAW")
    assert (s.servo1_raw, s.servo2_raw) == (2000, 900)


def test_set_message_interval_is_per_link():
    h = Harness(("onboard", "onboard"))
    try:
        h.command_long(511, 245, 20000, peer=h.peers[0])  # EXTENDED_SYS_STATE 50 Hz on link 0 only
        assert h.links[0].stream_rate_hz("EXTENDED_SYS_STATE") == 50.0
        assert h.links[1].stream_rate_hz("EXTENDED_SYS_STATE") == 5.0
    finally:
        h.close()


def test_heartbeat_flight_termination_on_kill_or_lockdown(h):
    from fcu.msg.outputs import ActuatorArmed

    status = VehicleStatus(h.now_us, arming_state=ARMED, nav_state=NavState.POSCTL)
    assert heartbeat_after(h, status).system_status == 4
    h.bus.publish(topics.actuator_armed, ActuatorArmed(h.now_us, armed=True, kill=True))
    assert heartbeat_after(h, status).system_status == 8
    h.bus.publish(topics.actuator_armed, ActuatorArmed(h.now_us, armed=True, lockdown=True))
    assert heartbeat_after(h, status).system_status == 8
    h.bus.publish(topics.actuator_armed, ActuatorArmed(h.now_us, armed=True))
    assert heartbeat_after(h, status).system_status == 4
