"""The external-simulator bridge over real loopback sockets, against a pymavlink "simulator".

The simulator (tests/unit/bridge/fake_simulator.py) runs its script in a thread; the vehicle runs
on :class:`hil.clock.SimulatorClock` in the test's thread, so the simulator's HIL_SENSOR time is
the only time there is. MAVLink commands are sent *by the script* and waited for in the
vehicle's socket before the next HIL_SENSOR, so every run is exactly reproducible.
"""

from __future__ import annotations

import math
import time

import pytest

from fcu.msg.topics import (
    distance_sensor,
    esc_status,
    sensor_baro,
    sensor_gps,
    sensor_mag,
    sensor_optical_flow,
    vehicle_attitude,
    vehicle_local_position,
)
from tests.unit.bridge.bridged import DT, MAV_CMD_ARM, MAV_CMD_TAKEOFF, NAN, Bridged, at_rest, make_bridged
from tests.unit.bridge.fake_simulator import FakeSimulator


@pytest.fixture
def bridged():
    yield from make_bridged()


@pytest.mark.parametrize("role", ["tcp", "tcpin", "udp"])
def test_lockstep_handshake_time_and_one_reply_per_sensor(bridged, role) -> None:
    b = bridged(role)
    n = 500

    def script(sim: FakeSimulator) -> None:
        sim.open()
        if role == "udp":  # PX4's UDP mode waits for the simulator's first datagram
            sim.send(sim.mav.heartbeat_encode(1, 0, 0, 0, 0))
        sim.wait_heartbeat()
        at_rest(sim, n - 1)
        dist = sim.mav.distance_sensor_encode(0, 10, 4000, 12, 0, 0, 25, 0)
        flow = sim.mav.hil_optical_flow_encode(0, 0, 4000, 0.01, -0.02, 0.001, 0.002, 0.0, 0, 255, 0, 0.12)
        sim.step(dist, flow, sim.hil_state(sim.t_us + DT))
        sim.disconnect()

    b.run(script)
    assert b.vehicle.bus.latest(distance_sensor).current_distance == pytest.approx(0.12)
    assert b.vehicle.bus.latest(sensor_optical_flow).pixel_flow == pytest.approx((0.01, -0.02))
    hb = b.sim.rec.heartbeats[0]
    assert hb.autopilot == 12 and hb.base_mode & 128 == 0
    cmd = b.sim.rec.commands[0]
    assert (cmd.command, cmd.param1, cmd.param2) == (511, 115, 5000)
    replies = b.sim.rec.replies
    assert len(replies) == n == b.link.stats.sensors == b.link.stats.replies
    assert [r.step for r in replies] == list(range(1, n + 1))  # each answers its own HIL_SENSOR
    assert [r.time_usec for r in replies] == [DT * k for k in range(1, n + 1)]
    assert all(r.flags == 1 and r.mode == 1 and r.controls == (0.0,) * 16 for r in replies)
    # the simulator's time is the vehicle's: step k at (k - 1) * DT, published by the first tick
    # it made due (ticks every 2.5 ms; sample times are clipped to the tick's)
    bus = b.vehicle.bus
    baro = bus.latest(sensor_baro)
    assert (n - 2) * DT < baro.timestamp_sample_us <= (n - 1) * DT
    assert baro.timestamp_sample_us <= baro.timestamp_us
    assert bus.latest(sensor_baro).pressure == pytest.approx(95460.0)
    assert bus.latest(sensor_mag).x == pytest.approx(0.21)
    g = bus.latest(sensor_gps)
    assert (g.latitude_deg, g.altitude_msl_m, g.eph, g.epv, g.fix_type) == pytest.approx(
        (47.397742, 488.0, 0.3, 0.4, 3))
    assert "Estimation: sensors (attitude: IMU + mag, position: HIL_GPS + baro)" in b.said
    est = b.vehicle.estimator  # the same estimator path as the built-in world's sensor models
    assert (est.imu_source, est.position_source) == ("sensors", "sensors")
    assert b.link.stats.bad_frames == 0 and b.link.stats.time_backwards == 0


