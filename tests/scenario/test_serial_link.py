"""Issue 2 over a serial link: pymavlink's ``mavutil`` on a pty pair talks to the lockstep
vehicle — heartbeat both ways, arm, a position setpoint (Offboard climb).

The vehicle serves the pty master (``fcu.mavlink.open_link("pty://")``), the client opens the
slave path as a serial port at 921600 baud. After each client write the test waits until
every byte written is readable on the master (FIONREAD) before running ticks, so the
vehicle's run is reproducible; the client side is drained every 0.05 s of simulated time so
the small pty buffer (~20 kB here) never fills, except in the stalled-reader test.
"""

from __future__ import annotations

import fcntl
import select
import struct
import termios
import time

import pytest
from pymavlink import mavutil

from fcu.mavlink import open_link
from fcu.msg import NavState
from hil.clock import LockstepClock
from hil.runner import SimulatedVehicle

MASK_POSITION = 3576
MAIN_OFFBOARD = 6
CUSTOM_MODE_OFFBOARD = 6 << 16
MAV_AUTOPILOT_PX4 = 12
MAV_TYPE_QUADROTOR = 2
MAV_TYPE_GCS = 6
MAV_MODE_FLAG_SAFETY_ARMED = 128
CMD_ARM_DISARM = 400
CMD_DO_SET_MODE = 176
STEP_S = 0.05


def _unread(fd: int) -> int:
    return struct.unpack("i", fcntl.ioctl(fd, termios.FIONREAD, b"\0\0\0\0"))[0]


class SerialScenario:
    """Lockstep vehicle on a pty link + a ``mavutil`` serial client (sysid 255, compid 190)."""

    def __init__(self, rate_overrides_hz: dict[str, float] | None = None) -> None:
        self.link = open_link("pty://", "normal", rate_overrides_hz)
        self.vehicle = SimulatedVehicle(LockstepClock(), links=[self.link])
        self.conn = mavutil.mavlink_connection(self.link.transport.peer, baud=921600, dialect="common",
                                               source_system=255, source_component=190)
        self.inbox: list = []
        self.setpoint: tuple[float, float, float] | None = None
        self._next_heartbeat_s = 0.0
        self._consumed = 0

    @property
    def t(self) -> float:
        return self.vehicle.now_us / 1e6

    def _delivered(self) -> None:
        """Wait until every byte the client wrote since the vehicle's last read is readable on
        the master fd (the pty hands bytes over asynchronously, possibly in pieces)."""
        pending = self.conn.mav.total_bytes_sent - self._consumed
        deadline = time.monotonic() + 1.0
        while _unread(self.link.transport.fileno()) < pending:
            assert time.monotonic() < deadline, "bytes written to the pty slave never reached the master"
            select.select([], [], [], 0.001)

    def send(self, msg) -> None:
        self.conn.mav.send(msg)
        self._delivered()

    def drain(self) -> list:
        out = []
        while (m := self.conn.recv_match(blocking=False)) is not None:
            if m.get_type() != "BAD_DATA":
                out.append(m)
        self.inbox.extend(out)
        return out

    def wait_for(self, pred, timeout_s: float = 1.0) -> list:
        """Drain until a message satisfying ``pred`` has arrived (the pty hands bytes over
        asynchronously); returns the matching messages, [] after ``timeout_s`` wall time."""
        deadline = time.monotonic() + timeout_s
        while True:
            self.drain()
            hits = [m for m in self.inbox if pred(m)]
            if hits or time.monotonic() > deadline:
                return hits
            select.select([self.conn.port.fileno()], [], [], 0.02)

    def run(self, seconds: float) -> None:
        """Run in 0.05 s steps: GCS heartbeat at 1 Hz, the position setpoint (if any) at 20 Hz,
        drain the client after every step."""
        for _ in range(max(1, round(seconds / STEP_S))):
            if self.t + 1e-9 >= self._next_heartbeat_s:
                self._next_heartbeat_s = self.t + 1.0
                self.send(self.conn.mav.heartbeat_encode(MAV_TYPE_GCS, 8, 0, 0, 0, 4))
            if self.setpoint is not None:
                self.send(self.conn.mav.set_position_target_local_ned_encode(
                    0, 1, 1, 1, MASK_POSITION, *self.setpoint, 0, 0, 0, 0, 0, 0, 0.0, 0.0))
            self._consumed = self.conn.mav.total_bytes_sent
            self.vehicle.run_for(STEP_S)
            self.drain()

    def command(self, command: int, *params: float) -> list:
        """COMMAND_LONG to (1, 1); returns the ACKs for it (waits for the first one)."""
        p = list(params) + [0.0] * (7 - len(params))
        before = len(self.inbox)
        self.send(self.conn.mav.command_long_encode(1, 1, command, 0, *p))
        self.run(STEP_S)
        self.wait_for(lambda m: m.get_type() == "COMMAND_ACK" and m.command == command)
        return [m for m in self.inbox[before:] if m.get_type() == "COMMAND_ACK" and m.command == command]

    def of_type(self, mtype: str) -> list:
        return [m for m in self.inbox if m.get_type() == mtype]

    def close(self) -> None:
        self.conn.close()
        self.vehicle.close()


def _mavlink2_client(monkeypatch) -> None:
    """mavutil keeps its wire version in os.environ and a module global: MAVLink 2 for this
    client (as PX4 companions run), both restored after the test."""
    monkeypatch.setenv("MAVLINK20", "1")
    monkeypatch.setattr(mavutil, "mavlink", mavutil.mavlink)
    monkeypatch.setattr(mavutil, "current_dialect", mavutil.current_dialect)


