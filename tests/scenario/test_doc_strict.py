"""Doc-strict mode (EMU_DOC_STRICT) over a real MAVLink link, both settings: a client that sends
setpoints at 1.5 Hz, or only 0.5 s before switching, is refused and reported when strict and
accepted by the firmware behaviour (issue 3 item 6)."""

from __future__ import annotations

import pytest

from fcu.msg import NavState
from fcu.offboard.doc_strict import report_violation
from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario

ACCEPTED, TEMPORARILY_REJECTED = 0, 1
WARNING, CRITICAL = 4, 2
NEED_STREAM = "doc-strict: need >1 s of setpoints at >=2 Hz"
SLOW_STREAM = "doc-strict: setpoint stream below 2 Hz"


@pytest.fixture(params=[0, 1], ids=["firmware", "strict"])
def strict(request):
    return request.param


@pytest.fixture
def s(strict):
    sc = Scenario(VehicleConfig(params={"EMU_DOC_STRICT": strict}))
    yield sc
    sc.close()


def sp(s: Scenario):
    return s.position_sp(0, 0, -2.0, yaw=0.0)


def warnings(s: Scenario) -> list[str]:
    return [t for sev, t in s.statustexts() if sev == WARNING]


def test_switch_after_1_5_hz_stream(s, strict):
    assert [a.result for a in s.arm()] == [ACCEPTED]  # armed in Hold, as MAVSDK does
    s.stream(lambda: sp(s), 3.0, rate_hz=1.5)
    acks = [a.result for a in s.set_mode(6)]
    if strict:
        assert acks == [TEMPORARILY_REJECTED]
        assert s.status.nav_state == NavState.AUTO_LOITER
        assert NEED_STREAM in warnings(s)
        assert s.vehicle.commander.core.doc.counts == {"stream-before-offboard": 1}
    else:
        assert acks == [ACCEPTED]
        s.stream(lambda: sp(s), 1.0, rate_hz=1.5)
        assert s.status.nav_state == NavState.OFFBOARD
        assert warnings(s) == []


def test_switch_after_only_half_a_second_of_stream(s, strict):
    assert [a.result for a in s.arm()] == [ACCEPTED]
    s.stream(lambda: sp(s), 0.5)
    acks = [a.result for a in s.set_mode(6)]
    if strict:
        assert acks == [TEMPORARILY_REJECTED] and NEED_STREAM in warnings(s)
        s.stream(lambda: sp(s), 0.6)  # now > 1 s at 20 Hz: accepted
        assert [a.result for a in s.set_mode(6)] == [ACCEPTED]
    else:
        assert acks == [ACCEPTED] and warnings(s) == []
    s.stream(lambda: sp(s), 0.2)
    assert s.status.nav_state == NavState.OFFBOARD


def test_arming_in_offboard_after_half_a_second_of_stream(s, strict):
    s.stream(lambda: sp(s), 0.5)
    assert [a.result for a in s.set_mode(6)] == [ACCEPTED]  # disarmed: accepted either way
    s.send(sp(s))
    acks = [a.result for a in s.arm()]
    if strict:
        assert acks == [TEMPORARILY_REJECTED]
        assert (CRITICAL, "Arming denied: Resolve system health failures first") in s.statustexts()
        assert NEED_STREAM in warnings(s)
    else:
        assert acks == [ACCEPTED]


def test_stream_slowing_to_1_5_hz_in_offboard(s, strict):
    s.stream(lambda: sp(s), 1.2)
    assert [a.result for a in s.set_mode(6)] == [ACCEPTED]
    assert [a.result for a in s.arm()] == [ACCEPTED]
    s.stream(lambda: sp(s), 3.0)
    s.stream(lambda: sp(s), 2.7, rate_hz=1.5)
    if strict:
        assert s.status.nav_state == NavState.POSCTL and s.status.failsafe
        assert SLOW_STREAM in warnings(s)
        assert "stream-rate" in s.vehicle.commander.core.doc_strict_summary()
    else:
        assert s.status.nav_state == NavState.OFFBOARD and not s.status.failsafe
        assert warnings(s) == []


def test_receiver_hook_counts_and_reports_once_per_burst(s, strict):
    bus = s.vehicle.bus
    for _ in range(3):
        report_violation(bus, s.vehicle.now_us, "frame", "SET_POSITION_TARGET_LOCAL_NED frame 12")
        s.run(0.1)
    s.run(0.2)
    core = s.vehicle.commander.core
    assert core.doc.counts == {"frame": 3}
    assert warnings(s) == ["doc-strict: undocumented coordinate frame"]
    summary = core.doc_strict_summary()
    assert "frame: 3" in summary and "frame 12" in summary


def test_clean_client_has_no_violations(s, strict):
    s.stream(lambda: sp(s), 1.2)
    assert [a.result for a in s.set_mode(6)] == [ACCEPTED]
    assert [a.result for a in s.arm()] == [ACCEPTED]
    s.stream(lambda: sp(s), 2.0)
    assert s.status.nav_state == NavState.OFFBOARD
    assert warnings(s) == []
    assert s.vehicle.commander.core.doc_strict_summary().startswith("doc-strict: no violations")


# Position x/y only, z ignored (and velocity/acceleration ignored): the firmware flies it, but the
# documentation lists no such combination.
PARTIAL_POSITION_MASK = 0b0000_1101_1111_1100


def test_receiver_reports_undocumented_type_mask_from_a_real_message(s, strict):
    def partial():
        return s.client.mav.set_position_target_local_ned_encode(
            0, 1, 1, 1, PARTIAL_POSITION_MASK, 1.0, 0.0, 0.0, 0, 0, 0, 0, 0, 0, 0, 0)

    s.stream(partial, 0.5)
    s.run(0.2)
    counts = s.vehicle.commander.core.doc.counts
    if strict:
        assert counts.get("type-mask", 0) >= 10
        assert "doc-strict: undocumented setpoint type_mask" in warnings(s)
    else:
        assert counts == {} and warnings(s) == []


def test_receiver_reports_undocumented_frame_from_a_real_message(s, strict):
    s.send(s.position_sp(0, 0, -2.0, yaw=0.0, frame=12))
    s.run(0.2)
    texts = s.statustexts()
    assert (CRITICAL, "SET_POSITION_TARGET_LOCAL_NED coordinate frame 12 unsupported") in texts
    if strict:
        assert s.vehicle.commander.core.doc.counts.get("frame") == 1
        assert "doc-strict: undocumented coordinate frame" in warnings(s)
    else:
        assert warnings(s) == []
