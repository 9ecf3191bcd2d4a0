"""Issue 2's lockstep scenarios: offboard climb step, hover thrust, attitude tracking, offboard
loss, all over a real MAVLink link with simulated time only."""

from __future__ import annotations

import math

from fcu.msg import NavState
from fcu.msg.topics import actuator_motors, vehicle_attitude, vehicle_status

MAIN_OFFBOARD = 6
CUSTOM_MODE_OFFBOARD = 6 << 16
CUSTOM_MODE_POSCTL = 3 << 16


def enter_offboard_armed(s, z: float = 0.0):
    """Stream a position setpoint, switch to Offboard, arm (the usual client sequence)."""
    s.stream(lambda: s.position_sp(0, 0, z, yaw=0.0), 0.5)
    assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
    s.send(s.position_sp(0, 0, z, yaw=0.0))
    assert [a.result for a in s.arm()] == [0]
    assert s.status.nav_state == NavState.OFFBOARD and s.status.armed


def test_climb_step_settles_fast_without_overshoot(scenario):
    s = scenario
    enter_offboard_armed(s)
    t0 = s.t
    zs = []

    def record():
        zs.append((s.t - t0, s.pos.z))
        return False

    s.stream(lambda: s.position_sp(0, 0, -5.0, yaw=0.0), 10.0, until=record)
    settled = [t for t, z in zs if abs(z + 5.0) > 0.3]
    settle_time = settled[-1] if settled else 0.0
    overshoot = max(0.0, -min(z for _, z in zs) - 5.0)
    assert settle_time < 8.0, f"settled only after {settle_time:.2f} s"
    assert overshoot < 1.0, f"overshoot {overshoot:.2f} m"
    assert abs(s.pos.x) < 0.3 and abs(s.pos.y) < 0.3


def test_hover_throttle_is_the_vehicles_and_the_estimator_learns_it(scenario):
    """4001's x500 hovers at 0.73 while its airframe says MPC_THR_HOVER 0.60: the motors settle
    at the model's hover thrust and mc_pos_control uses the hover-thrust estimate of it."""
    s = scenario
    enter_offboard_armed(s)
    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 10.0)
    samples = []

    def sample():
        m = s.vehicle.bus.latest(actuator_motors)
        samples.append(sum(m.control[:4]) / 4)
        return False

    s.stream(lambda: s.position_sp(0, 0, -3.0, yaw=0.0), 3.0, until=sample)
    hover = sum(samples) / len(samples)
    assert abs(hover - s.vehicle.model.hover_thrust) < 0.01, hover
    assert abs(s.vehicle.position_control.control.hover_thrust - s.vehicle.model.hover_thrust) < 0.01


def roll_of(q) -> float:
    w, x, y, z = q
    return math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))


def test_attitude_setpoint_10_deg_roll_is_tracked(scenario):
    s = scenario
    enter_offboard_armed(s)
    s.stream(lambda: s.position_sp(0, 0, -5.0, yaw=0.0), 7.0)
    half = math.radians(10.0) / 2
    q = [math.cos(half), math.sin(half), 0.0, 0.0]

    hover = s.vehicle.model.hover_thrust

    def att():
        return s.client.mav.set_attitude_target_encode(0, 1, 1, 0b111, q, 0, 0, 0, hover)

    s.stream(att, 1.5)
    errors = []

    def track():
        errors.append(abs(math.degrees(roll_of(s.vehicle.bus.latest(vehicle_attitude).q)) - 10.0))
        return False

    s.stream(att, 0.5, until=track)
    assert max(errors) < 1.0, f"roll error up to {max(errors):.2f} deg"


def test_stream_loss_switches_to_position_mode_and_holds(scenario):
    s = scenario
    enter_offboard_armed(s)
    s.stream(lambda: s.position_sp(1.0, 2.0, -5.0, yaw=0.0), 8.0)
    last_sent = s.t
    loss_t = s.vehicle.params["COM_OF_LOSS_T"]
    switched = s.run(loss_t + 0.5, until=lambda: s.status.nav_state != NavState.OFFBOARD)
    assert switched
    assert s.t - last_sent <= loss_t + 0.1 + 1e-6, f"fallback after {s.t - last_sent:.3f} s"
    assert s.status.nav_state == NavState.POSCTL and s.status.failsafe
    s.run(0.2)
    assert "Failsafe activated" in s.texts()
    held = s.pos
    s.run(5.0)
    assert math.dist((s.pos.x, s.pos.y, s.pos.z), (held.x, held.y, held.z)) < 0.5
    assert math.dist((s.pos.x, s.pos.y, s.pos.z), (1.0, 2.0, -5.0)) < 0.7
    hb = s.heartbeats()[-1]
    assert hb.custom_mode == CUSTOM_MODE_POSCTL and hb.system_status == 5


def test_runs_are_deterministic():
    from tests.scenario.harness import Scenario

    def one():
        s = Scenario()
        try:
            enter_offboard_armed(s)
            s.stream(lambda: s.position_sp(0, 0, -5.0, yaw=0.3), 3.0)
            return (s.pos.x, s.pos.y, s.pos.z, s.vehicle.bus.latest(vehicle_status).nav_state)
        finally:
            s.close()

    assert one() == one()
