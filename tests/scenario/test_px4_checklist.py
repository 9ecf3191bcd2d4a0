"""The reference's "quick behaviour checklist for testers" (px4-offboard-behaviour.md §10),
item by item, against the whole vehicle over a real MAVLink link in lockstep."""

from __future__ import annotations

import struct

from fcu.msg import NavState
from tests.scenario.harness import Scenario

ACCEPTED, TEMPORARILY_REJECTED, FAILED = 0, 1, 4
OFFBOARD_CUSTOM_MODE, POSCTL_CUSTOM_MODE = 393216, 196608
MAV_CMD_SET_MESSAGE_INTERVAL = 511
HEARTBEAT_ID = 0


def last_heartbeat(s: Scenario):
    s.run(1.1)
    return s.heartbeats()[-1]


def test_checklist_items_1_to_3_5_and_6(scenario):
    s = scenario
    # 1. Disarmed, no setpoints: DO_SET_MODE(1, 6, 0) -> ACK 0; custom_mode 393216, bit 128 clear.
    assert [a.result for a in s.set_mode(6)] == [ACCEPTED]
    hb = last_heartbeat(s)
    assert hb.custom_mode == OFFBOARD_CUSTOM_MODE and not hb.base_mode & 128
    # 2. ARM -> ACK 1, "Arming denied: Resolve system health failures first".
    assert [a.result for a in s.arm()] == [TEMPORARILY_REJECTED]
    assert (2, "Arming denied: Resolve system health failures first") in s.statustexts()
    # 3. Stream position setpoints (mask 3576, frame 1) at >= 2 Hz, ARM -> ACK 0, status 4, bit 128.
    s.stream(lambda: s.position_sp(0, 0, -5.0, yaw=0.0), 1.0, rate_hz=4)
    assert [a.result for a in s.arm()] == [ACCEPTED]
    s.stream(lambda: s.position_sp(0, 0, -5.0, yaw=0.0), 1.2, rate_hz=4)
    hb = s.heartbeats()[-1]
    assert hb.base_mode & 128 and hb.system_status == 4
    s.stream(lambda: s.position_sp(0, 0, -5.0, yaw=0.0), 8.0, rate_hz=4)
    # 6. Frame 12 -> "... coordinate frame 12 unsupported", no effect.
    z = s.pos.z
    s.send(s.position_sp(5.0, 5.0, -1.0, frame=12))
    s.stream(lambda: s.position_sp(0, 0, -5.0, yaw=0.0), 1.0, rate_hz=4)
    assert (2, "SET_POSITION_TARGET_LOCAL_NED coordinate frame 12 unsupported") in s.statustexts()
    assert abs(s.pos.z - z) < 0.3 and abs(s.pos.x) < 0.3
    # 5. Stop the setpoints: ~1.0 s (+ <= 0.1 s) later "Failsafe activated", POSCTL, status 5.
    last_setpoint = s.t - 0.25  # stream() sends, then runs one period (4 Hz)
    assert s.run(1.5, until=lambda: s.status.nav_state != NavState.OFFBOARD)
    assert 1.0 <= s.t - last_setpoint <= 1.1 + 1e-6
    s.run(1.1)
    hb = s.heartbeats()[-1]
    assert hb.custom_mode == POSCTL_CUSTOM_MODE and hb.system_status == 5
    assert (2, "Failsafe activated") in s.statustexts()


def test_checklist_item_4_armed_in_hold_offboard_without_stream_is_rejected(scenario):
    s = scenario
    assert [a.result for a in s.arm()] == [ACCEPTED]
    assert s.status.nav_state == NavState.AUTO_LOITER
    assert [a.result for a in s.set_mode(6)] == [TEMPORARILY_REJECTED]


