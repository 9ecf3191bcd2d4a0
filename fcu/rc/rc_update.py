"""PX4 ``rc_update``: raw ``input_rc`` -> calibrated channels, manual control input, switches.

Pure algorithm (no bus): :class:`RcUpdate` is configured from the parameter store and fed one
:class:`InputRc` at a time. Behaviour follows ``src/modules/rc_update/rc_update.cpp``:

- Calibration per channel: piecewise linear through (MIN, -1), (TRIM - DZ, 0), (TRIM + DZ, 0),
  (MAX, 1), negated when RCn_REV < 0, non-finite -> 0. MIN/TRIM/MAX/DZ are held as integers (PX4
  stores them in uint16). If the throttle channel's trim equals its minimum (maximum when
  reversed), the trim is moved to the middle, so throttle is -1 (stick down) .. 1 (stick up)
  around the centre, as QGC's calibration expects.
- Signal lost: rc_lost, rc_failsafe, fewer than 4 channels, or the RC_FAILS_THR test on
  RC_MAP_FAILSAFE (0 = the throttle channel). Regaining the signal needs 100 ms (hysteresis).
- ``rc_channels`` is produced for every input. The manual control input (data_source RC) is
  produced only while the signal is good, the input source and channel count are unchanged
  since the previous message, and a new frame arrived within 1/3 s of the previous one; and then
  only if a channel value changed or 300 ms passed. Sticks are constrained to -1..1; unmapped
  sticks are 0. ``valid`` = calibrated: RC_CHAN_CNT > 0 and at least one stick mapped.
- Switches (mode slot from RC_MAP_FLTMODE, on/off switches from RC_MAP_*_SW with RC_*_TH) are
  produced when two consecutive samples agree within 1/3 s, on change or at 1 Hz.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fcu.hysteresis import Hysteresis
from fcu.msg.manual import SOURCE_RC, ManualControlSetpoint
from fcu.msg.rc import (
    MODE_SLOT_NONE,
    MODE_SLOT_NUM,
    RC_INPUT_MAX_CHANNELS,
    SWITCH_POS_NONE,
    SWITCH_POS_OFF,
    SWITCH_POS_ON,
    InputRc,
    ManualControlSwitches,
    RcChannels,
)

N = RC_INPUT_MAX_CHANNELS
VALID_DATA_MIN_INTERVAL_US = 1_000_000 // 3
SIGNAL_REGAIN_US = 100_000
MANUAL_INPUT_REPUBLISH_US = 300_000
SWITCHES_REPUBLISH_US = 1_000_000

_SWITCHES = (("return_switch", "RC_MAP_RETURN_SW", "RC_RETURN_TH"),
             ("loiter_switch", "RC_MAP_LOITER_SW", "RC_LOITER_TH"),
             ("offboard_switch", "RC_MAP_OFFB_SW", "RC_OFFB_TH"),
             ("kill_switch", "RC_MAP_KILL_SW", "RC_KILLSWITCH_TH"),
             ("arm_switch", "RC_MAP_ARM_SW", "RC_ARMSWITCH_TH"),
             ("transition_switch", "RC_MAP_TRANS_SW", "RC_TRANS_TH"),
             ("gear_switch", "RC_MAP_GEAR_SW", "RC_GEAR_TH"))


def interpolate_nxy(value: float, xs: tuple[float, ...], ys: tuple[float, ...]) -> float:
    """PX4 ``math::interpolateNXY``: piecewise linear, clamped at both ends."""
    i = 0
    last = len(xs) - 2
    while i < last and value > xs[i + 1]:
        i += 1
    x0, x1, y0, y1 = xs[i], xs[i + 1], ys[i], ys[i + 1]
    if value <= x0:
        return y0
    if value >= x1:
        return y1
    return y0 + (value - x0) * (y1 - y0) / (x1 - x0)


@dataclass(slots=True)
class RcUpdateOutput:
    """What one input_rc produced: always ``rc_channels``; the others may be None."""

    rc_channels: RcChannels
    manual_control_input: ManualControlSetpoint | None = None
    switches: ManualControlSwitches | None = None


def _switch_key(s: ManualControlSwitches) -> tuple[int, ...]:
    return (s.mode_slot, s.return_switch, s.loiter_switch, s.offboard_switch, s.kill_switch,
            s.arm_switch, s.transition_switch, s.gear_switch)


class RcUpdate:
    """The rc_update algorithm; call :meth:`configure` after parameter changes.

    Args:
        params: anything indexable by PX4 parameter name (the store); None = PX4 defaults.
    """

    def __init__(self, params=None) -> None:
        self._channels = [0.0] * N
        self._channels_t: tuple[float, ...] = (0.0,) * N
        self._values_prev: tuple[int, ...] = (0,) * N
        self._count_prev = 0
        self._source_prev = 0
        self._last_ts_signal = 0
        self._last_manual_publish_us: int | None = None
        self._lost = Hysteresis(True, time_from_true_us=SIGNAL_REGAIN_US)
        self._switches_prev: ManualControlSwitches | None = None
        self._switches_last: ManualControlSwitches | None = None
        self.configure(params)

    def configure(self, params=None) -> None:
        def get(name: str, default):
            if params is None:
                return default
            try:
                return params[name]
            except KeyError:
                return default

        self.min = [int(get(f"RC{i}_MIN", 1000.0)) for i in range(1, N + 1)]
        self.trim = [int(get(f"RC{i}_TRIM", 1500.0)) for i in range(1, N + 1)]
        self.max = [int(get(f"RC{i}_MAX", 2000.0)) for i in range(1, N + 1)]
        self.rev = [get(f"RC{i}_REV", 1) < 0 for i in range(1, N + 1)]
        self.dz = [int(get(f"RC{i}_DZ", 10.0 if i <= 8 else 0.0)) for i in range(1, N + 1)]
        fn = {name: int(get(name, 0)) - 1 for name in (
            "RC_MAP_ROLL", "RC_MAP_PITCH", "RC_MAP_YAW", "RC_MAP_THROTTLE", "RC_MAP_FLAPS",
            *(f"RC_MAP_AUX{i}" for i in range(1, 7)), *(m for _, m, _ in _SWITCHES))}
        self._fn = fn
        self._fn_roll, self._fn_pitch = fn["RC_MAP_ROLL"], fn["RC_MAP_PITCH"]
        self._fn_yaw, self._fn_thr = fn["RC_MAP_YAW"], fn["RC_MAP_THROTTLE"]
        self._fn_flaps = fn["RC_MAP_FLAPS"]
        self._fn_aux = tuple(fn[f"RC_MAP_AUX{i}"] for i in range(1, 7))
        self._switch_cfg = tuple((attr, fn[m], float(get(th, 0.75))) for attr, m, th in _SWITCHES)
        self.map_fltmode = int(get("RC_MAP_FLTMODE", 0))
        self.map_failsafe = int(get("RC_MAP_FAILSAFE", 0))
        self.fails_thr = int(get("RC_FAILS_THR", 0))
        self.calibrated = int(get("RC_CHAN_CNT", 0)) > 0 and any(
            f >= 0 for f in (self._fn_thr, self._fn_roll, self._fn_pitch, self._fn_yaw))
        t = self._fn_thr
        if 0 <= t < N:
            at_end = self.max[t] if self.rev[t] else self.min[t]
            if self.trim[t] == at_end:
                self.trim[t] = (self.min[t] + self.max[t]) // 2
        self._calc_key: tuple | None = None
        self._breaks = [(float(self.min[i]), float(self.trim[i] - self.dz[i]),
                         float(self.trim[i] + self.dz[i]), float(self.max[i])) for i in range(N)]

    def _value(self, fn: int) -> float:
        if fn < 0 or fn >= N:
            return 0.0
        v = self._channels[fn]
        return -1.0 if v < -1.0 else 1.0 if v > 1.0 else v

    def _signal_lost(self, msg: InputRc, values: tuple[int, ...]) -> bool:
        if msg.rc_lost or msg.rc_failsafe or msg.channel_count < 4:
            return True
        fs_ch = self.map_failsafe - 1 if self.map_failsafe > 0 else self._fn_thr
        thr = self.fails_thr
        if thr > 0 and 0 <= fs_ch < N:
            v = values[fs_ch]
            if (thr < self.min[fs_ch] and v < thr) or (thr > self.max[fs_ch] and v > thr):
                return True
        return False

    def update(self, msg: InputRc, now_us: int) -> RcUpdateOutput:
        """Process one input_rc; ``now_us`` is the module's time (PX4 hrt_absolute_time)."""
        source_stable = msg.input_source == self._source_prev
        count_stable = msg.channel_count == self._count_prev
        self._source_prev = msg.input_source
        self._count_prev = msg.channel_count
        values = tuple(msg.values)
        if len(values) < N:  # malformed input: missing channels read as 0 µs
            values = values + (0,) * (N - len(values))
        elif len(values) > N:
            values = values[:N]
        count = min(max(msg.channel_count, 0), N)
        lost = self._signal_lost(msg, values)
        ch = self._channels
        if (values, count) != self._calc_key:  # same input, same parameters -> same channels
            self._calc_key = (values, count)
            ys = (-1.0, 0.0, 0.0, 1.0)
            breaks, rev = self._breaks, self.rev
            for i in range(count):
                v = interpolate_nxy(float(values[i]), breaks[i], ys)
                if rev[i]:
                    v = -v
                ch[i] = v if math.isfinite(v) else 0.0
            self._channels_t = tuple(ch)
        signal_lost = self._lost.set_state_and_update(lost, now_us)
        out = RcUpdateOutput(RcChannels(
            timestamp_us=msg.timestamp_last_signal_us, channel_count=msg.channel_count,
            channels=self._channels_t, raw_us=values, rssi=msg.rssi, signal_lost=signal_lost,
            frame_drop_count=msg.frame_drop_count))
        ts = msg.timestamp_last_signal_us
        if source_stable and count_stable and not signal_lost:
            if self._last_ts_signal < ts < self._last_ts_signal + VALID_DATA_MIN_INTERVAL_US:
                changed = values[:count] != self._values_prev[:count]
                if changed or self._last_manual_publish_us is None or \
                        now_us - self._last_manual_publish_us > MANUAL_INPUT_REPUBLISH_US:
                    out.manual_control_input = self._manual_input(ts, now_us)
                    self._last_manual_publish_us = now_us
                out.switches = self._update_switches(ts, now_us)
            self._last_ts_signal = ts
        elif self._switches_last is not None and self._switches_last.timestamp_sample_us != 0:
            self._switches_last = None
        self._values_prev = tuple(values)
        return out

    def _manual_input(self, ts_sample: int, now_us: int) -> ManualControlSetpoint:
        aux = [self._value(f) for f in self._fn_aux]
        return ManualControlSetpoint(
            timestamp_us=now_us, timestamp_sample_us=ts_sample, valid=self.calibrated, data_source=SOURCE_RC,
            roll=self._value(self._fn_roll), pitch=self._value(self._fn_pitch), yaw=self._value(self._fn_yaw),
            throttle=self._value(self._fn_thr), flaps=self._value(self._fn_flaps),
            aux1=aux[0], aux2=aux[1], aux3=aux[2], aux4=aux[3], aux5=aux[4], aux6=aux[5])

    def mode_slot(self) -> int:
        """PX4's 6-slot mapping of the RC_MAP_FLTMODE channel (0 = not mapped)."""
        if self.map_fltmode <= 0 or self.map_fltmode > N:
            return MODE_SLOT_NONE
        value = self._channels[self.map_fltmode - 1]
        half = 1.0 / MODE_SLOT_NUM
        slot_min, slot_max = -1.0 - 0.05, 1.0 + 0.05
        slot = int((((value - slot_min) * MODE_SLOT_NUM) + half) / (slot_max - slot_min) + half + 1.0)
        return max(MODE_SLOT_NONE, min(MODE_SLOT_NUM, slot))

    def _switch_pos(self, fn: int, threshold: float) -> int:
        if fn < 0 or fn >= N:
            return SWITCH_POS_NONE
        value = 0.5 * self._channels[fn] + 0.5
        if threshold < 0.0:
            value = -value
        return SWITCH_POS_ON if value > threshold else SWITCH_POS_OFF

    def _update_switches(self, ts_sample: int, now_us: int) -> ManualControlSwitches | None:
        s = ManualControlSwitches(timestamp_us=now_us, timestamp_sample_us=ts_sample,
                                  mode_slot=self.mode_slot())
        for attr, fn, th in self._switch_cfg:
            setattr(s, attr, self._switch_pos(fn, th))
        prev, last = self._switches_prev, self._switches_last
        result = None
        if prev is not None and _switch_key(s) == _switch_key(prev) \
                and s.timestamp_sample_us < prev.timestamp_sample_us + VALID_DATA_MIN_INTERVAL_US:
            changed = last is None or _switch_key(s) != _switch_key(last)
            if changed or now_us - last.timestamp_us >= SWITCHES_REPUBLISH_US:
                n = (0 if last is None else last.switch_changes) + (1 if changed else 0)
                result = ManualControlSwitches(
                    timestamp_us=now_us, timestamp_sample_us=prev.timestamp_sample_us, mode_slot=s.mode_slot,
                    return_switch=s.return_switch, loiter_switch=s.loiter_switch,
                    offboard_switch=s.offboard_switch, kill_switch=s.kill_switch, arm_switch=s.arm_switch,
                    transition_switch=s.transition_switch, gear_switch=s.gear_switch, switch_changes=n)
                self._switches_last = result
        self._switches_prev = s
        return result
