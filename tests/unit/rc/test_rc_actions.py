"""manual_control's stick gestures and RC switches → action requests (PX4 ManualControl.cpp)."""

from __future__ import annotations

from fcu.bus import Bus
from fcu.msg.manual import SOURCE_MAVLINK_0, SOURCE_RC, ManualControlSetpoint
from fcu.msg.rc import SWITCH_POS_OFF, SWITCH_POS_ON, ManualControlSwitches
from fcu.msg.status import NavState
from fcu.msg.topics import manual_control_input, manual_control_switches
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
    action_request,
)
from fcu.rc.manual_control import ManualControl
from fcu.rc.modules import ManualControlModule
from fcu.rc.params import PARAMS as RC_PARAMS

PERIOD = 20_000


def sp(t: int, source: int = SOURCE_RC, **sticks: float) -> ManualControlSetpoint:
    return ManualControlSetpoint(timestamp_us=t, timestamp_sample_us=t, valid=True, data_source=source,
                                 **{"throttle": 0.0, **sticks})


def run_sticks(mc: ManualControl, t0: int, seconds: float, **sticks: float) -> int:
    t = t0
    for _ in range(round(seconds * 1e6 / PERIOD)):
        mc.process(t, [(0, sp(t, **sticks))])
        t += PERIOD
    return t


def test_arm_gesture_after_com_rc_arm_hyst_then_once():
    mc = ManualControl()
    mc.configure_switches((-1,) * 6, True, 1000, False)
    t = run_sticks(mc, 0, 0.98, throttle=-1.0, yaw=1.0)
    assert mc.actions == []
    t = run_sticks(mc, t, 0.04, throttle=-1.0, yaw=1.0)
    assert mc.actions == [(ACTION_ARM, SOURCE_STICK_GESTURE, 0)]
    run_sticks(mc, t, 2.0, throttle=-1.0, yaw=1.0)
    assert len(mc.actions) == 1  # held: no repeat


def test_disarm_gesture_needs_right_stick_centred_and_low_throttle():
    mc = ManualControl()
    mc.configure_switches((-1,) * 6, True, 500, False)
    t = run_sticks(mc, 0, 1.0, throttle=-1.0, yaw=-1.0, roll=0.2)  # right stick off centre
    t = run_sticks(mc, t, 1.0, throttle=-0.7, yaw=-1.0)  # throttle not low
    assert mc.actions == []
    run_sticks(mc, t, 0.6, throttle=-1.0, yaw=-1.0)
    assert mc.actions == [(ACTION_DISARM, SOURCE_STICK_GESTURE, 0)]


def test_gesture_disabled_by_man_arm_gesture():
    mc = ManualControl()
    mc.configure_switches((-1,) * 6, False, 1000, False)
    run_sticks(mc, 0, 2.0, throttle=-1.0, yaw=1.0)
    assert mc.actions == []


def switches(t: int, **pos: int) -> ManualControlSwitches:
    return ManualControlSwitches(timestamp_us=t, timestamp_sample_us=t, **pos)


