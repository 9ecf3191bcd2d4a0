"""Issue 3 item 2/3 must-shows: Offboard entry ACKs, offboard loss per COM_OBL_RC_ACT 0–7, the
availability fallback chain on estimate loss, GCS loss, return to Offboard, RTL / Land /
Descend — whole vehicle in lockstep, spoken over a real MAVLink link.

Numbers are PX4's (``/work/shared/reference/px4-offboard-behaviour.md``): MAV_RESULT ACCEPTED 0 /
TEMPORARILY_REJECTED 1, HEARTBEAT custom_mode = main << 16 | sub << 24, system_status ACTIVE 4 /
CRITICAL 5 while a failsafe is active / STANDBY 3 / FLIGHT_TERMINATION 8, STATUSTEXT CRITICAL (2)
"Failsafe activated".
"""

from __future__ import annotations

import math

import pytest

from fcu.msg import NavState
from fcu.msg.topics import trajectory_setpoint, vehicle_attitude
from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario

OFFBOARD = 6 << 16
POSCTL = 3 << 16
ALTCTL = 2 << 16
STAB = 7 << 16
HOLD = (4 << 16) | (3 << 24)
RTL = (4 << 16) | (5 << 24)
LAND = (4 << 16) | (6 << 24)
MANUAL = 1 << 16
MAV_STATE_STANDBY, MAV_STATE_ACTIVE, MAV_STATE_CRITICAL, MAV_STATE_TERMINATION = 3, 4, 5, 8
ACCEPTED, TEMPORARILY_REJECTED = 0, 1
CRITICAL, INFO = 2, 6
CMD_NAV_RETURN_TO_LAUNCH, CMD_NAV_LAND = 20, 21
LOSS_T = 1.0
CHECK_PERIOD = 0.1
TICK = 0.0025


def make(**params) -> Scenario:
    # SIH physics (airframe 10040): the failsafe logic is checked against a vehicle whose
    # hover thrust is MPC_THR_HOVER, so Stabilized with centred sticks holds altitude.
    return Scenario(VehicleConfig(airframe=10040, params=params))


@pytest.fixture
def opened():
    made: list[Scenario] = []

    def open_(**params) -> Scenario:
        s = make(**params)
        made.append(s)
        return s

    yield open_
    for s in made:
        s.close()


def heartbeat(s: Scenario):
    s.run(1.05)
    return s.heartbeats()[-1]


def fly_offboard(s: Scenario, z: float = -3.0, seconds: float = 4.0, make_sp=None) -> float:
    """Stream, switch to Offboard, arm, climb to ``z``; returns the time of the last setpoint."""
    sp = make_sp or (lambda: s.position_sp(0, 0, z, yaw=0.0))
    s.stream(sp, 0.5)
    assert [a.result for a in s.set_mode(6)] == [ACCEPTED]
    s.send(sp())
    assert [a.result for a in s.arm()] == [ACCEPTED]
    s.stream(sp, seconds)
    s.send(sp())
    t_last = s.t
    assert s.status.nav_state == NavState.OFFBOARD and s.status.armed
    return t_last


def run_until_mode_leaves(s: Scenario, nav_state: int, seconds: float = 3.0) -> float:
    assert s.run(seconds, until=lambda: s.status.nav_state != nav_state), "mode never changed"
    return s.t


# --- entering Offboard ---------------------------------------------------------------------------


def test_offboard_disarmed_without_stream_is_accepted(opened):
    s = opened()
    assert [a.result for a in s.set_mode(6)] == [ACCEPTED]
    hb = heartbeat(s)
    assert hb.custom_mode == OFFBOARD and not hb.base_mode & 128
    assert hb.system_status == MAV_STATE_STANDBY


def test_offboard_while_armed_without_stream_is_temporarily_rejected(opened):
    s = opened()
    assert [a.result for a in s.arm()] == [ACCEPTED]  # boots in Hold, which can arm
    assert [a.result for a in s.set_mode(6)] == [TEMPORARILY_REJECTED]
    hb = heartbeat(s)
    assert hb.custom_mode == HOLD and hb.base_mode & 128
    assert (CRITICAL, "Switching to Offboard is currently not available") in s.statustexts()


