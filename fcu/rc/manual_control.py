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
"""

from __future__ import annotations

import math
from dataclasses import replace

from fcu.msg.manual import SOURCE_MAVLINK_0, SOURCE_RC, SOURCE_UNKNOWN, ManualControlSetpoint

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
    """One ``manual_control`` processing step (``processInput``), minus switches and gestures.

    Args:
        rc_in_mode, timeout_us: for the selector; stick_ov_pct: COM_RC_STICK_OV, % per second.
    """

    def __init__(self, rc_in_mode: int = 3, timeout_us: int = 500_000, stick_ov_pct: float = 30.0) -> None:
        self.selector = ManualControlSelector(rc_in_mode, timeout_us)
        self.stick_ov_pct = float(stick_ov_pct)
        self._diffs = (MovingDiff(), MovingDiff(), MovingDiff(), MovingDiff())
        self._last_loop_us = 0
        self._published_invalid_once = False

    def configure(self, rc_in_mode: int, timeout_us: int, stick_ov_pct: float) -> None:
        self.selector.rc_in_mode = int(rc_in_mode)
        self.selector.timeout_us = int(timeout_us)
        self.stick_ov_pct = float(stick_ov_pct)

    def process(self, now_us: int,
                samples: list[tuple[int, ManualControlSetpoint]]) -> ManualControlSetpoint | None:
        """Run once with the new ``(instance, sample)`` pairs; returns the manual_control_setpoint
        to publish, or None."""
        sel = self.selector
        sel.update_validity(now_us)
        for instance, sample in samples:
            sel.update_with_sample(now_us, sample, instance)
        sp = sel.setpoint
        out: ManualControlSetpoint | None = None
        if sp.valid:
            self._published_invalid_once = False
            dt_s = (now_us - self._last_loop_us) * 1e-6
            limit = 0.01 * self.stick_ov_pct
            r, p, y, t = self._diffs
            # short-circuit as PX4: once one axis exceeds, the later filters skip this sample
            sp.sticks_moving = (abs(r.update(sp.roll, dt_s)) > limit or abs(p.update(sp.pitch, dt_s)) > limit
                                or abs(y.update(sp.yaw, dt_s)) > limit
                                or abs(t.update(sp.throttle, dt_s)) > limit)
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