@pytest.fixture
def serial(monkeypatch):
    _mavlink2_client(monkeypatch)
    s = SerialScenario()
    yield s
    s.close()


def test_heartbeat_both_ways(serial):
    s = serial
    s.run(1.5)
    hbs = s.wait_for(lambda m: m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 1)
    assert len(hbs) >= 2
    hb = hbs[-1]
    assert (hb.autopilot, hb.type, hb.get_srcComponent()) == (MAV_AUTOPILOT_PX4, MAV_TYPE_QUADROTOR, 1)
    assert hb.base_mode & MAV_MODE_FLAG_SAFETY_ARMED == 0
    assert hb.get_msgbuf()[0] == 0xFD, "PX4 speaks MAVLink 2"
    assert s.wait_for(lambda m: m.get_type() == "AUTOPILOT_VERSION"), "serial links get AUTOPILOT_VERSION"
    link = s.link
    assert link.gcs_heartbeat_us is not None and link.gcs_heartbeat_us >= 1_000_000
    assert (link.peer_system, link.peer_component) == (255, 190)
    assert link.stats.rx_messages >= 2 and link.stats.rx_bad_crc == 0 and link.stats.rx_garbage == 0
    assert link.transport.stats.tx_dropped == 0


def test_arm_and_position_setpoint_climb(serial):
    s = serial
    s.setpoint = (0.0, 0.0, 0.0)
    s.run(0.5)
    assert [a.result for a in s.command(CMD_DO_SET_MODE, 1.0, float(MAIN_OFFBOARD), 0.0)] == [0]
    assert [a.result for a in s.command(CMD_ARM_DISARM, 1.0)] == [0]
    assert s.vehicle.status.armed and s.vehicle.status.nav_state == NavState.OFFBOARD
    s.run(1.0)
    hb = s.wait_for(lambda m: m.get_type() == "HEARTBEAT" and m.base_mode & MAV_MODE_FLAG_SAFETY_ARMED)
    assert hb and hb[-1].custom_mode == CUSTOM_MODE_OFFBOARD and hb[-1].system_status == 4

    s.setpoint = (0.0, 0.0, -5.0)
    s.run(5.0)
    assert s.vehicle.local_position.z < -2.0, s.vehicle.local_position.z
    gpos = s.wait_for(lambda m: m.get_type() == "GLOBAL_POSITION_INT" and m.relative_alt > 2000)
    assert gpos, "telemetry over the serial link shows the climb"
    lpos = s.of_type("LOCAL_POSITION_NED")[-1]
    assert lpos.z < -1.0 and abs(lpos.x) < 0.3 and abs(lpos.y) < 0.3
    assert s.vehicle.status.nav_state == NavState.OFFBOARD
    assert s.link.transport.stats.tx_dropped == 0


def test_serial_runs_are_deterministic(monkeypatch):
    _mavlink2_client(monkeypatch)

    def one() -> tuple[float, float, float, int]:
        s = SerialScenario()
        try:
            s.setpoint = (0.0, 0.0, 0.0)
            s.run(0.5)
            s.command(CMD_DO_SET_MODE, 1.0, float(MAIN_OFFBOARD), 0.0)
            s.command(CMD_ARM_DISARM, 1.0)
            s.setpoint = (1.0, 0.0, -3.0)
            s.run(4.5)
            lp = s.vehicle.local_position
            return (lp.x, lp.y, lp.z, s.link.stats.rx_messages)
        finally:
            s.close()

    first = one()
    assert first[2] < -0.5
    assert one() == first


def test_stalled_reader_does_not_block_the_vehicle_and_the_link_recovers(monkeypatch):
    """The client stops reading for 10 s (ATTITUDE at 200 Hz, ~8 kB/s): the pty fills up, the
    vehicle keeps running and counts what it could not write; once the client reads again,
    fresh telemetry arrives."""
    _mavlink2_client(monkeypatch)
    s = SerialScenario({"ATTITUDE": 200.0})
    try:
        _stall_and_recover(s)
    finally:
        s.close()


def _stall_and_recover(s: SerialScenario) -> None:
    s.run(0.5)
    stall_end_s = s.t + 10.0
    assert s.vehicle.run_for(10.0) is False
    assert s.t >= stall_end_s - 1e-6
    assert s.link.transport.stats.tx_dropped > 0
    s.run(2.0)
    fresh = s.wait_for(lambda m: m.get_type() == "ATTITUDE" and m.time_boot_ms >= stall_end_s * 1000 + 500)
    assert fresh, "no telemetry from after the stall"
    beats = [m for m in s.of_type("HEARTBEAT") if m.get_srcSystem() == 1]
    assert beats[-1].autopilot == MAV_AUTOPILOT_PX4


def test_client_reopens_the_serial_port(serial):
    s = serial
    s.run(1.0)
    s.conn.close()
    s.vehicle.run_for(1.0)
    s.conn = mavutil.mavlink_connection(s.link.transport.peer, baud=921600, dialect="common",
                                        source_system=255, source_component=191)
    s._consumed = s.conn.mav.total_bytes_sent
    s.inbox.clear()
    s._next_heartbeat_s = 0.0
    s.run(1.5)
    assert (s.link.peer_system, s.link.peer_component) == (255, 191)
    assert s.link.gcs_heartbeat_us >= 2_000_000
    assert s.wait_for(lambda m: m.get_type() == "HEARTBEAT" and m.autopilot == MAV_AUTOPILOT_PX4)