def test_switch_changes_become_action_requests():
    mc = ManualControl()
    mc.configure_switches((2, -1, -1, 4, -1, 8), True, 1000, False)
    t = 0
    mc.process(t, [(0, sp(t))], switches(t, mode_slot=1, arm_switch=SWITCH_POS_ON, kill_switch=SWITCH_POS_OFF,
                                          return_switch=SWITCH_POS_OFF))
    # first switches: only the slot's mode; a switch already ON does nothing
    assert mc.actions == [(ACTION_SWITCH_MODE, SOURCE_RC_MODE_SLOT, NavState.POSCTL)]
    mc.actions.clear()
    steps = [
        ({"mode_slot": 6}, [(ACTION_SWITCH_MODE, SOURCE_RC_MODE_SLOT, NavState.STAB)]),
        ({"mode_slot": 2}, []),  # COM_FLTMODE2 = -1
        ({"mode_slot": 2, "arm_switch": SWITCH_POS_OFF}, [(ACTION_DISARM, SOURCE_RC_SWITCH, 0)]),
        ({"mode_slot": 2, "arm_switch": SWITCH_POS_ON}, [(ACTION_ARM, SOURCE_RC_SWITCH, 0)]),
        ({"mode_slot": 4, "kill_switch": SWITCH_POS_ON},
         [(ACTION_SWITCH_MODE, SOURCE_RC_MODE_SLOT, NavState.AUTO_LOITER),
          (ACTION_KILL, SOURCE_RC_SWITCH, 0)]),
        ({"mode_slot": 4, "kill_switch": SWITCH_POS_OFF, "return_switch": SWITCH_POS_ON},
         [(ACTION_SWITCH_MODE, SOURCE_RC_SWITCH, NavState.AUTO_RTL), (ACTION_UNKILL, SOURCE_RC_SWITCH, 0)]),
        ({"mode_slot": 4, "kill_switch": SWITCH_POS_OFF, "return_switch": SWITCH_POS_OFF},
         [(ACTION_SWITCH_MODE, SOURCE_RC_SWITCH, NavState.AUTO_LOITER)]),  # back to the slot's mode
    ]
    state = {"arm_switch": SWITCH_POS_ON, "kill_switch": SWITCH_POS_OFF, "return_switch": SWITCH_POS_OFF}
    for change, expected in steps:
        t += PERIOD
        state.update(change)
        mc.process(t, [(0, sp(t))], switches(t, **state))
        assert mc.actions == expected, change
        mc.actions.clear()


def test_arm_button_toggles():
    mc = ManualControl()
    mc.configure_switches((-1,) * 6, True, 1000, True)
    mc.process(0, [(0, sp(0))], switches(0, arm_switch=SWITCH_POS_OFF))
    mc.process(PERIOD, [(0, sp(PERIOD))], switches(PERIOD, arm_switch=SWITCH_POS_ON))
    mc.process(2 * PERIOD, [(0, sp(2 * PERIOD))], switches(2 * PERIOD, arm_switch=SWITCH_POS_OFF))
    assert mc.actions == [(ACTION_TOGGLE_ARMING, SOURCE_RC_BUTTON, 0)]


def test_switches_ignored_while_a_mavlink_joystick_is_the_source():
    mc = ManualControl()
    mc.configure_switches((2,) * 6, True, 1000, False)
    m = SOURCE_MAVLINK_0
    mc.process(0, [(1, sp(0, m))], switches(0, mode_slot=1, kill_switch=SWITCH_POS_OFF))
    mc.process(PERIOD, [(1, sp(PERIOD, m))], switches(PERIOD, mode_slot=1, kill_switch=SWITCH_POS_ON))
    assert mc.actions == []


class _Store(dict):
    generation = 0


def test_module_publishes_action_requests_and_wakes_on_switches():
    params = _Store({p.name: p.default for p in RC_PARAMS})
    params.update(COM_FLTMODE1=2, COM_FLTMODE6=7)
    bus = Bus()
    mod = ManualControlModule(bus, params)
    out = bus.subscribe(action_request)
    bus.publish(manual_control_input, sp(0))
    mod.update(0)
    bus.publish(manual_control_switches, switches(10_000, mode_slot=1))
    mod.update(10_000)  # no new stick sample: the switches alone wake the module
    a = out.update()
    assert (a.action, a.source, a.mode, a.timestamp_us) == (ACTION_SWITCH_MODE, SOURCE_RC_MODE_SLOT,
                                                             NavState.POSCTL, 10_000)
    bus.publish(manual_control_switches, switches(20_000, mode_slot=6))
    mod.update(20_000)
    assert out.update().mode == NavState.OFFBOARD


def test_arm_switch_mapped_disables_the_gesture():
    params = _Store({p.name: p.default for p in RC_PARAMS})
    params.update(RC_MAP_ARM_SW=6)
    mod = ManualControlModule(Bus(), params)
    assert not mod.algo.arm_gesture_enabled
