"""Commander and RC: action requests (kill, arm switch / gesture, mode slot), "Manual control
lost" / "regained" texts, stick override by the firmware's rate test and by the documented
deflection test (doc-strict)."""

from __future__ import annotations

from fcu.msg import ManualControlSetpoint, NavState, Severity
from fcu.msg import topics as t
from fcu.msg.manual import SOURCE_RC
from fcu.rc.actions import (
    ACTION_ARM,
    ACTION_DISARM,
    ACTION_KILL,
    ACTION_SWITCH_MODE,
    ACTION_TOGGLE_ARMING,
    ACTION_UNKILL,
    SOURCE_RC_BUTTON,
    SOURCE_RC_MODE_SLOT,
    SOURCE_RC_SWITCH,
    SOURCE_STICK_GESTURE,
    ActionRequest,
    action_request,
)


def sticks(rig, moving: bool = False, valid: bool = True, **axes: float) -> None:
    rig.bus.publish(t.manual_control_setpoint, ManualControlSetpoint(
        timestamp_us=rig.now_us, timestamp_sample_us=rig.now_us, valid=valid, data_source=SOURCE_RC,
        sticks_moving=moving, **{"throttle": 0.0, **axes}))


def act(rig, action: int, source: int = SOURCE_RC_SWITCH, mode: int = 0) -> None:
    rig.bus.publish(action_request, ActionRequest(rig.now_us, action, source, mode))
    rig.step()


def with_rc(rig, seconds: float = 0.3) -> None:
    for _ in range(round(seconds / 0.05)):
        sticks(rig)
        rig.step(5)


def test_arm_and_disarm_by_switch_and_gesture_texts(rig):
    with_rc(rig)
    assert rig.status.nav_state == NavState.POSCTL  # RC, no mode switch mapped
    act(rig, ACTION_ARM)
    assert rig.status.armed and rig.status.latest_arming_reason == 2
    assert ("Armed by RC (switch)", Severity.INFO) in rig.texts
    act(rig, ACTION_DISARM, SOURCE_STICK_GESTURE)
    assert not rig.status.armed and ("Disarmed by RC", Severity.INFO) in rig.texts
    act(rig, ACTION_TOGGLE_ARMING, SOURCE_RC_BUTTON)
    assert rig.status.armed and ("Armed by RC (button)", Severity.INFO) in rig.texts
    act(rig, ACTION_TOGGLE_ARMING, SOURCE_RC_BUTTON)
    assert not rig.status.armed


def test_rc_arming_refused_outside_manual_modes_and_with_throttle_up(rig):
    with_rc(rig)
    assert rig.set_mode(4, 3) == 0
    rig.step()  # the control mode follows one loop later (as PX4's updateControlMode)
    act(rig, ACTION_ARM)
    assert not rig.status.armed
    assert ("Arming denied: switch to manual mode first", Severity.CRITICAL) in rig.texts
    assert rig.set_mode(3) == 0
    sticks(rig, throttle=0.5)
    rig.step(2)
    act(rig, ACTION_ARM, SOURCE_STICK_GESTURE)
    assert not rig.status.armed and ("Arming denied: throttle above center", Severity.CRITICAL) in rig.texts


def test_kill_switch_lockdown_texts_and_forced_disarm(rig):
    with_rc(rig)
    act(rig, ACTION_ARM)
    rig.set_landed(False)
    act(rig, ACTION_KILL)
    assert ("Kill engaged", Severity.CRITICAL) in rig.texts  # in the air: CRITICAL
    assert rig.bus.latest(t.actuator_armed).kill and rig.status.armed
    t_kill = rig.now_us
    act(rig, ACTION_KILL)
    assert [x for x in rig.text_list() if x == "Kill engaged"] == ["Kill engaged"]
    while rig.status.armed and rig.now_us < t_kill + 6_000_000:
        sticks(rig)
        rig.step()
    assert 4_990_000 <= rig.now_us - t_kill <= 5_030_000  # COM_KILL_DISARM 5 s, forced in the air
    assert rig.status.latest_disarming_reason == 9 and "Disarmed by kill-switch" in rig.text_list()


def test_unkill_in_time_keeps_armed(rig):
    with_rc(rig)
    act(rig, ACTION_ARM)
    act(rig, ACTION_KILL)
    assert ("Kill engaged", Severity.INFO) in rig.texts  # landed: INFO
    rig.run_s(2.0)
    act(rig, ACTION_UNKILL)
    assert ("Kill disengaged", Severity.INFO) in rig.texts
    assert not rig.bus.latest(t.actuator_armed).kill
    rig.run_s(4.0)
    assert rig.status.armed


def test_mode_slot_switches_mode_or_is_rejected(rig):
    with_rc(rig)
    act(rig, ACTION_SWITCH_MODE, SOURCE_RC_MODE_SLOT, NavState.STAB)
    rig.step()
    assert rig.status.nav_state == NavState.STAB
    act(rig, ACTION_ARM)
    assert not rig.status.armed and ("Arming denied: high throttle", Severity.CRITICAL) in rig.texts
    sticks(rig, throttle=-1.0)
    rig.step()
    act(rig, ACTION_ARM)
    assert rig.status.armed
    act(rig, ACTION_SWITCH_MODE, SOURCE_RC_MODE_SLOT, NavState.OFFBOARD)  # no offboard signal
    rig.step()
    assert rig.status.nav_state == NavState.STAB
    assert ("Switching to Offboard is currently not available", Severity.CRITICAL) in rig.texts


def test_manual_control_lost_and_regained_texts(rig):
    rig.run_s(1.0)
    assert "Manual control lost" not in rig.text_list()  # never had manual control: no text
    with_rc(rig, 1.0)
    assert not rig.status.rc_signal_lost
    t_last = rig.now_us - 10_000
    rig.run_s(0.7)
    assert rig.status.rc_signal_lost
    assert ("Manual control lost", Severity.INFO) in rig.texts
    rig.run_s(0.6)
    with_rc(rig, 0.2)
    regained = [x for x in rig.text_list() if x.startswith("Manual control regained after")]
    assert len(regained) == 1
    elapsed = float(regained[0].split()[-2])
    assert abs(elapsed - (rig.now_us - t_last) / 1e6) < 0.35


def _armed_in_hold(make_rig, **params):
    rig = make_rig(**params)
    with_rc(rig)
    assert rig.set_mode(4, 3) == 0
    assert rig.arm() == 0
    rig.set_landed(False)
    rig.step(5)
    return rig


def test_override_uses_the_stick_rate_flag(make_rig):
    rig = _armed_in_hold(make_rig)
    sticks(rig, moving=False, roll=1.0)  # fully deflected, not moving: no override
    rig.step(5)
    assert rig.status.nav_state == NavState.AUTO_LOITER
    sticks(rig, moving=True, roll=0.1)
    rig.step(2)
    assert rig.status.nav_state == NavState.POSCTL
    assert ("Pilot took over using sticks", Severity.INFO) in rig.texts


def test_doc_strict_override_uses_deflection(make_rig):
    rig = _armed_in_hold(make_rig, EMU_DOC_STRICT=1)
    sticks(rig, moving=True, roll=0.25)  # moving, but only 25 % < COM_RC_STICK_OV 30 %
    rig.step(5)
    assert rig.status.nav_state == NavState.AUTO_LOITER
    sticks(rig, moving=False, yaw=-0.35)
    rig.step(2)
    assert rig.status.nav_state == NavState.POSCTL

