"""PX4 ``manual_control``: choose one manual-control source, time it out, detect stick motion.

Pure algorithms (no bus), after ``src/modules/manual_control/`` (ManualControlSelector,
MovingDiff, ManualControl::processInput):

- :class:`ManualControlSelector` keeps the chosen input. A sample is *usable* if it is valid,
  younger than COM_RC_LOSS_T (``now < timestamp_sample + timeout``) and its source fits
  COM_RC_IN_MODE. The chosen input is dropped (``valid = False``) as soon as it is no longer
  usable; a new sample replaces it only if it comes from the same source or nothing valid is
  chosen. So a fallback source takes over only when the current one times out.
- COM_RC_IN_MODE: 0 RC only; 1 MAVLink only; 2 RC or MAVLink with fallback; 3 RC or MAVLink,
  keep the first valid source until reboot; 4 disabled; 5 RC > MAVL1 > MAVL2; 6 MAVL1 > MAVL2 >
  RC; 7 RC > MAVL2 > MAVL1; 8 MAVL2 > MAVL1 > RC. In the priority modes a source is usable only
  while every source ranked above it has been silent (no valid sample) for COM_RC_LOSS_T.
  MAVL1/MAVL2 are MAVLink instances 0 and 1 (SOURCE_MAVLINK_0/1; other instances rank last).
  UNVERIFIED: PX4's newest selector code for 5-8 was not available; older code had 5 = RC
  priority, any joystick fallback and 6 = joystick priority, RC fallback, which this reproduces
  for one MAVLink instance.
- :class:`MovingDiff`: low-pass filtered derivative (alpha filter, time constant 0.1 s) of one
  stick; the first sample after a reset gives 0.
- :class:`ManualControl`: one processing step. While the chosen input is valid it publishes it
  with ``sticks_moving`` = |filtered rate| of roll, pitch, yaw or throttle > COM_RC_STICK_OV/100
  per second; when it becomes invalid it publishes the invalid setpoint once and resets the
  filters.
- Stick gestures (``processStickArming``, with MAN_ARM_GESTURE): throttle < -0.8 and yaw > 0.9
  (arm) or yaw < -0.9 (disarm) with roll and pitch inside +-0.1, held for COM_RC_ARM_HYST ms,
  give one ARM / DISARM action request (source stick gesture) when the hold completes.
- Switches (only while the chosen source is RC): the first ``manual_control_switches`` after
  RC was chosen requests the mode of its slot (COM_FLTMODEn); later, each change of the mode
  slot, arm switch (ON arm / OFF disarm; with COM_ARM_SWISBTN a button: ON toggles), return /
  loiter / offboard switch (ON that mode, OFF back to the slot's mode) and kill switch
  (ON kill / OFF unkill) gives one action request. Collected in :attr:`ManualControl.actions`
  as ``(action, source, nav_state)``.
"""

from __future__ import annotations

import math
from dataclasses import replace

from fcu.hysteresis import Hysteresis
from fcu.msg.manual import SOURCE_MAVLINK_0, SOURCE_RC, SOURCE_UNKNOWN, ManualControlSetpoint
from fcu.msg.rc import SWITCH_POS_OFF, SWITCH_POS_ON, ManualControlSwitches
from fcu.msg.status import NavState
from fcu.rc.actions import (
    ACTION_ARM,
    ACTION_DISARM,
    ACTION_KILL,
    ACTION_SWITCH_MODE,
    ACTION_TOGGLE_ARMING,
    ACTION_UNKILL,
    FLTMODE_TO_NAV_STATE,
    SOURCE_RC_BUTTON,
    SOURCE_RC_MODE_SLOT,
    SOURCE_RC_SWITCH,
    SOURCE_STICK_GESTURE,
)

MAVLINK_INSTANCES = 6
_RC, _M1, _M2 = SOURCE_RC, SOURCE_MAVLINK_0, SOURCE_MAVLINK_0 + 1
_PRIORITIES: dict[int, tuple[int, ...]] = {
    5: (_RC, _M1, _M2),
    6: (_M1, _M2, _RC),
    7: (_RC, _M2, _M1),
    8: (_M2, _M1, _RC),
}


def is_rc(source: int) -> bool:
    return source == SOURCE_RC


def is_mavlink(source: int) -> bool:
    return SOURCE_MAVLINK_0 <= source < SOURCE_MAVLINK_0 + MAVLINK_INSTANCES


def _empty_setpoint() -> ManualControlSetpoint:
    # PX4's zero-initialised manual_control_setpoint_s: throttle 0, not -1.
    return ManualControlSetpoint(timestamp_us=0, throttle=0.0)