def arm_and_takeoff_script(b: Bridged, steps_after: int = 300):
    def script(sim: FakeSimulator) -> None:
        sim.open()
        sim.wait_heartbeat()

        def on_step(i: int) -> None:
            if i == 300:
                b.command(MAV_CMD_ARM, 1.0)
            if i == 310:
                b.command(MAV_CMD_TAKEOFF, NAN, 0, 0, NAN, NAN, NAN, 2.5)
            if i == 300 + steps_after:
                b.command(MAV_CMD_ARM, 0.0, 21196.0)

        at_rest(sim, 300 + steps_after + 50, on_step=on_step)
        sim.disconnect()

    return script


def test_armed_flags_and_channel_mapping(bridged) -> None:
    b = bridged("tcp")
    b.run(arm_and_takeoff_script(b))
    replies = b.sim.rec.replies
    assert all(r.mode == 1 for r in replies[:300])
    armed = [r for r in replies if r.mode == 129]
    assert armed, f"never armed: {b.statustexts()}"
    assert all(r.flags == 1 for r in replies)
    climbing = [r for r in armed if any(c > 0.0 for c in r.controls[:4])]
    assert climbing, "motors never commanded while armed for takeoff"
    for r in armed:
        assert all(0.0 <= c <= 1.0 for c in r.controls[:4])
        assert r.controls[4:] == (0.0,) * 12
    assert replies[-1].mode == 1 and replies[-1].controls == (0.0,) * 16  # disarmed again
    esc = b.vehicle.bus.latest(esc_status)  # PX4's made-up ESC telemetry from the controls
    assert esc.esc_count == 4 and esc.esc_online_flags == 0b1111
    assert [r.actuator_function for r in esc.esc] == [101, 102, 103, 104]
    assert all(r.esc_rpm == 0 and r.esc_current == 0.0 for r in esc.esc)  # disarmed


def test_channel_mapping_follows_pwm_main_func(bridged) -> None:
    b = bridged("tcp", params={"PWM_MAIN_FUNC1": 0, "PWM_MAIN_FUNC2": 104, "PWM_MAIN_FUNC3": 103,
                               "PWM_MAIN_FUNC4": 102, "PWM_MAIN_FUNC5": 101})
    b.run(arm_and_takeoff_script(b))
    armed = [r for r in b.sim.rec.replies if r.mode == 129 and any(r.controls)]
    assert armed
    for r in armed:
        assert r.controls[0] == 0.0 and r.controls[5:] == (0.0,) * 11
        assert any(c > 0 for c in r.controls[1:5])


def test_lockstep_is_deterministic(bridged) -> None:
    runs = []
    for _ in range(2):
        b = bridged("tcp")
        b.run(arm_and_takeoff_script(b, steps_after=150))
        runs.append([(r.time_usec, r.mode, r.controls) for r in b.sim.rec.replies])
    assert runs[0] == runs[1]


def test_late_sensor_does_not_move_time_and_a_simulator_that_does_not_wait(bridged) -> None:
    b = bridged("tcp", timeout=3.0)

    def script(sim: FakeSimulator) -> None:
        sim.open()
        sim.wait_heartbeat()
        at_rest(sim, 100)
        import time as _time
        _time.sleep(0.4)  # late: below the 1 s timeout, the vehicle just waits
        at_rest(sim, 10)
        # a simulator that does not wait for the reply: two steps back to back, two replies
        before = len(sim.rec.replies)
        t1, t2 = sim.t_us + DT, sim.t_us + 2 * DT
        sim.step(sim.hil_state(t1), wait_reply=False)
        sim.step(sim.hil_state(t2), wait_reply=False)
        sim.wait_replies(before + 2)
        at_rest(sim, 10)
        sim.disconnect()

    b.run(script)
    assert b.link.stats.losses == 0 or b.said.count("Simulator lost: the simulator closed the connection; "
                                                    "outputs disarmed") == 1
    times = [r.time_usec for r in b.sim.rec.replies]
    assert times == [DT * k for k in range(1, 123)]
    assert len(b.sim.rec.replies) == b.link.stats.sensors == 122
    assert not any("no HIL_SENSOR" in s for s in b.said)