# --- offboard loss ----------------------------------------------------------------------------------

# COM_OBL_RC_ACT → (nav_state, HEARTBEAT custom_mode, armed afterwards, system_status)
OBL_CASES = {
    0: (NavState.POSCTL, POSCTL, True, MAV_STATE_CRITICAL),
    1: (NavState.ALTCTL, ALTCTL, True, MAV_STATE_CRITICAL),
    2: (NavState.STAB, STAB, True, MAV_STATE_CRITICAL),
    3: (NavState.AUTO_RTL, RTL, True, MAV_STATE_CRITICAL),
    4: (NavState.AUTO_LAND, LAND, True, MAV_STATE_CRITICAL),
    5: (NavState.AUTO_LOITER, HOLD, True, MAV_STATE_CRITICAL),
    6: (NavState.TERMINATION, MANUAL, True, MAV_STATE_TERMINATION),
    7: (NavState.OFFBOARD, OFFBOARD, False, MAV_STATE_STANDBY),
}


@pytest.mark.parametrize("action", sorted(OBL_CASES))
def test_stream_loss_falls_back_per_com_obl_rc_act(opened, action):
    nav, custom_mode, armed, system_status = OBL_CASES[action]
    s = opened(COM_OBL_RC_ACT=action)
    t_last = fly_offboard(s)
    if action == 7:
        assert s.run(3.0, until=lambda: not s.status.armed)
    else:
        run_until_mode_leaves(s, NavState.OFFBOARD)
    dt = s.t - t_last
    assert LOSS_T <= dt <= LOSS_T + CHECK_PERIOD + TICK, dt
    assert s.status.nav_state == nav and s.status.armed == armed
    if action == 7:
        assert s.status.latest_disarming_reason == 15  # failsafe, forced in the air
        assert (INFO, "Disarmed by failsafe") in s.statustexts()
    else:
        assert (CRITICAL, "Failsafe activated") in s.statustexts()
    at_switch = (s.pos.x, s.pos.y, s.pos.z)
    s.run(1.5)
    hb = s.heartbeats()[-1]
    assert hb.custom_mode == custom_mode
    assert bool(hb.base_mode & 128) == armed
    assert hb.system_status == system_status
    p = (s.pos.x, s.pos.y, s.pos.z)
    if action in (0, 1, 5):  # Position / Altitude / Hold without sticks: stay put
        assert math.dist(p, at_switch) < 0.4, (p, at_switch)
    elif action == 2:  # Stabilized, centred sticks: level at hover thrust
        roll, pitch = tilt(s)
        assert abs(roll) < 2.0 and abs(pitch) < 2.0 and abs(s.pos.vz) < 0.5
    elif action == 3:  # Return, already over home (RTL cone: no climb): lands at home
        assert s.pos.z > at_switch[2] + 0.5 and math.hypot(s.pos.x, s.pos.y) < 0.5
        assert (INFO, "RTL: land at destination") in s.statustexts()
    elif action == 4:  # Land: descends in place
        assert s.pos.vz > 0.3 and math.dist(p[:2], at_switch[:2]) < 0.3


def tilt(s: Scenario) -> tuple[float, float]:
    """(roll, pitch) in degrees from the attitude estimate."""
    w, x, y, z = s.vehicle.bus.latest(vehicle_attitude).q
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    return math.degrees(roll), math.degrees(pitch)


def test_termination_is_latched(opened):
    s = opened(COM_OBL_RC_ACT=6)
    fly_offboard(s)
    run_until_mode_leaves(s, NavState.OFFBOARD)
    assert s.status.nav_state == NavState.TERMINATION
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 1.0)  # the stream comes back
    assert s.status.nav_state == NavState.TERMINATION
    assert [a.result for a in s.set_mode(6)] == [TEMPORARILY_REJECTED]
    assert [a.result for a in s.set_mode(4, 3)] == [TEMPORARILY_REJECTED]
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 6.0)  # lockdown: disarmed after 5 s
    assert not s.status.armed and s.status.nav_state == NavState.TERMINATION
    assert s.heartbeats()[-1].system_status == MAV_STATE_TERMINATION