class ManualControlSelector:
    """COM_RC_IN_MODE source selection with COM_RC_LOSS_T timeout.

    Args:
        rc_in_mode: COM_RC_IN_MODE (0..8).
        timeout_us: COM_RC_LOSS_T in µs.
    """

    def __init__(self, rc_in_mode: int = 3, timeout_us: int = 500_000) -> None:
        self.rc_in_mode = int(rc_in_mode)
        self.timeout_us = int(timeout_us)
        self.setpoint = _empty_setpoint()
        self.instance = -1
        self.first_valid_source = SOURCE_UNKNOWN
        self._last_valid_us: dict[int, int] = {}

    def _matches(self, source: int, now_us: int) -> bool:
        mode = self.rc_in_mode
        if mode == 0:
            return is_rc(source)
        if mode == 1:
            return is_mavlink(source)
        if mode == 2:
            return is_rc(source) or is_mavlink(source)
        if mode == 3:
            return self.first_valid_source in (SOURCE_UNKNOWN, source)
        order = _PRIORITIES.get(mode)
        if order is None:
            return False
        if not (is_rc(source) or is_mavlink(source)):
            return False
        rank = order.index(source) if source in order else len(order)
        for higher in order[:rank]:
            last = self._last_valid_us.get(higher)
            if last is not None and now_us <= last + self.timeout_us:
                return False
        return True

    def is_usable(self, sample: ManualControlSetpoint, now_us: int) -> bool:
        return (sample.valid and now_us < sample.timestamp_sample_us + self.timeout_us
                and self._matches(sample.data_source, now_us))

    def update_validity(self, now_us: int) -> None:
        """Drop the chosen input if it timed out or no longer fits COM_RC_IN_MODE."""
        if self.setpoint.valid and not self.is_usable(self.setpoint, now_us):
            self.setpoint.valid = False
            self.instance = -1

    def update_with_sample(self, now_us: int, sample: ManualControlSetpoint, instance: int) -> None:
        """Offer one new input sample (from rc_update or a MAVLink joystick)."""
        if sample.valid:
            self._last_valid_us[sample.data_source] = sample.timestamp_sample_us
        self.update_validity(now_us)
        same = self.setpoint.valid and sample.data_source == self.setpoint.data_source
        if self.is_usable(sample, now_us) and (same or not self.setpoint.valid):
            self.setpoint = replace(sample, valid=True, timestamp_us=now_us)
            self.instance = instance
            if self.first_valid_source == SOURCE_UNKNOWN:
                self.first_valid_source = sample.data_source


class MovingDiff:
    """Low-pass filtered rate of change (PX4 MovingDiff: AlphaFilter, tau 0.1 s), units/s."""

    __slots__ = ("_state", "_last")
    TAU_S = 0.1

    def __init__(self) -> None:
        self._state = 0.0
        self._last = math.nan

    def update(self, value: float, dt_s: float) -> float:
        """Returns the filtered rate; NaN for a non-finite value or dt <= FLT_EPSILON."""
        if not math.isfinite(value) or dt_s < 1.1920929e-07:
            return math.nan
        if math.isfinite(self._last):
            alpha = dt_s / (self.TAU_S + dt_s)
            self._state += alpha * ((value - self._last) / dt_s - self._state)
        self._last = value
        return self._state

    def reset(self) -> None:
        self._state = 0.0
        self._last = math.nan