def test_disconnect_then_reconnect(bridged) -> None:
    b = bridged("tcp")  # the loss comes from the closed connection, at once
    marks: dict[str, object] = {}

    def script(sim: FakeSimulator) -> None:
        sim.open()
        sim.wait_heartbeat()
        at_rest(sim, 300, on_step=lambda i: b.command(MAV_CMD_ARM, 1.0) if i == 280 else None)
        marks["armed_replies"] = sum(r.mode == 129 for r in sim.rec.replies)
        sim.disconnect()
        import time as _time
        _time.sleep(0.8)  # the vehicle runs on the wall clock meanwhile
        sim.open()  # the emulator connects again (PX4's retry loop)
        sim.wait_heartbeat()
        sim.t_us = 0  # a restarted simulator: its time starts again
        first = len(sim.rec.replies)
        at_rest(sim, 200)
        marks["new_replies"] = sim.rec.replies[first:]
        sim.disconnect()

    b.run(script)
    assert marks["armed_replies"] > 0
    assert len(b.sim.rec.heartbeats) == 2 and len(b.sim.rec.commands) == 2  # handshake again
    assert b.said.count(f"Simulator connected (tcp -> 127.0.0.1:{b.sim.port})") >= 2
    assert "Simulator lost: the simulator closed the connection; outputs disarmed" in b.said
    texts = b.statustexts()
    assert any(t.startswith("Simulator lost") for t in texts), texts
    new = marks["new_replies"]
    assert len(new) == 200
    assert all(r.mode == 1 and r.controls == (0.0,) * 16 for r in new)  # disarmed after the loss
    assert not b.vehicle.status.armed
    # time went on monotonically through the loss and the restarted simulator clock
    att = b.vehicle.bus.latest(vehicle_attitude)
    assert att is not None and att.timestamp_us > 300 * DT + 700_000
    lpos = b.vehicle.bus.latest(vehicle_local_position)
    assert lpos.xy_valid and math.isfinite(lpos.z)


def test_without_lockstep_real_time_and_one_reply_per_sensor() -> None:
    from hil.bridge import SimulatorLink, SimulatorURL, simulator_world
    from hil.clock import RealTimeClock
    from hil.runner import SimulatedVehicle, VehicleConfig

    sim = FakeSimulator.listen(dt_us=DT)
    link = SimulatorLink(SimulatorURL.parse(f"tcp://127.0.0.1:{sim.port}?lockstep=0&timeout=3"))
    said: list[str] = []
    vehicle = SimulatedVehicle(RealTimeClock(), VehicleConfig(), world=simulator_world(link, said.append))
    n = 300  # 1.2 s: the estimation source is announced after 1 s

    def script(s: FakeSimulator) -> None:
        s.open()
        s.wait_heartbeat()
        for _ in range(n):  # a simulator on its own clock: it does not wait for the replies
            s.step(s.hil_state(s.t_us + DT), wait_reply=False)
            time.sleep(DT / 1e6)
        s.wait_replies(n, timeout=5)
        s.disconnect()

    try:
        sim.start(script)
        vehicle.run_for(10.0, until=sim.done.is_set)
        sim.join()
        replies = sim.rec.replies
        assert len(replies) == n == link.stats.sensors
        assert all(r.flags == 0 and r.mode == 1 for r in replies)  # no lockstep flag
        assert "Estimation: ground truth (HIL_STATE_QUATERNION; the simulator sends no HIL_GPS)" in said
        assert vehicle.params["EMU_EKF_SRC"] == 1  # auto put on ground truth: no HIL_GPS
        assert (vehicle.estimator.imu_source, vehicle.estimator.position_source) == ("groundtruth",) * 2
    finally:
        vehicle.close()
        sim.close()
