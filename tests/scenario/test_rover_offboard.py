"""Rover Offboard, lockstep, on the simulated rovers of airframes 10048 (differential), 10045
(Ackermann) and 10049 (mecanum), as the seed's Rover sections describe it:

* over MAVLink (SET_POSITION_TARGET_LOCAL_NED → TrajectorySetpoint → rover setpoints): each
  type drives a 20 m square with position setpoints, then with velocity setpoints;
  MAV_FWDEXTSP = 0 ignores them; SET_ATTITUDE_TARGET does nothing on a rover;
* through the uORB topics (what a Python user or the DDS bridge publishes): the mecanum square
  with decoupled yaw (OffboardControlMode position/velocity + attitude), each of the seed's
  rover setpoint combinations with its control flag and NaNs, checked on the vehicle's motion,
  and direct_actuator bypassing the rover module.
"""

from __future__ import annotations

import math

import pytest

from fcu.msg import NavState
from fcu.msg import topics as t
from fcu.msg.actuators import ActuatorMotors
from fcu.msg.offboard import OffboardControlMode, TrajectorySetpoint
from fcu.msg.rover import (
    RoverAttitudeSetpoint,
    RoverPositionSetpoint,
    RoverRateSetpoint,
    RoverSpeedSetpoint,
    RoverSteeringSetpoint,
    RoverThrottleSetpoint,
)
from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario

NAN = math.nan
MAIN_OFFBOARD = 6
TYPES = {"differential": 10048, "ackermann": 10045, "mecanum": 10049}
SQUARE = ((20.0, 0.0), (20.0, 20.0), (0.0, 20.0), (0.0, 0.0))


def rover(kind: str, **params) -> Scenario:
    return Scenario(VehicleConfig(airframe=TYPES[kind], params=params))


def wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def edge_distance(x: float, y: float) -> float:
    """Distance (m) of (x, y) from the nearest edge of the 20 m square."""
    best = math.inf
    for (ax, ay), (bx, by) in zip(((0.0, 0.0),) + SQUARE[:-1], SQUARE, strict=True):
        dx, dy = bx - ax, by - ay
        u = max(0.0, min(1.0, ((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy)))
        best = min(best, math.hypot(x - ax - u * dx, y - ay - u * dy))
    return best


def start_offboard_mavlink(s: Scenario) -> None:
    """Stream a position setpoint at the start, switch to Offboard, arm (a client's sequence)."""
    s.stream(lambda: s.position_sp(0, 0, 0), 0.5)
    assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
    assert [a.result for a in s.arm()] == [0]
    assert s.status.nav_state == NavState.OFFBOARD and s.status.armed


class Track:
    """Samples of the run: position, heading, speed, and the worst distance from the square."""

    def __init__(self, s: Scenario) -> None:
        self.s = s
        self.worst_edge = 0.0
        self.max_abs_z = 0.0
        self.samples: list[tuple[float, float, float, float, float]] = []

    def __call__(self) -> bool:
        p = self.s.pos
        self.worst_edge = max(self.worst_edge, edge_distance(p.x, p.y))
        self.max_abs_z = max(self.max_abs_z, abs(p.z))
        self.samples.append((self.s.t, p.x, p.y, p.heading, math.hypot(p.vx, p.vy)))
        return False


def drive_square(s: Scenario, message, track: Track, timeout_s: float = 45.0) -> list[float]:
    """Stream ``message(corner)`` at 20 Hz until each corner is within 1 m; the times (s)."""
    times = []
    for corner in SQUARE:
        def reached(c=corner) -> bool:
            track()
            return math.hypot(s.pos.x - c[0], s.pos.y - c[1]) < 1.0

        t0 = s.t
        assert s.stream(lambda c=corner: message(c), timeout_s, until=reached), (
            f"corner {corner} not reached: at {s.pos.x:.1f}, {s.pos.y:.1f}")
        times.append(s.t - t0)
    return times


@pytest.mark.parametrize("kind", list(TYPES))
def test_square_with_position_setpoints(kind):
    """Position x, y drive the square (z = −5 m in the setpoints is ignored: the rover stays on
    the ground); the rover keeps within 1.5 m of the square's edges (the differential rover
    turns on the spot at the corners, the Ackermann rover cuts them)."""
    s = rover(kind)
    try:
        start_offboard_mavlink(s)
        track = Track(s)
        times = drive_square(s, lambda c: s.position_sp(c[0], c[1], -5.0), track)
        assert max(times) < 20.0, times
        assert track.worst_edge < (3.0 if kind == "ackermann" else 1.5), track.worst_edge
        assert track.max_abs_z < 0.3  # the estimate's noise; z −5 m would be far off
        # along the legs it cruises near RO_SPEED_LIM (differential / mecanum 1.8, Ackermann 3 m/s)
        top = max(v for *_, v in track.samples)
        assert top == pytest.approx(s.vehicle.params["RO_SPEED_LIM"], rel=0.15)
    finally:
        s.close()


@pytest.mark.parametrize("kind", list(TYPES))
def test_square_with_velocity_setpoints(kind):
    """The companion steers a 1.5 m/s velocity at the next corner. Differential and Ackermann
    rovers turn to the velocity's direction (PX4: yaw = atan2(v_e, v_n)); the mecanum rover
    drives the body-axis velocity vector and turns to it as well (only the attitude flag, which
    MAVLink cannot set, decouples its yaw)."""
    s = rover(kind)
    try:
        start_offboard_mavlink(s)
        track = Track(s)

        def velocity_at(c):
            dx, dy = c[0] - s.pos.x, c[1] - s.pos.y
            d = math.hypot(dx, dy)
            return s.velocity_sp(1.5 * dx / d, 1.5 * dy / d, 0.0)

        drive_square(s, velocity_at, track, timeout_s=60.0)
        legs = [(x, y, yaw, v) for _, x, y, yaw, v in track.samples if edge_distance(x, y) < 0.5
                and min(math.hypot(x - cx, y - cy) for cx, cy in SQUARE) > 4.0]
        assert len(legs) > 100
        assert sum(abs(v - 1.5) for *_, v in legs) / len(legs) < 0.1  # 1.5 m/s on the legs
        # heading along the leg (north, east, south, west edges)
        for x, y, yaw, _ in legs:
            course = (0.0 if y < 0.5 else math.pi / 2 if x > 19.5 else math.pi if y > 19.5
                      else -math.pi / 2)
            assert abs(wrap(yaw - course)) < math.radians(15.0), (x, y, math.degrees(yaw))
    finally:
        s.close()


class BusCompanion:
    """A companion publishing on the vehicle's uORB topics at 20 Hz (what the DDS bridge does
    with a ROS 2 node's messages): ``setpoints()`` returns [(topic, message)], sent after the
    OffboardControlMode with ``flags``."""

    def __init__(self, s: Scenario, flags: dict[str, bool], setpoints) -> None:
        self.s = s
        self.flags = flags
        self.setpoints = setpoints
        self.timer = s.every(0.05, self.publish)

    def publish(self) -> None:
        bus, now = self.s.vehicle.bus, self.s.vehicle.now_us
        bus.publish(t.offboard_control_mode, OffboardControlMode(now, **self.flags))
        for topic, msg in self.setpoints(now):
            bus.publish(topic, msg)

    def start(self) -> None:
        s = self.s
        s.run(0.5)
        assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
        assert [a.result for a in s.arm()] == [0]
        assert s.status.nav_state == NavState.OFFBOARD and s.status.armed


@pytest.mark.parametrize("flag", ["position", "velocity"])
def test_mecanum_square_with_decoupled_yaw(flag):
    """OffboardControlMode position (or velocity) + attitude with TrajectorySetpoint: the
    mecanum rover drives the square while its heading stays at the commanded 45° (it drives
    forwards, sideways and backwards along the edges)."""
    s = rover("mecanum")
    yaw_sp = math.radians(45.0)
    corner = [SQUARE[0]]

    def traj(now):
        c = corner[0]
        if flag == "position":
            return [(t.trajectory_setpoint, TrajectorySetpoint(now, (c[0], c[1], 0.0), yaw=yaw_sp))]
        dx, dy = c[0] - s.pos.x, c[1] - s.pos.y
        d = max(math.hypot(dx, dy), 1e-6)
        velocity = (1.2 * dx / d, 1.2 * dy / d, 0.0)
        return [(t.trajectory_setpoint, TrajectorySetpoint(now, velocity_ned=velocity, yaw=yaw_sp))]

    try:
        BusCompanion(s, {flag: True, "attitude": True}, traj).start()
        s.run(3.0)
        yaws = []
        for c in SQUARE:
            corner[0] = c

            def reached(c=c) -> bool:
                yaws.append(s.pos.heading)
                return math.hypot(s.pos.x - c[0], s.pos.y - c[1]) < 1.0

            assert s.run(40.0, until=reached), (c, s.pos.x, s.pos.y)
        assert max(abs(wrap(y - yaw_sp)) for y in yaws) < math.radians(5.0)
    finally:
        s.close()


def rates(s: Scenario, seconds: float) -> tuple[float, float]:
    """(mean yaw rate rad/s, mean forward speed m/s) over ``seconds`` of driving."""
    yaw_rates, speeds = [], []

    def sample() -> bool:
        yaw_rates.append(s.vehicle.bus.latest(t.vehicle_angular_velocity).xyz[2])
        p = s.pos
        speeds.append(p.vx * math.cos(p.heading) + p.vy * math.sin(p.heading))
        return False

    s.run(seconds, until=sample)
    return sum(yaw_rates) / len(yaw_rates), sum(speeds) / len(speeds)


def combination(kind: str, name: str, now: int):
    """The seed's table: the published setpoints (✗ = NaN) of each combination."""
    lateral = 0.0 if kind == "mecanum" else NAN
    speed = (t.rover_speed_setpoint, RoverSpeedSetpoint(now, 1.0, lateral))
    throttle = (t.rover_throttle_setpoint, RoverThrottleSetpoint(now, 0.5, 0.0))
    heading = (t.rover_attitude_setpoint, RoverAttitudeSetpoint(now, math.pi / 2))
    no_heading = (t.rover_attitude_setpoint, RoverAttitudeSetpoint(now))
    rate = (t.rover_rate_setpoint, RoverRateSetpoint(now, 0.3))
    no_rate = (t.rover_rate_setpoint, RoverRateSetpoint(now))
    return {
        "Position": [(t.rover_position_setpoint, RoverPositionSetpoint(now, (12.0, 6.0)))],
        "Speed + Attitude": [speed, heading],
        "Speed + Rate": [speed, no_heading, rate],
        "Speed + Steering": [speed, no_heading, no_rate,
                             (t.rover_steering_setpoint, RoverSteeringSetpoint(now, 0.2))],
        "Throttle + Attitude": [throttle, heading],
        "Throttle + Rate": [throttle, rate],
        "Throttle + Steering": [throttle, (t.rover_steering_setpoint, RoverSteeringSetpoint(now, -0.2))],
    }[name]


FLAGS = {"Position": "position", "Speed + Attitude": "velocity", "Speed + Rate": "velocity",
         "Speed + Steering": "velocity", "Throttle + Attitude": "attitude", "Throttle + Rate": "body_rate",
         "Throttle + Steering": "thrust_and_torque"}


@pytest.mark.parametrize("kind", list(TYPES))
@pytest.mark.parametrize("name", list(FLAGS))
def test_seed_rover_setpoint_combination(kind, name):
    s = rover(kind)
    try:
        BusCompanion(s, {FLAGS[name]: True}, lambda now: combination(kind, name, now)).start()
        if name == "Position":
            assert s.run(30.0, until=lambda: math.hypot(s.pos.x - 12.0, s.pos.y - 6.0) < 1.0)
            s.run(3.0)
            assert math.hypot(s.pos.x - 12.0, s.pos.y - 6.0) < 1.0  # and stays there
            assert math.hypot(s.pos.vx, s.pos.vy) < 0.1
            return
        s.run(8.0)
        yaw_rate, speed = rates(s, 2.0)
        if name.endswith("Attitude"):
            assert abs(wrap(s.pos.heading - math.pi / 2)) < math.radians(3.0)
            assert abs(yaw_rate) < 0.05
        elif name.endswith("Rate"):
            # the airframes' small RO_YAW_RATE_I leaves the mecanum model ~15 % short
            assert yaw_rate == pytest.approx(0.3, abs=0.05 if kind == "mecanum" else 0.03)
        else:
            assert (yaw_rate > 0.05) if name.startswith("Speed") else (yaw_rate < -0.05)
            m = s.vehicle.bus.latest(t.actuator_motors).control
            steering = 0.2 if name.startswith("Speed") else -0.2
            if kind == "differential":
                assert m[1] - m[0] == pytest.approx(2 * steering)  # left − right
            elif kind == "ackermann":
                assert s.vehicle.bus.latest(t.actuator_servos).control[0] == pytest.approx(steering)
            else:
                assert (m[1] - m[0] + m[3] - m[2]) / 4 == pytest.approx(steering)
        if name.startswith("Speed"):
            # 10045's speed loop is feed-forward (RO_MAX_THR_SPEED 3.2, RO_SPEED_P/I 0.001)
            assert speed == pytest.approx(1.0, abs=0.2 if kind == "ackermann" else 0.1)
        else:
            assert speed > 0.3  # half throttle drives forwards
    finally:
        s.close()


def test_direct_actuator_bypasses_the_rover_module():
    s = rover("differential")
    motors = (0.5, 0.5) + (NAN,) * 10

    def direct(now):
        return [(t.actuator_motors, ActuatorMotors(now, now, 3, motors))]

    try:
        BusCompanion(s, {"direct_actuator": True}, direct).start()
        rover_module = s.vehicle.apps["rover_control"]
        s.run(5.0)
        assert s.vehicle.bus.latest(t.actuator_motors).control[:2] == (0.5, 0.5)
        assert rover_module.control_mode.flag_control_allocation_enabled is False
        yaw_rate, speed = rates(s, 1.0)
        assert speed > 0.5 and abs(yaw_rate) < 0.02  # both wheels at half: straight ahead
    finally:
        s.close()


@pytest.mark.parametrize("forward", [0, 1])
def test_mav_fwdextsp_0_ignores_mavlink_setpoints(forward):
    """MAV_FWDEXTSP 0: SET_POSITION_TARGET_LOCAL_NED publishes no trajectory_setpoint and no
    offboard_control_mode, so Offboard (selectable while disarmed, as PX4) has no signal: arming
    is denied and the rover stays. With 1 (the default) the same stream drives it."""
    s = rover("differential", MAV_FWDEXTSP=forward)
    try:
        s.stream(lambda: s.position_sp(10, 0, 0), 1.0)
        bus = s.vehicle.bus
        assert (bus.generation(t.offboard_control_mode) > 0) == bool(forward)
        assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
        armed = [a.result for a in s.arm()] == [0]
        assert armed == bool(forward)
        s.stream(lambda: s.position_sp(10, 0, 0), 5.0)
        assert (bus.generation(t.trajectory_setpoint) > 0) == bool(forward)
        assert (s.pos.x > 3.0) == bool(forward), s.pos.x
    finally:
        s.close()


def test_set_attitude_target_does_nothing_on_a_rover():
    """PX4's receiver turns SET_ATTITUDE_TARGET into vehicle_attitude_setpoint (thrust on body x
    for MAV_TYPE 10) and offboard_control_mode attitude, answers nothing (no ACK exists for
    setpoints); the rover modules do not read vehicle_attitude_setpoint: the rover stays."""
    s = rover("differential")
    try:
        start_offboard_mavlink(s)
        s.stream(lambda: s.position_sp(0, 0, 0), 2.0)
        x0, y0, yaw0 = s.pos.x, s.pos.y, s.pos.heading
        acks = len(s.client.of_type("COMMAND_ACK"))
        q = (math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4))  # yaw 90°

        def attitude():
            return s.client.mav.set_attitude_target_encode(0, 1, 1, 0b111, q, 0, 0, 0, 0.8)

        s.stream(attitude, 5.0)
        assert s.status.nav_state == NavState.OFFBOARD
        assert s.vehicle.bus.latest(t.offboard_control_mode).attitude
        assert s.vehicle.bus.latest(t.vehicle_attitude_setpoint).thrust_body[0] == pytest.approx(0.8)
        assert math.hypot(s.pos.x - x0, s.pos.y - y0) < 0.1
        assert abs(wrap(s.pos.heading - yaw0)) < math.radians(1.0)
        assert max(abs(v) for v in s.vehicle.bus.latest(t.actuator_motors).control[:2]) < 0.05
        assert len(s.client.of_type("COMMAND_ACK")) == acks
    finally:
        s.close()