def test_stream_resumes_returns_to_offboard(opened):
    s = opened()
    fly_offboard(s)
    run_until_mode_leaves(s, NavState.OFFBOARD)
    assert s.status.nav_state == NavState.POSCTL and s.status.failsafe
    assert s.status.nav_state_user_intention == NavState.OFFBOARD
    s.run(1.0)
    s.send(s.position_sp(2.0, 0, -3.0, yaw=0.0))
    assert s.run(CHECK_PERIOD + 2 * TICK, until=lambda: s.status.nav_state == NavState.OFFBOARD)
    s.stream(lambda: s.position_sp(2.0, 0, -3.0, yaw=0.0), 3.0)
    assert s.status.nav_state == NavState.OFFBOARD and not s.status.failsafe
    hb = s.heartbeats()[-1]
    assert hb.custom_mode == OFFBOARD and hb.system_status == MAV_STATE_ACTIVE
    assert abs(s.pos.x - 2.0) < 0.5


def test_user_mode_change_during_fallback_is_kept(opened):
    s = opened()
    fly_offboard(s)
    run_until_mode_leaves(s, NavState.OFFBOARD)
    assert [a.result for a in s.set_mode(4, 3)] == [ACCEPTED]  # Hold
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 1.0)
    assert s.status.nav_state == NavState.AUTO_LOITER and not s.status.failsafe


# --- estimate loss: signal lost, availability chain ------------------------------------------------


def test_gps_loss_in_offboard_position_control_falls_to_altitude(opened):
    """Position setpoints need a local position: GPS loss = offboard signal lost (at the next
    10 Hz check, not after COM_OF_LOSS_T); the COM_OBL_RC_ACT 0 target Position cannot run
    without horizontal position, so the chain picks Altitude."""
    s = opened()
    fly_offboard(s)
    t_fault = s.t
    s.vehicle.estimator.inject_fault("gps", True, s.vehicle.now_us)
    assert s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 1.0,
                    until=lambda: s.status.nav_state != NavState.OFFBOARD)
    assert s.t - t_fault <= CHECK_PERIOD + 0.02
    assert s.status.nav_state == NavState.ALTCTL and s.status.failsafe
    z_entry = s.pos.z
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 2.0)
    assert abs(s.pos.z - z_entry) < 0.5 and s.pos.z < -0.5  # altitude is held
    hb = s.heartbeats()[-1]
    assert hb.custom_mode == ALTCTL and hb.system_status == MAV_STATE_CRITICAL


@pytest.mark.parametrize(
    "action, fault, nav",
    [
        (0, "gps", NavState.ALTCTL),  # Position ✗ → Altitude
        (0, "position", NavState.STAB),  # Position ✗ → Altitude ✗ → Stabilized
        (5, "gps", NavState.DESCEND),  # Hold ✗ (global) → RTL ✗ → Land ✗ (local xy) → Descend
        (3, "gps", NavState.DESCEND),  # RTL ✗ → Land ✗ → Descend
        (4, "position", NavState.DESCEND),  # Land ✗ → Descend
        (4, "height", NavState.OFFBOARD),  # position setpoints need only x/y: signal stays valid
    ],
)
def test_availability_chain_after_estimate_loss(opened, action, fault, nav):
    s = opened(COM_OBL_RC_ACT=action)
    fly_offboard(s, seconds=2.0)
    s.vehicle.estimator.inject_fault(fault, True, s.vehicle.now_us)
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 0.3)
    assert s.status.nav_state == nav and s.status.armed
    assert s.status.failsafe == (nav != NavState.OFFBOARD)


def test_gps_loss_with_velocity_setpoints_is_signal_loss(opened):
    s = opened()
    fly_offboard(s)
    s.vehicle.estimator.inject_fault("gps", True, s.vehicle.now_us)
    s.stream(lambda: s.velocity_sp(0, 0, 0), 0.5)
    assert s.status.nav_state == NavState.ALTCTL


