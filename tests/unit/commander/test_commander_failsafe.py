from fcu.commander.failsafe import Action, Failsafe, FailsafeState, mode_can_run
from fcu.commander.flags import FailsafeFlags
from fcu.msg import NavState, Severity

PARAMS = {
    "COM_FAIL_ACT_T": 5.0,
    "COM_OBL_RC_ACT": 0,
    "COM_RCL_EXCEPT": 0,
    "COM_DLL_EXCEPT": 0,
    "COM_RC_IN_MODE": 3,
    "NAV_RCL_ACT": 2,
    "NAV_DLL_ACT": 0,
    "COM_LOW_BAT_ACT": 0,
}


def healthy(**kw) -> FailsafeFlags:
    f = FailsafeFlags(
        angular_velocity_invalid=False,
        attitude_invalid=False,
        local_altitude_invalid=False,
        local_position_invalid=False,
        local_position_invalid_relaxed=False,
        local_velocity_invalid=False,
        global_position_invalid=False,
        home_position_invalid=False,
        offboard_control_signal_lost=False,
        manual_control_signal_lost=False,
    )
    for k, v in kw.items():
        setattr(f, k, v)
    return f


def make(**params):
    logs = []
    p = dict(PARAMS, **params)
    return Failsafe(p.__getitem__, lambda text, sev: logs.append((text, sev))), logs


def test_severity_order():
    assert list(Action) == sorted(Action)
    assert Action.FALLBACK_POSCTRL < Action.HOLD < Action.RTL < Action.LAND < Action.DESCEND < Action.DISARM
    assert Action.DISARM < Action.TERMINATE


def test_disarmed_means_no_action():
    fs, logs = make()
    fs.update(
        1, FailsafeState(False, NavState.OFFBOARD), False, False, healthy(offboard_control_signal_lost=True)
    )
    assert fs.selected_action == Action.NONE and logs == []


def test_offboard_loss_availability_chain():
    cases = [
        (healthy(offboard_control_signal_lost=True), Action.FALLBACK_POSCTRL),
        (
            healthy(
                offboard_control_signal_lost=True,
                local_position_invalid=True,
                local_position_invalid_relaxed=True,
            ),
            Action.FALLBACK_ALTCTRL,
        ),
        (
            healthy(
                offboard_control_signal_lost=True,
                local_position_invalid=True,
                local_position_invalid_relaxed=True,
                local_altitude_invalid=True,
            ),
            Action.FALLBACK_STAB,
        ),
    ]
    for flags, expected in cases:
        fs, logs = make()
        fs.update(1, FailsafeState(True, NavState.OFFBOARD), False, False, flags)
        assert fs.selected_action == expected
        assert logs == [("Failsafe activated", Severity.CRITICAL)]


def test_nothing_valid_terminates():
    fs, _ = make()
    flags = FailsafeFlags()  # everything invalid
    fs.update(1, FailsafeState(True, NavState.OFFBOARD), False, False, flags)
    assert fs.selected_action == Action.TERMINATE


def test_hold_without_global_position_falls_to_land():
    fs, _ = make()
    flags = healthy(global_position_invalid=True)
    fs.update(1, FailsafeState(True, NavState.AUTO_LOITER), False, False, flags)
    assert fs.selected_action == Action.LAND  # RTL cannot run either


def test_rc_loss_holds_for_com_fail_act_t_then_rtl():
    fs, logs = make()
    t = 1_000_000
    fs.update(t, FailsafeState(True, NavState.POSCTL), False, False, healthy())  # RC present at arming
    fs.update(
        t + 10_000,
        FailsafeState(True, NavState.POSCTL),
        False,
        False,
        healthy(manual_control_signal_lost=True),
    )
    assert fs.selected_action == Action.HOLD and fs.delayed_action == Action.RTL
    assert logs[-1] == ("Failsafe activated: entering Hold for 5 seconds", Severity.CRITICAL)
    now = t + 10_000
    while now < t + 6_000_000 and fs.selected_action == Action.HOLD:
        now += 100_000
        fs.update(
            now, FailsafeState(True, NavState.POSCTL), False, False, healthy(manual_control_signal_lost=True)
        )
    assert fs.selected_action == Action.RTL
    assert 4.9e6 <= now - (t + 10_000) <= 5.2e6


def test_rc_loss_ignored_when_missing_at_arming():
    fs, _ = make()
    lost = healthy(manual_control_signal_lost=True)
    fs.update(1, FailsafeState(False, NavState.OFFBOARD), False, False, lost)
    fs.update(2, FailsafeState(True, NavState.OFFBOARD), False, False, lost)
    fs.update(3, FailsafeState(True, NavState.OFFBOARD), False, False, lost)
    assert fs.selected_action == Action.NONE


def test_terminate_latches():
    fs, _ = make(COM_OBL_RC_ACT=6)
    fs.update(
        1, FailsafeState(True, NavState.OFFBOARD), False, False, healthy(offboard_control_signal_lost=True)
    )
    assert fs.selected_action == Action.TERMINATE
    fs.update(2, FailsafeState(True, NavState.OFFBOARD), False, False, healthy())
    fs.update(3, FailsafeState(False, NavState.OFFBOARD), False, False, healthy())
    assert fs.selected_action == Action.TERMINATE


def test_mode_can_run_ignores_manual_control():
    assert mode_can_run(healthy(manual_control_signal_lost=True), NavState.POSCTL)
    assert not mode_can_run(healthy(offboard_control_signal_lost=True), NavState.OFFBOARD)
