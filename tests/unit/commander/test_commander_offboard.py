import pytest

from fcu.msg import NavState, OffboardControlMode, Severity
from fcu.msg import topics as t

ACCEPTED, TEMP_REJECTED, DENIED = 0, 1, 2
OFFBOARD_TEXT = ("Switching to Offboard is currently not available", Severity.CRITICAL)


def test_offboard_disarmed_without_stream_accepted(rig):
    assert rig.set_mode(6) == ACCEPTED
    rig.step()
    assert rig.status.nav_state == NavState.OFFBOARD
    assert rig.control_mode.flag_control_offboard_enabled


def test_arming_in_offboard_without_signal_rejected(rig):
    rig.set_mode(6)
    assert rig.arm() == TEMP_REJECTED
    assert ("Arming denied: Resolve system health failures first", Severity.CRITICAL) in rig.texts
    assert not rig.status.pre_flight_checks_pass


def test_stream_after_switch_then_arm_works(rig):
    rig.set_mode(6)
    rig.run_s(1.0)
    rig.start_stream(velocity=True)
    rig.step()
    assert rig.arm() == ACCEPTED
    rig.step()
    cm = rig.control_mode
    assert cm.flag_armed and cm.flag_control_velocity_enabled and not cm.flag_control_position_enabled


def test_one_setpoint_is_enough_no_one_second_dwell(rig):
    rig.bus.publish(t.offboard_control_mode, OffboardControlMode(timestamp_us=rig.now_us, position=True))
    rig.step()
    rig.arm()
    assert rig.set_mode(6) == ACCEPTED
    rig.step()
    assert rig.status.nav_state == NavState.OFFBOARD


def test_doc_strict_requires_one_second_of_stream(make_rig):
    r = make_rig(EMU_DOC_STRICT=1)
    r.arm()
    r.start_stream()
    r.run_s(0.5)
    assert r.set_mode(6) == TEMP_REJECTED
    assert ("doc-strict: need >1 s of setpoints at >=2 Hz", Severity.WARNING) in r.texts
    assert r.commander.core.doc.counts == {"stream-before-offboard": 1}
    r.run_s(0.7)
    assert r.set_mode(6) == ACCEPTED
    r.set_landed(False)
    r.sp_period_us = 700_000  # 1.4 Hz: fine for the firmware (COM_OF_LOSS_T 1 s), not for the doc
    r.run_s(0.75)
    assert r.status.nav_state == NavState.OFFBOARD  # first slow gap: reported, not yet lost
    assert ("doc-strict: setpoint stream below 2 Hz", Severity.WARNING) in r.texts
    r.run_s(1.0)
    assert r.status.nav_state == NavState.POSCTL and r.status.failsafe
    assert "stream-rate" in r.commander.core.doc_strict_summary()


def test_doc_strict_disarmed_switch_accepted_arming_needs_the_stream(make_rig):
    r = make_rig(EMU_DOC_STRICT=1)
    r.start_stream()
    r.step()
    assert r.set_mode(6) == ACCEPTED
    assert r.arm() == TEMP_REJECTED
    assert r.commander.core.doc.counts == {"stream-before-offboard": 1}
    r.run_s(1.1)
    assert r.arm() == ACCEPTED


def test_1_4_hz_stream_is_enough_for_the_firmware(rig):
    rig.sp_period_us = 700_000
    rig.start_stream()
    rig.step()
    rig.arm()
    assert rig.set_mode(6) == ACCEPTED
    rig.set_landed(False)
    rig.run_s(3.0)
    assert rig.status.nav_state == NavState.OFFBOARD and not rig.status.failsafe


def test_armed_without_stream_temporarily_rejected_text_only_from_190(rig):
    rig.arm()
    assert rig.set_mode(6) == TEMP_REJECTED
    assert OFFBOARD_TEXT not in rig.texts
    assert rig.command(176, 1.0, 6.0, 0.0, source_component=190) == TEMP_REJECTED
    assert OFFBOARD_TEXT in rig.texts
    assert rig.status.nav_state == NavState.AUTO_LOITER


def _fly_offboard(rig):
    rig.start_stream()
    rig.step()
    assert rig.arm() == ACCEPTED
    assert rig.set_mode(6) == ACCEPTED
    rig.set_landed(False)
    rig.run_s(0.5)
    assert rig.status.nav_state == NavState.OFFBOARD and not rig.status.failsafe


def _time_to(rig, predicate, limit_s):
    start = rig.now_us
    while rig.now_us - start < limit_s * 1e6:
        rig.step()
        if predicate(rig.status):
            return (rig.now_us - start) / 1e6
    return None