def test_attitude_setpoints_survive_gps_loss(opened):
    """Attitude setpoints need no position: the offboard signal stays valid."""
    s = opened()
    fly_offboard(s)
    q = [1.0, 0.0, 0.0, 0.0]

    def att():
        return s.client.mav.set_attitude_target_encode(0, 1, 1, 0b111, q, 0, 0, 0, 0.5)

    s.stream(att, 0.3)
    s.vehicle.estimator.inject_fault("gps", True, s.vehicle.now_us)
    s.stream(att, 1.0)
    assert s.status.nav_state == NavState.OFFBOARD and not s.status.failsafe


def test_gps_regained_returns_to_offboard(opened):
    s = opened()
    fly_offboard(s)
    s.vehicle.estimator.inject_fault("gps", True, s.vehicle.now_us)
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 0.5)
    assert s.status.nav_state == NavState.ALTCTL
    s.vehicle.estimator.inject_fault("gps", False)
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 0.5)
    assert s.status.nav_state == NavState.OFFBOARD and not s.status.failsafe


# --- GCS link loss ---------------------------------------------------------------------------------


def test_gcs_loss_with_nav_dll_act_2_returns_after_com_dl_loss_t(opened):
    """The GCS counts as present while its HEARTBEAT is < 2.5 s old (telemetry_status, 1 Hz);
    COM_DL_LOSS_T after the last telemetry_status that saw it the link is lost: "Connection to
    ground station lost", then RTL (COM_FAIL_ACT_T = 0: no Hold first)."""
    s = opened(NAV_DLL_ACT=2, COM_DL_LOSS_T=5, COM_FAIL_ACT_T=0.0)
    hb = s.client.mav.heartbeat_encode(6, 8, 0, 0, 0, 4)
    sp = lambda: s.position_sp(0, 0, -3.0, yaw=0.0)  # noqa: E731
    s.stream(sp, 0.5)
    assert [a.result for a in s.set_mode(6)] == [ACCEPTED]
    assert [a.result for a in s.arm()] == [ACCEPTED]
    for _ in range(3):
        s.send(hb)
        s.stream(sp, 1.0)
    t_last_hb = s.t - 1.0
    assert s.stream(sp, 12.0, until=lambda: s.status.nav_state != NavState.OFFBOARD)
    dt = s.t - t_last_hb
    assert 5.0 < dt <= 5.0 + 2.5 + 1.0 + CHECK_PERIOD, dt
    assert s.status.nav_state == NavState.AUTO_RTL and s.status.gcs_connection_lost
    texts = s.statustexts()
    assert (INFO, "Connection to ground station lost") in texts
    assert (CRITICAL, "Failsafe activated") in texts
    s.send(hb)
    s.stream(sp, 1.5)
    assert not s.status.gcs_connection_lost
    assert (INFO, "GCS connection regained") in s.statustexts()
    assert s.status.nav_state == NavState.AUTO_RTL  # RTL stays until a mode change


def test_gcs_loss_holds_for_com_fail_act_t_then_returns(opened):
    """Default COM_FAIL_ACT_T (5 s): GCS loss first shows AUTO.LOITER, then AUTO.RTL."""
    s = opened(NAV_DLL_ACT=2, COM_DL_LOSS_T=5)
    sp = lambda: s.position_sp(0, 0, -3.0, yaw=0.0)  # noqa: E731
    fly_offboard(s, seconds=0.5)
    assert s.stream(sp, 10.0, until=lambda: s.status.nav_state != NavState.OFFBOARD)
    assert s.status.nav_state == NavState.AUTO_LOITER and s.status.failsafe
    t_hold = s.t
    assert (CRITICAL, "Failsafe activated: entering Hold for 5 seconds") in s.statustexts()
    s.stream(sp, 1.2)
    assert s.heartbeats()[-1].custom_mode == HOLD
    assert s.stream(sp, 5.0, until=lambda: s.status.nav_state == NavState.AUTO_RTL)
    assert 5.0 - CHECK_PERIOD <= s.t - t_hold <= 5.0 + CHECK_PERIOD


def test_gcs_loss_is_ignored_when_nav_dll_act_is_0(opened):
    s = opened(COM_DL_LOSS_T=5)
    hb = s.client.mav.heartbeat_encode(6, 8, 0, 0, 0, 4)
    fly_offboard(s, seconds=0.5)
    s.send(hb)
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 9.0)
    assert s.status.nav_state == NavState.OFFBOARD and s.status.gcs_connection_lost


