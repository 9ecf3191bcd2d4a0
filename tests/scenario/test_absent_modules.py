"""Nothing is advertised or ACCEPTED that does not work (issue 8, item 7), over a real MAVLink
link in lockstep: FTP only where it answers; Follow Target and Precision Land — whose flight
tasks this emulator does not have — are refused as PX4 refuses a mode that cannot run, armed or
not; DO_CHANGE_ALTITUDE is accepted and really flies to the new altitude in Hold."""

from __future__ import annotations

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from fcu.msg import NavState
from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario

ACCEPTED, TEMPORARILY_REJECTED = 0, 1
MAV_CMD_REQUEST_MESSAGE = 512
MAV_CMD_NAV_TAKEOFF = 22
MAV_CMD_NAV_PRECLAND = 23
MAV_CMD_DO_CHANGE_ALTITUDE = 186
HOME_ALT = 488.0


def _autopilot_version(s: Scenario):
    assert [a.result for a in s.command(MAV_CMD_REQUEST_MESSAGE, 148)] == [ACCEPTED]
    s.run(0.1)
    (av,) = s.client.of_type("AUTOPILOT_VERSION")
    assert av.capabilities & mavlink2.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    return av


def test_autopilot_version_advertises_ftp_and_the_ftp_server_answers(tmp_path):
    s = Scenario(VehicleConfig(log_dir=tmp_path))
    try:
        assert _autopilot_version(s).capabilities & mavlink2.MAV_PROTOCOL_CAPABILITY_FTP
        (tmp_path / "hello.txt").write_text("hi")
        list_dir = (bytes((0, 0, 0, 3, 1, 0, 0, 0, 0, 0, 0, 0)) + b"/").ljust(251, b"\0")  # ListDirectory "/"
        s.send(s.client.mav.file_transfer_protocol_encode(0, 1, 1, list_dir))
        s.run(0.05)
        (reply,) = s.client.of_type("FILE_TRANSFER_PROTOCOL")
        payload = bytes(reply.payload)
        assert payload[3] == 128 and payload[5] == 3  # ACK of ListDirectory
        assert b"Fhello.txt\t2\x00" in payload[12:12 + payload[4]]
    finally:
        s.close()


def test_without_an_ftp_server_ftp_is_not_advertised(scenario):
    assert not _autopilot_version(scenario).capabilities & mavlink2.MAV_PROTOCOL_CAPABILITY_FTP


def _take_off(s: Scenario) -> None:
    assert [a.result for a in s.arm()] == [ACCEPTED]
    assert [a.result for a in s.command(MAV_CMD_NAV_TAKEOFF)] == [ACCEPTED]
    assert s.run(20.0, until=lambda: s.status.nav_state == NavState.AUTO_LOITER and s.pos.z < -2.4)
    s.run(2.0)


@pytest.mark.parametrize("armed", [False, True], ids=["disarmed", "in-flight"])
@pytest.mark.parametrize("name,request_mode", [
    ("Follow Target", lambda s: s.set_mode(4, 8)),
    ("Precision Land", lambda s: s.set_mode(4, 9)),
    ("Precision Land", lambda s: s.command(MAV_CMD_NAV_PRECLAND)),
], ids=["follow-target", "precland-mode",
        "nav-precland"])
def test_modes_without_a_flight_task_are_refused(scenario, armed, name, request_mode):
    s = scenario
    if armed:
        _take_off(s)
    before = s.status.nav_state
    z = s.pos.z
    assert [a.result for a in request_mode(s)] == [TEMPORARILY_REJECTED]
    s.run(1.0)
    assert s.status.nav_state == before
    assert (2, f"Switching to {name} is currently not available") in s.statustexts()
    assert abs(s.pos.z - z) < 0.3  # still holding, not frozen in a mode that does nothing


def test_do_change_altitude_flies_to_the_new_altitude_in_hold(scenario):
    s = scenario
    _take_off(s)
    x, y = s.pos.x, s.pos.y
    assert [a.result for a in s.command(MAV_CMD_DO_CHANGE_ALTITUDE, HOME_ALT + 6.0, 0.0)] == [ACCEPTED]
    assert s.run(15.0, until=lambda: abs(s.pos.z + 6.0) < 0.2)
    s.run(2.0)
    assert s.status.nav_state == NavState.AUTO_LOITER
    assert abs(s.pos.z + 6.0) < 0.2 and abs(s.pos.x - x) < 0.3 and abs(s.pos.y - y) < 0.3


def test_do_change_altitude_while_disarmed_changes_nothing(scenario):
    s = scenario
    assert [a.result for a in s.command(MAV_CMD_DO_CHANGE_ALTITUDE, HOME_ALT + 6.0, 0.0)] == [ACCEPTED]
    _take_off(s)  # the stale command must not be executed later (PX4: only while armed)
    assert abs(s.pos.z + 2.5) < 0.3
