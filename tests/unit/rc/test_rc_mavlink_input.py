"""MANUAL_CONTROL / RC_CHANNELS_OVERRIDE conversion as PX4's mavlink_receiver."""

from __future__ import annotations

import math

import pytest
from rc_helpers import CALIBRATED, make_params

from fcu.msg.manual import SOURCE_MAVLINK_0, SOURCE_RC
from fcu.msg.rc import RC_INPUT_SOURCE_MAVLINK
from fcu.rc.mavlink_input import UINT16_MAX, MavlinkManualControl
from fcu.rc.rc_update import RcUpdate

INT16_MAX = 32767


@pytest.mark.parametrize(("z", "throttle"), [(500, 0.0), (0, -1.0), (1000, 1.0), (750, 0.5), (-1, 0.0),
                                             (INT16_MAX, 0.0)])
def test_throttle_scaling(z: int, throttle: float) -> None:
    m = MavlinkManualControl().manual_control(5, 0, 0, z, 0)
    assert m.throttle == pytest.approx(throttle)


def test_axes_and_fields() -> None:
    m = MavlinkManualControl(system_id=1, instance=2).manual_control(
        123, x=1000, y=-500, z=500, r=250, buttons=0x8001, target=1)
    assert (m.pitch, m.roll, m.yaw) == (1.0, -0.5, 0.25)
    assert m.valid and m.data_source == SOURCE_MAVLINK_0 + 2
    assert m.timestamp_us == m.timestamp_sample_us == 123 and m.buttons == 0x8001


def test_out_of_range_axis_is_zero() -> None:
    m = MavlinkManualControl().manual_control(0, INT16_MAX, 1001, 500, -1001)
    assert (m.pitch, m.roll, m.yaw) == (0.0, 0.0, 0.0)


def test_target_filter() -> None:
    conv = MavlinkManualControl(system_id=1)
    assert conv.manual_control(0, 0, 0, 500, 0, target=2) is None
    assert conv.rc_channels_override(0, 2, [1500] * 18) is None
    assert conv.dropped_wrong_target == 2
    assert conv.manual_control(0, 0, 0, 500, 0, target=0) is not None


def test_aux_only_with_extension_bits() -> None:
    conv = MavlinkManualControl()
    m = conv.manual_control(0, 0, 0, 500, 0, enabled_extensions=0b0000_1100, aux=(500, -1000, 300, 0, 0, 0))
    assert (m.aux1, m.aux2, m.aux3) == (0.5, -1.0, 0.0)


def test_rc_channels_override_channel_rules() -> None:
    conv = MavlinkManualControl()
    chans = [1500, 1500, 1000, 1500, UINT16_MAX, 0, 1200, 1300] + [0] * 10
    rc = conv.rc_channels_override(77, 0, chans)
    assert rc.channel_count == 8
    # PX4 only clears ignored channels above the last used one: ch5 (UINT16_MAX) stays as sent
    assert rc.values[:8] == (1500, 1500, 1000, 1500, UINT16_MAX, 0, 1200, 1300)
    assert rc.input_source == RC_INPUT_SOURCE_MAVLINK and rc.rssi == 100
    assert not rc.rc_lost and not rc.rc_failsafe and rc.link_quality == -1 and math.isnan(rc.rssi_dbm)
    rc = conv.rc_channels_override(0, 0, [1500, 1500, 1000, 1500] + [UINT16_MAX] * 4)
    assert rc.channel_count == 4 and rc.values[4:8] == (0, 0, 0, 0)
    rc = conv.rc_channels_override(0, 0, [1500] * 8 + [0] * 9 + [1900])
    assert rc.channel_count == 18


def test_override_goes_through_rc_update_as_rc_source() -> None:
    conv = MavlinkManualControl()
    algo = RcUpdate(make_params(**CALIBRATED))
    out = None
    for k in range(20):
        t = k * 50_000
        res = algo.update(conv.rc_channels_override(t, 0, [2000, 1500, 1000, 1500]), t)
        out = res.manual_control_input or out
    assert out is not None and out.data_source == SOURCE_RC and out.roll == 1.0 and out.throttle == -1.0
