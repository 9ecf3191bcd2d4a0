"""RC input messages (PX4 ``msg/InputRc.msg``, ``msg/RcChannels.msg``, ``msg/ManualControlSwitches.msg``)."""

from __future__ import annotations

from dataclasses import dataclass

from fcu.msg._types import NAN

RC_INPUT_MAX_CHANNELS = 18
RSSI_MAX = 100

# input_rc.input_source (PX4 RC_INPUT_SOURCE_*)
RC_INPUT_SOURCE_UNKNOWN = 0
RC_INPUT_SOURCE_MAVLINK = 6
RC_INPUT_SOURCE_PX4FMU_SBUS = 9
RC_INPUT_SOURCE_PX4FMU_CRSF = 14

ZERO_CHANNELS: tuple[int, ...] = (0,) * RC_INPUT_MAX_CHANNELS


@dataclass(slots=True)
class InputRc:
    """Raw receiver channels (topic ``input_rc``), PX4 ``input_rc``.

    timestamp_us: publication time; timestamp_last_signal_us: last time a channel frame arrived.
    channel_count: channels the receiver delivers (SBUS 18 incl. ch17/18, CRSF 16).
    values: 18 pulse widths, µs; channels beyond ``channel_count`` are 0.
    rssi: 0..100 %, 255 = "not measured" (PX4 rc_input fake RSSI), -1 undefined, 0 no signal.
    rc_lost: no frame in the expected time; rc_failsafe: receiver reports failsafe.
    frame_drop_count: PX4 ``rc_lost_frame_count`` (decoder frame drops; diagnostic only).
    link_quality: 0..100 %, -1 invalid; rssi_dbm: dBm, NaN invalid.
    input_source: PX4 RC_INPUT_SOURCE_* (SBUS 9, CRSF 14, MAVLink 6).
    """

    timestamp_us: int
    channel_count: int = 0
    values: tuple[int, ...] = ZERO_CHANNELS
    rssi: int = -1
    rc_lost: bool = True
    rc_failsafe: bool = False
    frame_drop_count: int = 0
    link_quality: int = -1
    input_source: int = RC_INPUT_SOURCE_UNKNOWN
    timestamp_last_signal_us: int = 0
    rc_total_frame_count: int = 0
    rssi_dbm: float = NAN


@dataclass(slots=True)
class RcChannels:
    """Calibrated channels (topic ``rc_channels``, source of MAVLink RC_CHANNELS).

    timestamp_us: time of the last valid signal (PX4 sets it from input_rc.timestamp_last_signal).
    channels: 18 values, each -1..1 after RCn_MIN/TRIM/MAX/REV/DZ (0 beyond channel_count).
    raw_us: the raw µs values they came from (for RC_CHANNELS telemetry).
    signal_lost: rc_update's lost flag (with the 100 ms regain hysteresis).
    """

    timestamp_us: int
    channel_count: int = 0
    channels: tuple[float, ...] = (0.0,) * RC_INPUT_MAX_CHANNELS
    raw_us: tuple[int, ...] = ZERO_CHANNELS
    rssi: int = -1
    signal_lost: bool = True
    frame_drop_count: int = 0


SWITCH_POS_NONE = 0
SWITCH_POS_ON = 1
SWITCH_POS_MIDDLE = 2
SWITCH_POS_OFF = 3
MODE_SLOT_NONE = 0
MODE_SLOT_NUM = 6


@dataclass(slots=True)
class ManualControlSwitches:
    """RC switch positions (topic ``manual_control_switches``), PX4 ``manual_control_switches``.

    mode_slot: 0 none, 1..6 = COM_FLTMODE1..6 (RC_MAP_FLTMODE channel).
    *_switch: SWITCH_POS_NONE (not mapped) / ON / OFF, from RC_MAP_*_SW and RC_*_TH.
    switch_changes: count of published changes.
    """

    timestamp_us: int
    timestamp_sample_us: int = 0
    mode_slot: int = MODE_SLOT_NONE
    return_switch: int = SWITCH_POS_NONE
    loiter_switch: int = SWITCH_POS_NONE
    offboard_switch: int = SWITCH_POS_NONE
    kill_switch: int = SWITCH_POS_NONE
    arm_switch: int = SWITCH_POS_NONE
    transition_switch: int = SWITCH_POS_NONE
    gear_switch: int = SWITCH_POS_NONE
    switch_changes: int = 0