def test_checklist_item_7_param_set_typing(scenario):
    s = scenario
    before = len(s.client.of_type("PARAM_VALUE"))
    s.send(s.client.mav.param_set_encode(1, 1, b"COM_OF_LOSS_T", 1.5, 9))
    s.run(0.1)
    echo = [m for m in s.client.of_type("PARAM_VALUE")[before:] if m.param_id == "COM_OF_LOSS_T"]
    assert echo and echo[-1].param_value == 1.5
    before = len(s.client.of_type("PARAM_VALUE"))
    as_int = struct.unpack("<f", struct.pack("<i", 2))[0]
    s.send(s.client.mav.param_set_encode(1, 1, b"COM_OF_LOSS_T", as_int, 6))
    s.run(0.1)
    assert not [m for m in s.client.of_type("PARAM_VALUE")[before:] if m.param_id == "COM_OF_LOSS_T"]
    assert s.vehicle.params["COM_OF_LOSS_T"] == 1.5


def test_checklist_item_8_heartbeat_interval_cannot_be_changed(scenario):
    s = scenario
    acks = s.command(MAV_CMD_SET_MESSAGE_INTERVAL, HEARTBEAT_ID, 100000.0, 0, 0, 0, 0, 0)
    assert [a.result for a in acks] == [FAILED]


def test_checklist_item_9_force_arm_from_mavlink_still_runs_the_checks(scenario):
    s = scenario
    assert [a.result for a in s.set_mode(6)] == [ACCEPTED]
    assert [a.result for a in s.command(400, 1.0, 21196.0)] == [TEMPORARILY_REJECTED]
    assert not s.status.armed


def test_checklist_item_10_armed_on_the_ground_disarms_after_10_s(scenario):
    s = scenario
    assert [a.result for a in s.arm()] == [ACCEPTED]
    armed_at = s.status.armed_time_us / 1e6
    assert s.run(12.0, until=lambda: not s.status.armed)
    assert 10.0 <= s.t - armed_at <= 10.1 + 1e-6
    assert any("Disarmed by auto preflight disarming" in t for _, t in s.statustexts())


def test_rearming_after_an_auto_disarm_gets_a_fresh_preflight_timer(scenario):
    s = scenario
    assert [a.result for a in s.arm()] == [ACCEPTED]
    assert s.run(12.0, until=lambda: not s.status.armed)
    s.run(6.0)
    assert [a.result for a in s.arm()] == [ACCEPTED]
    armed_at = s.status.armed_time_us / 1e6
    assert not s.run(9.5, until=lambda: not s.status.armed)
    assert s.run(1.0, until=lambda: not s.status.armed)
    assert 10.0 <= s.t - armed_at <= 10.1 + 1e-6


def test_rearming_after_a_commanded_disarm_gets_a_fresh_preflight_timer(scenario):
    s = scenario
    assert [a.result for a in s.arm()] == [ACCEPTED]
    s.run(5.0)
    assert [a.result for a in s.command(400, 0.0)] == [ACCEPTED]
    s.run(6.0)
    assert [a.result for a in s.arm()] == [ACCEPTED]
    assert not s.run(9.0, until=lambda: not s.status.armed)


def test_land_is_accepted_even_without_a_position_estimate(scenario):
    s = scenario
    s.stream(lambda: s.position_sp(0, 0, -5.0, yaw=0.0), 0.5)
    assert [a.result for a in s.set_mode(6)] == [ACCEPTED]
    assert [a.result for a in s.arm()] == [ACCEPTED]
    s.stream(lambda: s.position_sp(0, 0, -5.0, yaw=0.0), 8.0)
    s.vehicle.estimator.inject_fault("position")
    s.stream(lambda: s.client.mav.set_attitude_target_encode(0, 1, 1, 0b111, [1, 0, 0, 0], 0, 0, 0, 0.5),
             0.5)
    assert [a.result for a in s.command(21)] == [ACCEPTED]
    s.run(0.3)
    assert s.status.nav_state in (NavState.AUTO_LAND, NavState.DESCEND)


def test_simulated_battery_drains_while_armed_and_is_reported(scenario):
    s = scenario
    s.run(1.0)
    assert s.client.of_type("SYS_STATUS")[-1].battery_remaining == 100
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 0.5)
    s.set_mode(6)
    s.arm()
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 12.0)
    ss = s.client.of_type("SYS_STATUS")[-1]
    assert 75 <= ss.battery_remaining <= 82  # 12 s of SIM_BAT_DRAIN = 60 s
    assert 15000 < ss.voltage_battery < 16200
    assert s.client.of_type("BATTERY_STATUS")