@pytest.mark.parametrize("nav_dll_act, result", [(0, ACCEPTED), (2, TEMPORARILY_REJECTED)])
def test_arming_needs_a_gcs_only_when_nav_dll_act_is_set(opened, nav_dll_act, result):
    s = opened(NAV_DLL_ACT=nav_dll_act, COM_DL_LOSS_T=5)
    s.run(8.0)  # the harness' boot HEARTBEAT is the last one: the GCS is lost after ~7.5 s
    assert s.status.gcs_connection_lost
    assert [a.result for a in s.arm()] == [result]
    if result == TEMPORARILY_REJECTED:
        assert (CRITICAL, "Arming denied: Resolve system health failures first") in s.statustexts()


# --- RTL, Land, Descend ------------------------------------------------------------------------------


def test_rtl_climbs_flies_home_lands_and_disarms(opened):
    s = opened(RTL_RETURN_ALT=6.0, RTL_DESCEND_ALT=3.0)
    fly_offboard(s, make_sp=lambda: s.position_sp(6.0, 3.0, -2.0, yaw=0.0), seconds=8.0)
    assert math.dist((s.pos.x, s.pos.y), (6.0, 3.0)) < 1.0
    acks = s.command(CMD_NAV_RETURN_TO_LAUNCH)
    assert [a.result for a in acks] == [ACCEPTED]
    top = [s.pos.z]

    def track():
        top[0] = min(top[0], s.pos.z)
        return not s.status.armed

    assert s.run(30.0, until=track), "never disarmed"
    assert -6.5 < top[0] < -5.5  # climbed to RTL_RETURN_ALT first
    assert math.hypot(s.pos.x, s.pos.y) < 0.5 and abs(s.pos.z) < 0.1
    texts = [t for _, t in s.statustexts()]
    assert "Returning to launch" in texts and "RTL: land at destination" in texts
    assert "Disarmed by landing" in texts


def test_land_command_lands_in_place_and_disarms(opened):
    s = opened()
    fly_offboard(s, make_sp=lambda: s.position_sp(3.0, 0.0, -3.0, yaw=0.0), seconds=4.0)
    assert [a.result for a in s.command(CMD_NAV_LAND)] == [ACCEPTED]
    assert s.status.nav_state == NavState.AUTO_LAND
    x_entry = s.pos.x
    assert s.run(15.0, until=lambda: not s.status.armed)
    assert abs(s.pos.x - x_entry) < 0.3 and abs(s.pos.z) < 0.1
    texts = [t for _, t in s.statustexts()]
    assert "Landing at current position" in texts and "Disarmed by landing" in texts


def test_land_without_horizontal_position_becomes_descend_and_lands(opened):
    """COM_OBL_RC_ACT 4 (Land) after GPS loss: Land needs a horizontal position, so the chain
    gives Descend (HEARTBEAT shows it as AUTO.LAND), which sinks level at MPC_LAND_SPEED, lands
    and disarms."""
    s = opened(COM_OBL_RC_ACT=4)
    fly_offboard(s, z=-2.0)
    s.vehicle.estimator.inject_fault("gps", True, s.vehicle.now_us)
    s.run(0.3)
    assert s.status.nav_state == NavState.DESCEND and s.status.failsafe
    n = len(s.heartbeats())
    s.run(1.0)
    assert s.heartbeats()[n].custom_mode == LAND
    assert s.run(10.0, until=lambda: not s.status.armed)
    assert "Disarmed by landing" in [t for _, t in s.statustexts()]


def test_no_position_at_all_with_land_action_descends_blind(opened):
    s = opened(COM_OBL_RC_ACT=4)
    fly_offboard(s, z=-2.0)
    s.vehicle.estimator.inject_fault("position", True, s.vehicle.now_us)
    s.run(0.3)
    assert s.status.nav_state == NavState.DESCEND
    sp = s.vehicle.bus.latest(trajectory_setpoint)
    assert math.isnan(sp.velocity_ned[2]) and sp.acceleration_ned == (0.0, 0.0, 0.15)
