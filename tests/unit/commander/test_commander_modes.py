from fcu.msg import ManualControlSetpoint, NavState, Severity
from fcu.msg import topics as t
from fcu.msg.manual import SOURCE_MAVLINK_0

ACCEPTED, TEMP_REJECTED = 0, 1


def _sticks(rig, moving=False):
    rig.bus.publish(
        t.manual_control_setpoint,
        ManualControlSetpoint(
            timestamp_us=rig.now_us,
            valid=True,
            data_source=SOURCE_MAVLINK_0,
            throttle=0.0,
            sticks_moving=moving,
        ),
    )


def test_posctl_while_armed_without_manual_control_rejected(rig):
    rig.arm()
    assert rig.set_mode(3) == TEMP_REJECTED
    assert rig.status.nav_state == NavState.AUTO_LOITER


def test_stick_override_in_hold_switches_to_posctl(rig):
    rig.set_mode(4, 3)
    _sticks(rig)
    rig.step()
    rig.arm()
    rig.set_landed(False)
    rig.step()
    for _ in range(5):
        _sticks(rig, moving=True)
        rig.step()
    assert rig.status.nav_state == NavState.POSCTL
    assert ("Pilot took over using sticks", Severity.INFO) in rig.texts


def test_no_stick_override_in_offboard_by_default(rig):
    rig.start_stream()
    _sticks(rig)
    rig.step()
    rig.arm()
    rig.set_mode(6)
    rig.set_landed(False)
    for _ in range(5):
        _sticks(rig, moving=True)
        rig.step()
    assert rig.status.nav_state == NavState.OFFBOARD


def test_global_position_loss_in_hold_lands(rig):
    rig.arm()
    rig.set_landed(False)
    rig.run_s(0.2)
    rig.global_ok = False
    rig.run_s(0.3)
    assert rig.status.nav_state == NavState.AUTO_LAND  # Hold and RTL need global position
    assert rig.status.failsafe and rig.status.nav_state_user_intention == NavState.AUTO_LOITER


def test_termination_locks_down_then_disarms(make_rig):
    r = make_rig(COM_OBL_RC_ACT=6)
    r.start_stream()
    r.step()
    r.arm()
    r.set_mode(6)
    r.set_landed(False)
    r.run_s(0.5)
    r.stop_stream()
    r.run_s(1.3)
    assert r.status.nav_state == NavState.TERMINATION
    aa = r.bus.latest(t.actuator_armed)
    assert aa.lockdown and aa.termination and aa.armed
    assert r.control_mode.flag_control_termination_enabled
    r.run_s(5.1)
    assert not r.status.armed and "Disarmed by lockdown" in r.text_list()
    assert r.status.nav_state == NavState.TERMINATION


def test_disarm_returns_intention_to_last_armable_mode(rig):
    rig.arm()
    rig.set_landed(False)
    rig.step()
    rig.command(20)
    rig.step()
    assert rig.status.nav_state == NavState.AUTO_RTL
    rig.set_landed(True)
    rig.disarm()
    rig.step()
    assert rig.status.nav_state == NavState.AUTO_LOITER


def test_battery_low_is_a_warning_not_a_failsafe(rig):
    from fcu.commander.failsafe import Action
    from fcu.msg import BatteryStatus

    rig.arm()
    rig.set_landed(False)
    rig.bus.publish(t.battery_status, BatteryStatus(timestamp_us=rig.now_us, warning=1))
    rig.run_s(0.3)
    assert rig.commander.core.failsafe.selected_action == Action.WARN
    assert not rig.status.failsafe and rig.status.nav_state == NavState.AUTO_LOITER
    assert "Failsafe activated" not in rig.text_list()  # a Warn raises an event, no STATUSTEXT


def test_battery_critical_with_com_low_bat_act_land(make_rig):
    from fcu.msg import BatteryStatus

    r = make_rig(COM_LOW_BAT_ACT=2)
    r.arm()
    r.set_landed(False)
    r.bus.publish(t.battery_status, BatteryStatus(timestamp_us=r.now_us, warning=2))
    r.run_s(0.3)
    # "Auto" takeover: Hold for COM_FAIL_ACT_T first, then the action
    assert r.status.nav_state == NavState.AUTO_LOITER and r.status.failsafe
    assert ("Failsafe activated: entering Hold for 5 seconds", Severity.CRITICAL) in r.texts
    r.run_s(5.0)
    assert r.status.nav_state == NavState.AUTO_LAND and r.status.failsafe
