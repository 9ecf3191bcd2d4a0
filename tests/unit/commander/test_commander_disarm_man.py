from fcu.commander.arm_state import ArmStateMachine, TransitionResult
from fcu.msg.status import ArmDisarmReason, ArmingState


def armed_machine() -> ArmStateMachine:
    m = ArmStateMachine()
    m.arming_state = ArmingState.ARMED
    return m


def test_rc_switch_disarms_in_air_in_a_manual_thrust_mode_only_with_com_disarm_man():
    m = armed_machine()
    r = m.disarm(1, ArmDisarmReason.RC_SWITCH, False, landed=False, manual_thrust_mode=True, disarm_man=False)
    assert r == TransitionResult.DENIED and m.armed
    r = m.disarm(2, ArmDisarmReason.RC_SWITCH, False, landed=False, manual_thrust_mode=True, disarm_man=True)
    assert r == TransitionResult.CHANGED and not m.armed


def test_command_disarm_in_air_is_denied_whatever_com_disarm_man():
    m = armed_machine()
    r = m.disarm(1, ArmDisarmReason.COMMAND_EXTERNAL, False, landed=False, manual_thrust_mode=True)
    assert r == TransitionResult.DENIED
    assert ("Disarming denied: not landed", 2) in m.texts
