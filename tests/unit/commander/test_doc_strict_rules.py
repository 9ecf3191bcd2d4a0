"""fcu.offboard.doc_strict: classification of setpoints, stream timing, reporting."""

from __future__ import annotations

import pytest

from fcu.offboard.doc_strict import (
    BURST_QUIET_US,
    SET_ATTITUDE_TARGET,
    SET_POSITION_TARGET_GLOBAL_INT,
    SET_POSITION_TARGET_LOCAL_NED,
    DocStrictReporter,
    StreamMonitor,
    setpoint_violations,
)

LOCAL, GLOBAL, ATT = SET_POSITION_TARGET_LOCAL_NED, SET_POSITION_TARGET_GLOBAL_INT, SET_ATTITUDE_TARGET
YAW_BITS = 1024 | 2048


@pytest.mark.parametrize(
    "mask",
    [3576, 3527, 3135, 3520, 3072, 0b111111000, 0b111000111 | YAW_BITS, 0b000111111],
    ids=["pos", "vel", "acc", "pos+vel", "pos+vel+acc", "pos-yaw", "vel-no-yaw", "acc-no-yaw"],
)
def test_documented_copter_local_ned_combinations(mask):
    assert setpoint_violations(LOCAL, 1, mask) == ()
    assert setpoint_violations(LOCAL, 8, mask) == ()


@pytest.mark.parametrize(
    "mask",
    [3576 | 4, 3527 | 16, 0b111111111 | YAW_BITS, 3576 | 512],
    ids=["partial-position", "partial-velocity", "nothing", "force-set"],
)
def test_undocumented_copter_combinations(mask):
    assert "type-mask" in setpoint_violations(LOCAL, 1, mask)


def test_pos_and_acc_without_velocity_is_not_documented():
    assert setpoint_violations(LOCAL, 1, 0b000111000 | YAW_BITS) == ("type-mask",)


@pytest.mark.parametrize("frame", [0, 7, 9, 12, 20])
def test_undocumented_local_frames(frame):
    assert setpoint_violations(LOCAL, frame, 3576) == ("frame",)


def test_global_int_frames_and_combinations():
    for frame in (5, 6, 11):
        assert setpoint_violations(GLOBAL, frame, 3576) == ()
    assert setpoint_violations(GLOBAL, 1, 3576) == ("frame",)
    assert setpoint_violations(GLOBAL, 5, 3072) == ("type-mask",)  # pos+vel+acc not listed for GLOBAL_INT


def test_fixed_wing_type_mask_values():
    for mask in (4096 | 3576, 8192, 12288 | 3576, 16384):
        assert setpoint_violations(LOCAL, 1, mask, fixed_wing=True) == ()
    assert setpoint_violations(LOCAL, 1, 292, fixed_wing=True) == ()
    assert setpoint_violations(GLOBAL, 5, 292, fixed_wing=True) == ("fw-type-mask",)
    assert setpoint_violations(LOCAL, 1, 3576, fixed_wing=True) == ("fw-type-mask",)


def test_attitude_target_combinations():
    assert setpoint_violations(ATT, 0, 0b111) == ()  # attitude + thrust
    assert setpoint_violations(ATT, 0, 128) == ()  # body rates + thrust
    assert setpoint_violations(ATT, 0, 128 | 32 | 64) == ()  # rates + THRUST_BODY_SET
    assert setpoint_violations(ATT, 0, 0) == ("type-mask",)  # both
    assert setpoint_violations(ATT, 0, 0b111 | 64) == ("type-mask",)  # no thrust


def test_stream_monitor_needs_more_than_a_second_at_2_hz():
    m = StreamMonitor()
    for k in range(21):
        m.on_setpoint(k * 50_000)
    assert not m.ready(1_000_000) and m.ready(1_000_001)
    assert not m.ready(1_600_000)  # nothing for 0.6 s
    assert m.below_2hz_for_us(1_600_000) == 100_000


def test_stream_monitor_slow_stream_never_ready_and_counts_below_2_hz():
    m = StreamMonitor()
    assert not m.on_setpoint(0)
    assert m.on_setpoint(667_000)
    assert m.on_setpoint(1_334_000)
    assert not m.ready(1_400_000)
    assert m.below_2hz_for_us(1_500_000) == 1_000_000
    assert not m.on_setpoint(1_384_000)  # fast again: healthy, the 1 s restarts
    assert m.below_2hz_for_us(1_400_000) == 0 and not m.ready(1_400_000)


def test_reporter_bursts_counts_and_summary():
    r = DocStrictReporter()
    r.report("frame", 0, "frame 12")
    r.report("frame", BURST_QUIET_US - 1, "frame 12")
    r.report("frame", 2 * BURST_QUIET_US, "frame 7")
    r.report("stream-rate", 0)
    assert r.counts == {"frame": 3, "stream-rate": 1} and r.total == 4
    assert [t for t, _ in r.texts].count("doc-strict: undocumented coordinate frame") == 2
    assert all(sev == 4 for _, sev in r.texts)
    s = r.summary()
    assert "4 violation(s)" in s and "frame: 3" in s and "frame 12; frame 7" in s
    with pytest.raises(ValueError):
        r.report("nonsense", 0)