EXPECTED = {
    0: NavState.POSCTL,
    1: NavState.ALTCTL,
    2: NavState.STAB,
    3: NavState.AUTO_RTL,
    4: NavState.AUTO_LAND,
    5: NavState.AUTO_LOITER,
    6: NavState.TERMINATION,
}


@pytest.mark.parametrize("action", list(EXPECTED))
def test_stream_loss_fallback_and_recovery(make_rig, action):
    r = make_rig(COM_OBL_RC_ACT=action)
    _fly_offboard(r)
    last_sp = r._last_sp_us
    r.stop_stream()
    dt = _time_to(r, lambda s: s.nav_state != NavState.OFFBOARD, 2.0)
    assert dt is not None
    assert 1.0 - 0.06 <= (r.now_us - 10_000 - last_sp) / 1e6 <= 1.0 + 0.1
    assert r.status.nav_state == EXPECTED[action]
    assert r.status.nav_state_user_intention == NavState.OFFBOARD
    assert r.status.failsafe
    assert ("Failsafe activated", Severity.CRITICAL) in r.texts
    r.start_stream()
    r.run_s(0.2)
    if action == 6:  # Terminate is latched
        assert r.status.nav_state == NavState.TERMINATION and r.status.failsafe
        assert r.bus.latest(t.actuator_armed).termination
    else:
        assert r.status.nav_state == NavState.OFFBOARD and not r.status.failsafe


def test_stream_loss_disarm_action(make_rig):
    r = make_rig(COM_OBL_RC_ACT=7)
    _fly_offboard(r)
    r.stop_stream()
    r.run_s(1.2)
    assert not r.status.armed
    assert "Disarmed by failsafe" in r.text_list()


def test_stream_loss_uses_com_of_loss_t(make_rig):
    r = make_rig(COM_OF_LOSS_T=3.0)
    _fly_offboard(r)
    r.stop_stream()
    r.run_s(2.5)
    assert r.status.nav_state == NavState.OFFBOARD
    r.run_s(0.7)
    assert r.status.nav_state == NavState.POSCTL


def test_estimate_loss_in_offboard_position_counts_as_signal_loss(rig):
    _fly_offboard(rig)
    rig.xy_valid = False
    rig.run_s(0.3)
    assert rig.status.nav_state == NavState.ALTCTL  # position fallback cannot run → Altitude
    assert rig.status.failsafe
    rig.xy_valid = True
    rig.run_s(0.3)
    assert rig.status.nav_state == NavState.OFFBOARD


def test_velocity_offboard_needs_velocity_estimate_not_position(rig):
    rig.start_stream(velocity=True)
    rig.step()
    rig.arm()
    rig.set_mode(6)
    rig.set_landed(False)
    rig.run_s(0.3)
    assert rig.status.nav_state == NavState.OFFBOARD
    rig.xy_valid = False  # v_xy_valid follows xy_valid in the rig
    rig.run_s(0.3)
    assert rig.status.nav_state != NavState.OFFBOARD


def test_attitude_stream_survives_position_loss(rig):
    rig.start_stream(attitude=True)
    rig.step()
    rig.arm()
    rig.set_mode(6)
    rig.set_landed(False)
    rig.run_s(0.3)
    rig.xy_valid = False
    rig.run_s(0.3)
    assert rig.status.nav_state == NavState.OFFBOARD
    cm = rig.control_mode
    assert cm.flag_control_attitude_enabled and not cm.flag_control_velocity_enabled


def test_all_flags_false_is_no_signal(rig):
    rig.start_stream(position=False)
    rig.step()
    rig.set_mode(6)
    assert rig.arm() == TEMP_REJECTED


def test_flags_change_updates_control_mode_in_offboard(rig):
    _fly_offboard(rig)
    rig.stream = {"body_rate": True}
    rig.run_s(0.1)
    cm = rig.control_mode
    assert cm.flag_control_rates_enabled and not cm.flag_control_attitude_enabled
    assert not cm.flag_multicopter_position_control_enabled


def test_quiet_loops_publish_status_at_2_hz_and_changes_at_once(rig):
    before = rig.bus.generation(t.vehicle_status)
    rig.run_s(2.0)
    assert rig.bus.generation(t.vehicle_status) - before == 4  # nothing happens: PX4's 2 Hz
    rig.start_stream()
    rig.step()
    rig.set_mode(6)  # handled last in its loop; the next loop switches (as PX4)
    rig.step()
    assert rig.status.nav_state == NavState.OFFBOARD
    assert rig.status.timestamp_us == rig.now_us - 10_000  # published in the loop that switched
