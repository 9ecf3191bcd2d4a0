"""Issue 3 items 4 and 5 (mission part), lockstep over a real MAVLink link: mission upload,
download and clear with pymavlink while disarmed and while flying Offboard; a parameter set
over MAVLink survives a restart from the stored parameter file."""

from __future__ import annotations

import math
import struct

from fcu.mavlink.mission_protocol import MavlinkMissionProtocol
from fcu.msg import NavState
from fcu.msg.topics import mission as mission_topic
from fcu.params.storage import ParamAutosave, read_param_file
from tests.scenario.harness import Scenario

MAIN_OFFBOARD = 6
FRAME_REL_INT = 6
HOME_LAT, HOME_LON = 473977420, 85455940


def with_mission(s: Scenario) -> MavlinkMissionProtocol:
    """The mission protocol on the scenario's vehicle (runner wiring, done by hand if absent)."""
    for module in s.vehicle.scheduler.modules:
        if isinstance(module, MavlinkMissionProtocol):
            return module
    proto = MavlinkMissionProtocol(s.vehicle.mavlink.receiver)
    s.vehicle.scheduler.add(proto)
    return proto


def five_items(mav) -> list:
    """TAKEOFF, 3 waypoints, LAND as QGC/MAVSDK send them (MISSION_ITEM_INT, relative alt)."""
    cmds = [22, 16, 16, 16, 21]
    return [mav.mission_item_int_encode(1, 1, i, FRAME_REL_INT, cmd, int(i == 0), 1,
                                        1.0 if cmd == 16 else 0.0, 0.5 if cmd == 16 else 0.0, 0.0,
                                        float("nan") if cmd == 16 else 0.0,
                                        HOME_LAT + 150 * i, HOME_LON + 90 * i, 10.0 + i, 0)
            for i, cmd in enumerate(cmds)]


class Gcs:
    """Drives the mission protocol from the client side, keeping a setpoint stream alive."""

    def __init__(self, s: Scenario, keep_alive=None) -> None:
        self.s = s
        self.keep_alive = keep_alive
        self.seen = len(s.client.inbox)

    def step(self) -> list:
        if self.keep_alive is not None:
            self.s.send(self.keep_alive())
        self.s.run(0.02)
        new = self.s.client.inbox[self.seen:]
        self.seen = len(self.s.client.inbox)
        return new

    def wait(self, mtypes: set[str], steps: int = 50) -> list:
        for _ in range(steps):
            got = [m for m in self.step() if m.get_type() in mtypes]
            if got:
                return got
        raise AssertionError(f"no {mtypes} within {steps} steps")

    def upload(self, items: list) -> tuple[list, object]:
        mav = self.s.client.mav
        self.s.send(mav.mission_count_encode(1, 1, len(items), 0))
        requests = []
        while True:
            for m in self.wait({"MISSION_REQUEST", "MISSION_REQUEST_INT", "MISSION_ACK"}):
                if m.get_type() == "MISSION_ACK":
                    return requests, m
                requests.append((m.get_type(), m.seq))
                self.s.send(items[m.seq])

    def download(self) -> list:
        mav = self.s.client.mav
        self.s.send(mav.mission_request_list_encode(1, 1, 0))
        (count,) = self.wait({"MISSION_COUNT"})
        items = []
        for seq in range(count.count):
            self.s.send(mav.mission_request_int_encode(1, 1, seq, 0))
            (item,) = self.wait({"MISSION_ITEM_INT"})
            items.append(item)
        self.s.send(mav.mission_ack_encode(1, 1, 0, 0))
        return items

    def clear(self):
        self.s.send(self.s.client.mav.mission_clear_all_encode(1, 1, 0))
        (ack,) = self.wait({"MISSION_ACK"})
        return ack


def fields(m) -> tuple:
    return (m.seq, m.frame, m.command, m.current, m.autocontinue, m.param1, m.param2, m.param3,
            "nan" if math.isnan(m.param4) else m.param4, m.x, m.y, m.z, m.mission_type)


def round_trip(s: Scenario, gcs: Gcs) -> None:
    proto = with_mission(s)
    items = five_items(s.client.mav)
    requests, ack = gcs.upload(items)
    assert requests == [("MISSION_REQUEST", 0)] + [("MISSION_REQUEST_INT", i) for i in range(1, 5)]
    assert (ack.type, ack.mission_type, ack.target_system, ack.target_component) == (0, 0, 255, 190)
    assert proto.store.count(0) == 5
    published = s.vehicle.bus.latest(mission_topic)
    assert published is not None and published.count == 5 and published.mission_id == proto.store.crc32(0)
    down = gcs.download()
    assert [fields(m) for m in down] == [fields(m) for m in items]
    ack = gcs.clear()
    assert (ack.type, ack.mission_type) == (0, 0)
    assert proto.store.count(0) == 0 and gcs.download() == []


