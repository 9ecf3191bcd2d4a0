"""A USB radio unplugged and plugged in again: the vehicle's ``serial://`` link loses its
device (the pty's far end closes, the device path vanishes), keeps flying, reopens the path
when a new device appears there and MAVLink resumes (heartbeats out, commands answered).

The "radio" is a pty pair whose slave is reached through a symlink, as udev's
``/dev/serial/by-id/...`` names are; unplug = master closed and symlink removed, replug = a
fresh pty behind the same symlink."""

from __future__ import annotations

import os
import select
import time
import tty

import pytest
from pymavlink.dialects.v20 import common as mavlink2

import drivers.mavlink.serial_port as serial_port
from fcu.mavlink import open_link
from hil.clock import LockstepClock
from hil.runner import SimulatedVehicle

CMD_REQUEST_MESSAGE = 512
MSG_AUTOPILOT_VERSION = 148


class Radio:
    """The far end of the radio: a pty master behind ``path`` (a symlink to the slave)."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.master: int | None = None
        self.mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
        self.mav.robust_parsing = True

    def plug(self) -> None:
        master, slave = os.openpty()
        tty.setraw(slave)
        name = os.ttyname(slave)
        os.close(slave)
        os.set_blocking(master, False)
        if os.path.lexists(self.path):
            os.unlink(self.path)
        os.symlink(name, self.path)
        self.master = master
        self.mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
        self.mav.robust_parsing = True

    def unplug(self) -> None:
        assert self.master is not None
        os.close(self.master)
        self.master = None
        os.unlink(self.path)

    def read(self) -> list:
        out = []
        assert self.master is not None
        while select.select([self.master], [], [], 0)[0]:
            try:
                data = os.read(self.master, 65536)
            except (BlockingIOError, OSError):
                break
            if not data:
                break
            out += [m for m in self.mav.parse_buffer(data) or [] if m.get_type() != "BAD_DATA"]
        return out

    def send(self, msg) -> None:
        assert self.master is not None
        os.write(self.master, msg.pack(self.mav))
        self.mav.seq = (self.mav.seq + 1) & 0xFF

    def close(self) -> None:
        if self.master is not None:
            self.unplug()


@pytest.fixture
def rig(tmp_path, monkeypatch):
    monkeypatch.setattr(serial_port, "REOPEN_INTERVAL_S", 0.02)
    radio = Radio(str(tmp_path / "ttyRADIO"))
    radio.plug()
    link = open_link(f"serial://{radio.path}?baud=921600", "normal")
    vehicle = SimulatedVehicle(LockstepClock(), links=[link])
    yield vehicle, link, radio
    vehicle.close()
    radio.close()


def run_collect(vehicle, radio, seconds: float) -> list:
    got = []
    for _ in range(round(seconds / 0.05)):
        vehicle.run_for(0.05)
        if radio.master is not None:
            got += radio.read()
    return got


def test_link_reopens_after_unplug_and_mavlink_resumes(rig):
    vehicle, link, radio = rig
    radio.send(radio.mav.heartbeat_encode(6, 8, 0, 0, 0, 4))
    before = run_collect(vehicle, radio, 1.5)
    assert [m for m in before if m.get_type() == "HEARTBEAT"]

    radio.unplug()
    vehicle.run_for(0.5)
    assert not link.transport.is_open
    assert link.transport.stats.errors >= 1

    radio.plug()
    for _ in range(400):                       # the reopen is paced on the wall clock
        vehicle.run_for(0.01)
        if link.transport.is_open:
            break
        time.sleep(0.005)
    assert link.transport.is_open and link.transport.stats.reopens == 2

    radio.send(radio.mav.heartbeat_encode(6, 8, 0, 0, 0, 4))
    radio.send(radio.mav.command_long_encode(1, 1, CMD_REQUEST_MESSAGE, 0, MSG_AUTOPILOT_VERSION,
                                             0, 0, 0, 0, 0, 0))
    after = run_collect(vehicle, radio, 1.5)
    types = {m.get_type() for m in after}
    assert "HEARTBEAT" in types and "AUTOPILOT_VERSION" in types, types
    acks = [m for m in after if m.get_type() == "COMMAND_ACK" and m.command == CMD_REQUEST_MESSAGE]
    assert acks and acks[0].result == 0
