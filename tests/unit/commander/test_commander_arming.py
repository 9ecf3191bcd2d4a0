import math

from fcu.msg import ManualControlSetpoint, NavState, Severity
from fcu.msg import topics as t
from fcu.msg.manual import SOURCE_MAVLINK_0

ACCEPTED, TEMP_REJECTED, DENIED, UNSUPPORTED = 0, 1, 2, 3


def test_boots_into_hold_and_arms_right_away_without_rc(rig):
    # PX4: UserModeIntention starts in AUTO_LOITER; without manual control it stays there.
    assert rig.status.nav_state == NavState.AUTO_LOITER
    assert rig.status.nav_state_user_intention == NavState.AUTO_LOITER
    assert rig.status.pre_flight_checks_pass
    assert rig.arm() == ACCEPTED
    assert rig.status.armed and rig.status.armed_time_us > 0
    assert ("Armed by external command", Severity.INFO) in rig.texts
    home = rig.bus.latest(t.home_position)
    assert home is not None and home.valid_hpos


def test_ack_goes_back_to_the_command_source(rig):
    rig.command(400, 1.0, 0.0, source_component=190)
    ack = rig.all_acks[-1]
    assert (ack.command, ack.target_system, ack.target_component) == (400, 255, 190)


def test_arming_twice_is_accepted_and_disarm_on_ground(rig):
    assert rig.arm() == ACCEPTED
    assert rig.arm() == ACCEPTED
    assert rig.disarm() == ACCEPTED
    assert not rig.status.armed
    assert "Disarmed by external command" in rig.text_list()
    assert rig.disarm() == ACCEPTED


def test_disarm_denied_in_air_forced_works(rig):
    rig.arm()
    rig.set_landed(False)
    rig.step()
    assert rig.disarm() == TEMP_REJECTED
    assert ("Disarming denied: not landed", Severity.CRITICAL) in rig.texts
    assert rig.status.armed
    assert rig.disarm(force=True) == ACCEPTED
    assert not rig.status.armed


def test_force_arm_from_mavlink_still_runs_checks(rig):
    rig.estimate_ok = False
    rig.run_s(1.5)
    assert rig.arm(force=True) == TEMP_REJECTED
    assert ("Arming denied: Resolve system health failures first", Severity.CRITICAL) in rig.texts
    assert not rig.status.armed
    # an internal forced arm (``commander arm -f``) skips the checks
    assert rig.command(400, 1.0, 21196.0, from_external=False) == ACCEPTED
    assert "Armed by internal command" in rig.text_list()


def test_unsupported_arm_param_gets_no_ack(rig):
    assert rig.command(400, 2.0, 0.0) is None
    assert ("Unsupported ARM_DISARM param: 2.000", Severity.CRITICAL) in rig.texts
    assert not rig.status.armed


def test_nan_params_from_mavsdk_are_normal(rig):
    assert rig.command(400, 1.0) == ACCEPTED  # param2..7 NaN
    assert rig.status.armed
    assert rig.command(400, math.nan) == ACCEPTED  # NaN param1 → lroundf → 0 = disarm, as PX4's C cast
    assert not rig.status.armed


def test_com_armable_zero_denies(make_rig):
    r = make_rig(COM_ARMABLE=0)
    assert not r.status.pre_flight_checks_pass
    assert r.arm() == TEMP_REJECTED


def test_posctl_without_manual_control_cannot_arm(rig):
    assert rig.set_mode(3) == ACCEPTED  # disarmed: every mode change accepted
    rig.step()
    assert rig.status.nav_state == NavState.POSCTL
    assert rig.arm() == TEMP_REJECTED


def test_mode_not_suitable_for_arming(rig):
    assert rig.set_mode(4, 5) == ACCEPTED  # AUTO.RTL
    rig.step()
    assert rig.status.nav_state == NavState.AUTO_RTL
    assert rig.arm() == TEMP_REJECTED


def _joystick(rig, throttle=0.0):
    rig.bus.publish(
        t.manual_control_setpoint,
        ManualControlSetpoint(
            timestamp_us=rig.now_us, valid=True, data_source=SOURCE_MAVLINK_0, throttle=throttle
        ),
    )


def test_joystick_before_any_mode_change_selects_posctl(rig):
    _joystick(rig)
    rig.step(2)
    assert rig.status.nav_state == NavState.POSCTL
    _joystick(rig, throttle=0.5)
    rig.step()
    assert rig.arm() == TEMP_REJECTED
    assert "Arming denied: throttle above center" in rig.text_list()
    _joystick(rig, throttle=0.0)
    rig.step()
    assert rig.arm() == ACCEPTED


def test_joystick_after_a_mode_change_keeps_the_mode(rig):
    rig.set_mode(4, 3)
    _joystick(rig)
    rig.step(2)
    assert rig.status.nav_state == NavState.AUTO_LOITER


def test_takeoff_and_landing_texts_only_when_armed(rig):
    rig.set_landed(False)
    rig.step()
    assert "Takeoff detected" not in rig.text_list()
    rig.set_landed(True)
    rig.step()
    rig.arm()
    rig.set_landed(False)
    rig.step()
    rig.set_landed(True)
    rig.step()
    assert rig.text_list()[-2:] == ["Takeoff detected", "Landing detected"]
    rig.run_s(0.5)  # vehicle_status is republished at 2 Hz (land detector changes do not force it)
    assert rig.status.takeoff_time_us > 0
