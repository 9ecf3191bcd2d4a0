"""Bad input from an external simulator: NaN fields, time going backwards, garbage bytes, a
simulator that never sends or stops. Each gets a clear message, outputs stay or go disarmed, and
the loop goes on."""

from __future__ import annotations

import time

import pytest

from fcu.msg.topics import sensor_accel, sensor_baro, vehicle_attitude
from tests.unit.bridge.bridged import DT, MAV_CMD_ARM, NAN, Bridged, at_rest, make_bridged
from tests.unit.bridge.fake_simulator import FakeSimulator


@pytest.fixture
def bridged():
    yield from make_bridged()


def open_and_rest(sim: FakeSimulator, steps: int = 300) -> None:
    sim.open()
    sim.wait_heartbeat()
    at_rest(sim, steps)


def test_nan_fields_are_dropped_group_by_group(bridged) -> None:
    b: Bridged = bridged("tcp")

    def script(sim: FakeSimulator) -> None:
        open_and_rest(sim, 100)
        for _ in range(50):
            t = sim.t_us + DT
            sim.step(sim.hil_state(t, q=(NAN, 0.0, 0.0, 0.0)),
                     sensor=sim.hil_sensor(t, accel=(NAN, 0.0, -9.8), mag=(NAN, NAN, NAN), abs_pressure=NAN,
                                           temperature=NAN))
        at_rest(sim, 20)
        sim.disconnect()

    b.run(script)
    rejected = b.vehicle.world.sense.decoder.rejected
    assert rejected == {"accel": 50, "mag": 50, "baro": 50, "hil_state_quaternion": 50}
    assert len(b.sim.rec.replies) == 170 == b.link.stats.sensors  # still one reply per HIL_SENSOR
    bus = b.vehicle.bus
    assert bus.latest(sensor_accel).z == pytest.approx(-9.80665, abs=1e-4)
    assert bus.latest(sensor_baro).temperature == 20.0  # a NaN temperature keeps the last one
    assert all(r.mode == 1 and r.controls == (0.0,) * 16 for r in b.sim.rec.replies)


def test_time_going_backwards_is_dropped_and_reported(bridged) -> None:
    b: Bridged = bridged("tcp")

    def script(sim: FakeSimulator) -> None:
        open_and_rest(sim, 100)
        t_before = sim.t_us
        sim.t_us -= 3 * DT  # three steps back (one sample), then on from where it was
        sim.step(sim.hil_state(sim.t_us + DT))
        sim.t_us = t_before
        at_rest(sim, 50)
        sim.disconnect()

    b.run(script)
    assert b.link.stats.time_backwards == 1
    assert len(b.sim.rec.replies) == 151  # the dropped sample was still answered
    assert any(s.startswith("Simulator time went back") for s in b.said)
    assert any(t.startswith("Simulator time went back") for t in b.statustexts())
    att = b.vehicle.bus.latest(vehicle_attitude)
    assert att is not None and att.timestamp_us >= 140 * DT  # time went on after the bad sample


def test_garbage_bytes_between_frames(bridged) -> None:
    b: Bridged = bridged("tcp")
    rng = __import__("random").Random(7)

    def script(sim: FakeSimulator) -> None:
        sim.open()
        sim.wait_heartbeat()
        for i in range(200):
            if i % 10 == 5:
                sim.send_bytes(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 80))))
            if i % 50 == 25:
                frame = sim.hil_sensor(sim.t_us).pack(sim.mav)
                sim.send_bytes(frame[: len(frame) // 2])  # a truncated frame
            t = sim.t_us + DT
            try:  # garbage that looks like a frame start can swallow the next real frame:
                sim.step(sim.hil_state(t), timeout=0.15)  # go on after a poll timeout, as Gazebo
            except TimeoutError:
                pass
        sim.disconnect()

    b.run(script)
    stats = b.link.stats
    assert stats.bad_frames > 0
    assert stats.sensors >= 170 and stats.losses <= 1  # (1: the final disconnect)
    assert len(b.sim.rec.replies) == stats.sensors  # one reply for every HIL_SENSOR that got through


def test_simulator_that_never_sends(bridged) -> None:
    b: Bridged = bridged("tcp", timeout=0.3)

    def script(sim: FakeSimulator) -> None:
        sim.open()
        sim.wait_heartbeat()
        time.sleep(1.5)  # connected, silent
        sim.disconnect()

    t0 = time.monotonic()
    b.run(script)
    assert time.monotonic() - t0 < 10
    assert b.link.stats.sensors == 0 and not b.link.started
    assert any(s.startswith("No HIL_SENSOR from the simulator yet") for s in b.said), b.said
    assert any(t.startswith("No HIL_SENSOR from the simulator yet") for t in b.statustexts())
    assert b.sim.rec.replies == []
    assert b.clock.fallback and b.vehicle.now_us > 1_000_000  # the loop ran on the wall clock
    assert not b.vehicle.status.armed


def test_no_simulator_listening_at_all() -> None:
    probe = FakeSimulator.listen()
    port = probe.port
    probe.close()  # nobody listens on this port now
    from hil.bridge import SimulatorLink, SimulatorURL, simulator_world
    from hil.clock import SimulatorClock
    from hil.runner import SimulatedVehicle

    said: list[str] = []
    link = SimulatorLink(SimulatorURL.parse(f"tcp://127.0.0.1:{port}?timeout=0.2"))
    v = SimulatedVehicle(SimulatorClock(link), world=simulator_world(link, said.append))
    try:
        v.run_for(0.6)
        assert any(s.startswith("No HIL_SENSOR from the simulator yet") for s in said)
        assert not link.connection.connected and v.now_us >= 500_000  # ran on the wall clock
    finally:
        v.close()


def test_simulator_that_stops_while_armed(bridged) -> None:
    b: Bridged = bridged("udp", timeout=1.0)  # UDP: no disconnect to see, only silence
    state: dict[str, object] = {}

    def script(sim: FakeSimulator) -> None:
        sim.open()
        sim.send(sim.mav.heartbeat_encode(1, 0, 0, 0, 0))
        sim.wait_heartbeat()
        at_rest(sim, 320, on_step=lambda i: b.command(MAV_CMD_ARM, 1.0) if i == 300 else None)
        state["armed"] = sim.rec.replies[-1].mode
        time.sleep(3.0)  # stops answering: lost after 1 s, then the estimates age out (1 s)

    b.run(script)
    assert state["armed"] == 129
    assert "Simulator lost: no HIL_SENSOR for 1 s; outputs disarmed" in b.said
    assert any(t.startswith("Simulator lost") for t in b.statustexts())
    assert not b.vehicle.status.armed  # forced disarm
    flags = b.vehicle.commander.core.checks.flags
    assert flags.attitude_invalid and flags.local_position_invalid  # the estimates aged out