def test_mission_upload_download_clear_disarmed(scenario):
    s = scenario
    assert not s.status.armed
    round_trip(s, Gcs(s))
    current = s.client.of_type("MISSION_CURRENT")
    assert current and current[-1].total == 0xFFFF


def test_mission_upload_download_clear_in_offboard_flight(scenario):
    s = scenario
    s.stream(lambda: s.position_sp(0, 0, -2.0, yaw=0.0), 0.5)
    assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
    s.send(s.position_sp(0, 0, -2.0, yaw=0.0))
    assert [a.result for a in s.arm()] == [0]
    s.stream(lambda: s.position_sp(0, 0, -2.0, yaw=0.0), 8.0)
    assert abs(s.pos.z + 2.0) < 0.5
    gcs = Gcs(s, keep_alive=lambda: s.position_sp(0, 0, -2.0, yaw=0.0))
    round_trip(s, gcs)
    assert s.status.nav_state == NavState.OFFBOARD and s.status.armed
    assert abs(s.pos.z + 2.0) < 0.5


def test_mission_count_too_large_and_bad_frame(scenario):
    s = scenario
    with_mission(s)
    gcs = Gcs(s)
    s.send(s.client.mav.mission_count_encode(1, 1, 10001, 0))
    (ack,) = gcs.wait({"MISSION_ACK"})
    assert ack.type == 4
    s.send(s.client.mav.mission_count_encode(1, 1, 1, 0))
    gcs.wait({"MISSION_REQUEST"})
    s.send(s.client.mav.mission_item_int_encode(1, 1, 0, 1, 16, 0, 1, 0, 0, 0, 0, 0, 0, -5.0, 0))
    (ack,) = gcs.wait({"MISSION_ACK"})
    assert ack.type == 2
    assert "IGN MISSION_ITEM: Invalid item" in s.texts()


def param_value(s: Scenario, gcs: Gcs, name: str):
    s.send(s.client.mav.param_request_read_encode(1, 1, name.encode(), -1))
    for m in gcs.wait({"PARAM_VALUE"}):
        if m.param_id == name:
            raw = struct.pack("<f", m.param_value)
            return struct.unpack("<i", raw)[0] if m.param_type == 6 else struct.unpack("<f", raw)[0]
    raise AssertionError(name)


def test_param_set_survives_restart_from_file(tmp_path):
    path = tmp_path / "parameters.bson"
    s = Scenario()
    try:
        auto = ParamAutosave(s.vehicle.params, path)
        auto.load()
        s.vehicle.scheduler.add(auto)
        mav = s.client.mav
        s.send(mav.param_set_encode(1, 1, b"MPC_XY_VEL_MAX", 7.5, 9))
        s.send(mav.param_set_encode(1, 1, b"COM_DL_LOSS_T", struct.unpack("<f", struct.pack("<i", 30))[0], 6))
        s.run(0.5)
        assert read_param_file(path) == {"MPC_XY_VEL_MAX": 7.5, "COM_DL_LOSS_T": 30}
    finally:
        s.close()
    s = Scenario()
    try:
        assert s.vehicle.params["MPC_XY_VEL_MAX"] == 12.0
        auto = ParamAutosave(s.vehicle.params, path)
        report = auto.load()
        assert sorted(report.applied) == ["COM_DL_LOSS_T", "MPC_XY_VEL_MAX"]
        gcs = Gcs(s)
        assert param_value(s, gcs, "MPC_XY_VEL_MAX") == 7.5
        assert param_value(s, gcs, "COM_DL_LOSS_T") == 30
    finally:
        s.close()


def test_x500_v2_airframe_holds_offboard_position():
    from hil.runner import VehicleConfig

    s = Scenario(VehicleConfig(airframe=4019))
    try:
        s.stream(lambda: s.position_sp(0, 0, -2.0, yaw=0.0), 0.5)
        assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
        s.send(s.position_sp(0, 0, -2.0, yaw=0.0))
        assert [a.result for a in s.arm()] == [0]
        s.stream(lambda: s.position_sp(0, 0, -2.0, yaw=0.0), 8.0)
        assert abs(s.pos.z + 2.0) < 0.3 and abs(s.pos.x) < 0.2 and abs(s.pos.y) < 0.2
        assert s.vehicle.params["CA_ROTOR0_PX"] == 0.25
    finally:
        s.close()
