"""MAVLink MANUAL_CONTROL (#69) and RC_CHANNELS_OVERRIDE (#70) -> manual control inputs, as PX4's
``mavlink_receiver.cpp``. Plain ints in, messages out; no MAVLink library needed.

MANUAL_CONTROL: dropped unless ``target`` is 0 or our system id. pitch = x/1000, roll = y/1000,
yaw = r/1000 (each only if within +-1000, else 0), throttle = z/500 - 1 (only if z in 0..1000,
else 0), buttons copied, aux1..6 = aux/1000 when enabled_extensions bits 2..7 are set and the
value is within +-1000. data_source = SOURCE_MAVLINK_0 + instance, valid, stamped now. Published
on ``manual_control_input``.

RC_CHANNELS_OVERRIDE: dropped unless target_system is 0 or ours. Becomes an input_rc with source
MAVLINK, rssi 100, not lost/failsafe, link_quality -1, rssi_dbm NaN. Channels equal to
UINT16_MAX, and channels 9-18 equal to 0, are ignored (set to 0); channel_count = index of the
last channel not ignored + 1. (PX4 does not implement the spec's "0 = release to RC" for
channels 1-8: a 0 there is passed on as 0 µs.) It then goes through rc_update like a receiver.
"""

from __future__ import annotations

from collections.abc import Sequence

from fcu.msg._types import NAN
from fcu.msg.manual import SOURCE_MAVLINK_0, ManualControlSetpoint
from fcu.msg.rc import RC_INPUT_MAX_CHANNELS, RC_INPUT_SOURCE_MAVLINK, RSSI_MAX, InputRc

UINT16_MAX = 0xFFFF


def _axis(v: int, lo: int = -1000, hi: int = 1000) -> bool:
    return lo <= v <= hi


class MavlinkManualControl:
    """Converter for one MAVLink instance.

    Args:
        system_id: our MAV_SYS_ID (target filter).
        instance: MAVLink instance number (data_source = SOURCE_MAVLINK_0 + instance).
    """

    def __init__(self, system_id: int = 1, instance: int = 0) -> None:
        self.system_id = int(system_id)
        self.instance = int(instance)
        self.dropped_wrong_target = 0

    def manual_control(self, now_us: int, x: int, y: int, z: int, r: int, buttons: int = 0, target: int = 0,
                       enabled_extensions: int = 0, aux: Sequence[int] = ()) -> ManualControlSetpoint | None:
        """MANUAL_CONTROL fields -> a manual_control_input sample, or None if not for us."""
        if target != 0 and target != self.system_id:
            self.dropped_wrong_target += 1
            return None
        a = [0.0] * 6
        for i, v in enumerate(list(aux)[:6]):
            if enabled_extensions & (1 << (i + 2)) and _axis(int(v)):
                a[i] = v / 1000.0
        return ManualControlSetpoint(
            timestamp_us=now_us, timestamp_sample_us=now_us, valid=True,
            data_source=SOURCE_MAVLINK_0 + self.instance,
            pitch=x / 1000.0 if _axis(x) else 0.0, roll=y / 1000.0 if _axis(y) else 0.0,
            yaw=r / 1000.0 if _axis(r) else 0.0, throttle=z / 500.0 - 1.0 if _axis(z, 0, 1000) else 0.0,
            buttons=int(buttons) & 0xFFFF,
            aux1=a[0], aux2=a[1], aux3=a[2], aux4=a[3], aux5=a[4], aux6=a[5])

    def rc_channels_override(self, now_us: int, target_system: int,
                             channels: Sequence[int]) -> InputRc | None:
        """RC_CHANNELS_OVERRIDE chan1_raw..chan18_raw (missing = UINT16_MAX) -> input_rc, or None."""
        if target_system != 0 and target_system != self.system_id:
            self.dropped_wrong_target += 1
            return None
        vals = [int(v) & 0xFFFF for v in list(channels)[:RC_INPUT_MAX_CHANNELS]]
        vals += [UINT16_MAX] * (RC_INPUT_MAX_CHANNELS - len(vals))
        count = 0
        for i in range(RC_INPUT_MAX_CHANNELS - 1, -1, -1):
            if vals[i] == UINT16_MAX or (i > 7 and vals[i] == 0):
                vals[i] = 0
            else:
                count = i + 1
                break
        return InputRc(timestamp_us=now_us, channel_count=count, values=tuple(vals), rssi=RSSI_MAX,
                       rc_lost=False, rc_failsafe=False, frame_drop_count=0, link_quality=-1,
                       input_source=RC_INPUT_SOURCE_MAVLINK, timestamp_last_signal_us=now_us,
                       rc_total_frame_count=1, rssi_dbm=NAN)