class ManualControl:
    """One ``manual_control`` processing step (``processInput``).

    Args:
        rc_in_mode, timeout_us: for the selector; stick_ov_pct: COM_RC_STICK_OV, % per second.
    """

    def __init__(self, rc_in_mode: int = 3, timeout_us: int = 500_000, stick_ov_pct: float = 30.0) -> None:
        self.selector = ManualControlSelector(rc_in_mode, timeout_us)
        self.stick_ov_pct = float(stick_ov_pct)
        self._diffs = (MovingDiff(), MovingDiff(), MovingDiff(), MovingDiff())
        self._last_loop_us = 0
        self._published_invalid_once = False
        self.arm_gesture_enabled = True
        self.arm_switch_is_button = False
        self.fltmodes: tuple[int, ...] = (-1,) * 6
        self._arm_hyst = Hysteresis(False, time_from_false_us=1_000_000)
        self._disarm_hyst = Hysteresis(False, time_from_false_us=1_000_000)
        self._prev_switches: ManualControlSwitches | None = None
        self._last_slot_mode = -1
        self.actions: list[tuple[int, int, int]] = []
        """Action requests ``(action, source, nav_state)`` produced since last cleared."""

    def configure(self, rc_in_mode: int, timeout_us: int, stick_ov_pct: float) -> None:
        self.selector.rc_in_mode = int(rc_in_mode)
        self.selector.timeout_us = int(timeout_us)
        self.stick_ov_pct = float(stick_ov_pct)

    def configure_switches(self, fltmodes: tuple[int, ...], arm_gesture: bool, arm_hyst_ms: int,
                           arm_switch_is_button: bool) -> None:
        """COM_FLTMODE1..6, MAN_ARM_GESTURE, COM_RC_ARM_HYST (ms), COM_ARM_SWISBTN."""
        self.fltmodes = tuple(int(v) for v in fltmodes)
        self.arm_gesture_enabled = bool(arm_gesture)
        self.arm_switch_is_button = bool(arm_switch_is_button)
        self._arm_hyst.time_from_false_us = self._disarm_hyst.time_from_false_us = int(arm_hyst_ms) * 1000

    def process(self, now_us: int, samples: list[tuple[int, ManualControlSetpoint]],
                switches: ManualControlSwitches | None = None) -> ManualControlSetpoint | None:
        """Run once with the new ``(instance, sample)`` pairs and the new switch state (if any);
        returns the manual_control_setpoint to publish, or None. Action requests are appended
        to :attr:`actions`."""
        sel = self.selector
        sel.update_validity(now_us)
        for instance, sample in samples:
            sel.update_with_sample(now_us, sample, instance)
        sp = sel.setpoint
        out: ManualControlSetpoint | None = None
        if sp.valid:
            self._published_invalid_once = False
            self._stick_arming(sp, now_us)
            dt_s = (now_us - self._last_loop_us) * 1e-6
            limit = 0.01 * self.stick_ov_pct
            r, p, y, t = self._diffs
            # short-circuit as PX4: once one axis exceeds, the later filters skip this sample
            sp.sticks_moving = (abs(r.update(sp.roll, dt_s)) > limit or abs(p.update(sp.pitch, dt_s)) > limit
                                or abs(y.update(sp.yaw, dt_s)) > limit
                                or abs(t.update(sp.throttle, dt_s)) > limit)
            if switches is not None:
                if sp.data_source == SOURCE_RC:
                    self._switches(switches)
                else:
                    self._prev_switches = None
                    self._last_slot_mode = -1
            sp.timestamp_us = now_us
            out = replace(sp)
        else:
            if not self._published_invalid_once:
                self._published_invalid_once = True
                out = replace(sp)
            for d in self._diffs:
                d.reset()
        self._last_loop_us = now_us
        return out

    def _stick_arming(self, sp: ManualControlSetpoint, now_us: int) -> None:
        centred = abs(sp.pitch) < 0.1 and abs(sp.roll) < 0.1
        low = sp.throttle < -0.8
        was = self._arm_hyst.state
        if self._arm_hyst.set_state_and_update(low and sp.yaw > 0.9 and centred, now_us) and not was \
                and self.arm_gesture_enabled:
            self.actions.append((ACTION_ARM, SOURCE_STICK_GESTURE, 0))
        was = self._disarm_hyst.state
        if self._disarm_hyst.set_state_and_update(low and sp.yaw < -0.9 and centred, now_us) and not was \
                and self.arm_gesture_enabled:
            self.actions.append((ACTION_DISARM, SOURCE_STICK_GESTURE, 0))

    def _slot_mode(self, slot: int) -> int:
        if 1 <= slot <= 6:
            return FLTMODE_TO_NAV_STATE.get(self.fltmodes[slot - 1], -1)
        return -1

    def _request_mode(self, nav_state: int, source: int) -> None:
        if nav_state >= 0:
            self.actions.append((ACTION_SWITCH_MODE, source, int(nav_state)))

    def _switches(self, s: ManualControlSwitches) -> None:
        prev = self._prev_switches
        self._prev_switches = s
        if prev is None:
            self._last_slot_mode = self._slot_mode(s.mode_slot)
            self._request_mode(self._last_slot_mode, SOURCE_RC_MODE_SLOT)
            return
        act = self.actions
        if s.mode_slot != prev.mode_slot:
            self._last_slot_mode = self._slot_mode(s.mode_slot)
            self._request_mode(self._last_slot_mode, SOURCE_RC_MODE_SLOT)
        if s.arm_switch != prev.arm_switch:
            if self.arm_switch_is_button:
                if s.arm_switch == SWITCH_POS_ON:
                    act.append((ACTION_TOGGLE_ARMING, SOURCE_RC_BUTTON, 0))
            elif s.arm_switch == SWITCH_POS_ON:
                act.append((ACTION_ARM, SOURCE_RC_SWITCH, 0))
            elif s.arm_switch == SWITCH_POS_OFF:
                act.append((ACTION_DISARM, SOURCE_RC_SWITCH, 0))
        for now_pos, before, mode in ((s.return_switch, prev.return_switch, NavState.AUTO_RTL),
                                      (s.loiter_switch, prev.loiter_switch, NavState.AUTO_LOITER),
                                      (s.offboard_switch, prev.offboard_switch, NavState.OFFBOARD)):
            if now_pos != before:
                if now_pos == SWITCH_POS_ON:
                    self._request_mode(mode, SOURCE_RC_SWITCH)
                elif now_pos == SWITCH_POS_OFF:
                    self._request_mode(self._last_slot_mode, SOURCE_RC_SWITCH)
        if s.kill_switch != prev.kill_switch:
            if s.kill_switch == SWITCH_POS_ON:
                act.append((ACTION_KILL, SOURCE_RC_SWITCH, 0))
            elif s.kill_switch == SWITCH_POS_OFF:
                act.append((ACTION_UNKILL, SOURCE_RC_SWITCH, 0))
