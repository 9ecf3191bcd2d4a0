"""PX4's rover modules (fcu.control.rover) on the real bus, fed a hand-made vehicle state: the
setpoint hierarchy and its overriding, each of the seed's Offboard combinations, the
TrajectorySetpoint rules per type, kinematics and limits, disarm and sanity stops, the manual
and auto modes, the rover land detector and the module choice by CA_AIRFRAME.

The vehicle's response to these setpoints (driving, turning) is in
tests/scenario/test_rover_offboard.py, on the simulated rovers."""

from __future__ import annotations

import math

import pytest

from fcu.bus import Bus
from fcu.commander.control_mode import vehicle_control_mode
from fcu.control.rover import RoverAckermann, RoverDifferential, RoverMecanum, rover_module_for
from fcu.control.rover.actuators import differential_mix, mecanum_mix
from fcu.control.rover.control import (
    Pid,
    SlewRate,
    max_speed_from_distance,
    pure_pursuit_bearing,
    speed_control,
    throttle_control,
    wrap_pi,
)
from fcu.geo import MapProjection
from fcu.land_detector.module import LandDetectorModule
from fcu.land_detector.rover import RoverLandDetector
from fcu.msg import topics as t
from fcu.msg.estimate import VehicleAngularVelocity, VehicleAttitude, VehicleLocalPosition
from fcu.msg.manual import ManualControlSetpoint
from fcu.msg.offboard import OffboardControlMode, TrajectorySetpoint
from fcu.msg.outputs import ActuatorArmed
from fcu.msg.position_setpoint import (
    SETPOINT_TYPE_IDLE,
    SETPOINT_TYPE_POSITION,
    PositionSetpoint,
    PositionSetpointTriplet,
)
from fcu.msg.rover import (
    RoverAttitudeSetpoint,
    RoverPositionSetpoint,
    RoverRateSetpoint,
    RoverSpeedSetpoint,
    RoverSteeringSetpoint,
    RoverThrottleSetpoint,
)
from fcu.msg.status import VEHICLE_TYPE_ROVER, ArmingState, NavState, VehicleStatus
from hil.runner import VehicleConfig, build_parameters

NAN = math.nan
AIRFRAME = {RoverDifferential: 10048, RoverAckermann: 10045, RoverMecanum: 10049}
TYPES = (RoverDifferential, RoverAckermann, RoverMecanum)
HOME = (47.397742, 8.545594)


def quat_yaw(yaw: float) -> tuple[float, float, float, float]:
    return (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))


class Rig:
    """One rover module on a bus with the airframe's parameters; the test sets the vehicle's
    state and mode and steps the module at its 100 Hz."""

    def __init__(self, cls, **params: float) -> None:
        self.params, _ = build_parameters(VehicleConfig(airframe=AIRFRAME[cls], params=params))
        self.bus = Bus()
        self.module = cls(self.bus, self.params)
        self.now_us = 1_000_000
        self.set_state()

    def set_state(self, x: float = 0.0, y: float = 0.0, yaw: float = 0.0, vx: float = 0.0, vy: float = 0.0,
                  yaw_rate: float = 0.0) -> None:
        b, now = self.bus, self.now_us
        b.publish(t.vehicle_attitude, VehicleAttitude(now, now, quat_yaw(yaw)))
        b.publish(t.vehicle_local_position, VehicleLocalPosition(
            now, now, xy_valid=True, z_valid=True, v_xy_valid=True, v_z_valid=True, x=x, y=y, vx=vx, vy=vy,
            heading=yaw, xy_global=True, z_global=True, ref_timestamp_us=1, ref_lat=HOME[0], ref_lon=HOME[1]))
        b.publish(t.vehicle_angular_velocity, VehicleAngularVelocity(now, now, (0.0, 0.0, yaw_rate)))

    def set_mode(self, nav_state: int, armed: bool = True, ocm: OffboardControlMode | None = None) -> None:
        now = self.now_us
        arming = ArmingState.ARMED if armed else ArmingState.DISARMED
        self.bus.publish(t.vehicle_status, VehicleStatus(now, arming, nav_state, nav_state,
                                                         vehicle_type=VEHICLE_TYPE_ROVER, system_type=10))
        if ocm is not None:
            self.bus.publish(t.offboard_control_mode, ocm)
        self.bus.publish(t.vehicle_control_mode,
                         vehicle_control_mode(now, nav_state, armed, ocm, VEHICLE_TYPE_ROVER))

    def offboard(self, **flags: bool) -> None:
        self.set_mode(NavState.OFFBOARD, ocm=OffboardControlMode(self.now_us, **flags))

    def tick(self, n: int = 1) -> None:
        for _ in range(n):
            self.now_us += 10_000
            self.module.update(self.now_us)

    def publish(self, topic, msg) -> None:
        self.bus.publish(topic, msg)

    def latest(self, topic):
        return self.bus.latest(topic)

    def motors(self, n: int) -> tuple[float, ...]:
        return self.latest(t.actuator_motors).control[:n]


def kind_of(cls) -> str:
    return cls.kind


# --- the hierarchy -------------------------------------------------------------------------------

@pytest.mark.parametrize("cls", TYPES, ids=kind_of)
def test_position_setpoint_generates_speed_and_attitude_and_overrides_lower_ones(cls):
    r = Rig(cls)
    r.offboard(position=True)
    r.publish(t.rover_position_setpoint, RoverPositionSetpoint(r.now_us, (10.0, 10.0)))
    r.publish(t.rover_speed_setpoint, RoverSpeedSetpoint(r.now_us, -1.0))
    r.publish(t.rover_throttle_setpoint, RoverThrottleSetpoint(r.now_us, -0.9, 0.0))
    r.tick()
    speed = r.latest(t.rover_speed_setpoint)
    att = r.latest(t.rover_attitude_setpoint)
    if cls is RoverMecanum:  # holonomic: the speed vector points at the target, heading kept
        assert math.atan2(speed.speed_body_y, speed.speed_body_x) == pytest.approx(math.pi / 4, abs=1e-6)
        assert att.yaw_setpoint == pytest.approx(0.0)
    else:
        assert att.yaw_setpoint == pytest.approx(math.pi / 4, abs=1e-6)
    assert math.isfinite(r.latest(t.rover_rate_setpoint).yaw_rate_setpoint)
    assert r.latest(t.rover_throttle_setpoint).throttle_body_x >= 0.0  # the user's −0.9 is overridden
    assert r.latest(t.rover_steering_setpoint) is not None


@pytest.mark.parametrize("cls", TYPES, ids=kind_of)
def test_the_highest_stage_with_a_finite_setpoint_wins_until_it_gets_nan(cls):
    """Speed + Rate needs attitude NaN: a held attitude setpoint overrides the user's rate."""
    r = Rig(cls)
    r.set_state(vx=1.0)
    r.offboard(velocity=True)
    r.publish(t.rover_speed_setpoint, RoverSpeedSetpoint(r.now_us, 1.0))
    r.publish(t.rover_attitude_setpoint, RoverAttitudeSetpoint(r.now_us, 0.0))
    r.tick(5)
    r.publish(t.rover_rate_setpoint, RoverRateSetpoint(r.now_us, 0.5))
    r.tick()
    assert r.latest(t.rover_rate_setpoint).yaw_rate_setpoint == pytest.approx(0.0)  # attitude stage's
    r.publish(t.rover_attitude_setpoint, RoverAttitudeSetpoint(r.now_us, NAN))
    r.publish(t.rover_rate_setpoint, RoverRateSetpoint(r.now_us, 0.5))
    r.tick(3)
    assert r.latest(t.rover_rate_setpoint).yaw_rate_setpoint == 0.5
    assert r.module.rate_control.yaw_rate_setpoint == 0.5


# --- the seed's combinations -----------------------------------------------------------------------

SEED_COMBINATIONS = {
    # name: (OffboardControlMode flag, setpoints published (topic, message factory), stage outputs)
    "Position": ("position", [("pos", (12.0, 0.0))]),
    "Speed + Attitude": ("velocity", [("speed", 1.0), ("att", 0.5)]),
    "Speed + Rate": ("velocity", [("speed", 1.0), ("att", NAN), ("rate", 0.4)]),
    "Speed + Steering": ("velocity", [("speed", 1.0), ("att", NAN), ("rate", NAN), ("steer", 0.25)]),
    "Throttle + Attitude": ("attitude", [("thr", 0.5), ("att", 0.5)]),
    "Throttle + Rate": ("body_rate", [("thr", 0.5), ("rate", 0.4)]),
    "Throttle + Steering": ("thrust_and_torque", [("thr", 0.5), ("steer", 0.25)]),
}


def publish_rover_setpoint(r: Rig, kind: str, value) -> None:
    now = r.now_us
    if kind == "pos":
        r.publish(t.rover_position_setpoint, RoverPositionSetpoint(now, value))
    elif kind == "speed":
        lateral = 0.0 if r.module.kind == "mecanum" else NAN
        r.publish(t.rover_speed_setpoint, RoverSpeedSetpoint(now, value, lateral))
    elif kind == "att":
        r.publish(t.rover_attitude_setpoint, RoverAttitudeSetpoint(now, value))
    elif kind == "rate":
        r.publish(t.rover_rate_setpoint, RoverRateSetpoint(now, value))
    elif kind == "thr":
        r.publish(t.rover_throttle_setpoint, RoverThrottleSetpoint(now, value, 0.0))
    else:
        r.publish(t.rover_steering_setpoint, RoverSteeringSetpoint(now, value))


@pytest.mark.parametrize("cls", TYPES, ids=kind_of)
@pytest.mark.parametrize("combination", list(SEED_COMBINATIONS))
def test_each_seed_combination_reaches_the_actuators_through_the_right_stages(cls, combination):
    flag, setpoints = SEED_COMBINATIONS[combination]
    r = Rig(cls)
    r.set_state(vx=1.0)
    r.offboard(**{flag: True})
    for _ in range(30):
        for kind, value in setpoints:
            publish_rover_setpoint(r, kind, value)
        r.tick()
    given = dict(setpoints)
    rate = r.latest(t.rover_rate_setpoint)
    steer = r.latest(t.rover_steering_setpoint).normalized_steering_setpoint
    throttle = r.latest(t.rover_throttle_setpoint).throttle_body_x
    if "att" in given and given["att"] == given["att"]:
        assert rate.yaw_rate_setpoint > 0.1  # the attitude stage turns towards yaw 0.5
    if "rate" in given and given["rate"] == given["rate"]:
        assert rate.yaw_rate_setpoint == given["rate"]  # the user's rate, not overridden
        assert steer > 0.0
    if "steer" in given:
        assert steer == given["steer"]  # the user's steering reaches the actuator stage untouched
    if "thr" in given:
        assert throttle == given["thr"]
    if "speed" in given:
        assert 0.2 < throttle < 1.0  # speed 1 m/s at the measured 1 m/s: about 1/RO_MAX_THR_SPEED
    if flag == "position":
        assert throttle > 0.0 and abs(r.latest(t.rover_attitude_setpoint).yaw_setpoint) < 1e-6
    m = r.latest(t.actuator_motors)
    assert m is not None and m.timestamp_us == r.now_us
    if cls is RoverDifferential:
        right, left = m.control[:2]
        assert max(abs(left), abs(right)) <= 1.0  # the throttle gives way to the steering
        if "thr" in given:
            assert 0.0 < (left + right) / 2 <= throttle
        assert left - right == pytest.approx(2 * steer, abs=1e-6)
    elif cls is RoverAckermann:
        assert r.latest(t.actuator_servos).control[0] == pytest.approx(steer, abs=1e-6)
    else:
        rf, lf, rb, lb = m.control[:4]
        assert (lf - rf + lb - rb) / 4 == pytest.approx(steer, abs=1e-6)


def test_direct_actuator_flag_runs_no_stage():
    r = Rig(RoverDifferential)
    r.offboard(direct_actuator=True)
    r.publish(t.rover_throttle_setpoint, RoverThrottleSetpoint(r.now_us, 0.5, 0.0))
    r.publish(t.rover_steering_setpoint, RoverSteeringSetpoint(r.now_us, 0.0))
    before = r.bus.generation(t.actuator_motors)
    r.tick(10)
    assert r.bus.generation(t.actuator_motors) == before


# --- TrajectorySetpoint (deprecated path) per type ----------------------------------------------

@pytest.mark.parametrize("cls", TYPES, ids=kind_of)
def test_trajectory_position_uses_x_y_only(cls):
    r = Rig(cls)
    r.offboard(position=True)
    traj = TrajectorySetpoint(r.now_us, (5.0, -3.0, -20.0), acceleration_ned=(9.0, 9.0, 9.0))
    r.publish(t.trajectory_setpoint, traj)
    r.tick()
    sp = r.module.pos_control
    assert sp.target == (5.0, -3.0)
    assert math.isnan(sp.arrival_speed) is False and sp.arrival_speed == 0.0
    assert sp.cruising_speed == r.params["RO_SPEED_LIM"]


@pytest.mark.parametrize("cls", (RoverDifferential, RoverAckermann), ids=kind_of)
def test_trajectory_velocity_heading_follows_the_velocity(cls):
    r = Rig(cls)
    r.offboard(velocity=True)
    r.publish(t.trajectory_setpoint, TrajectorySetpoint(r.now_us, velocity_ned=(0.0, -1.5, 3.0), yaw=1.0))
    r.tick()
    assert r.module.speed_control.speed_setpoint[0] == pytest.approx(1.5)
    assert r.module.att_control.yaw_setpoint == pytest.approx(-math.pi / 2)


def test_mecanum_velocity_is_a_body_speed_vector_and_yaw_decouples_with_the_attitude_flag():
    r = Rig(RoverMecanum)
    r.set_state(yaw=math.pi / 2)
    r.offboard(velocity=True)
    r.publish(t.trajectory_setpoint, TrajectorySetpoint(r.now_us, velocity_ned=(1.0, 0.0, 0.0), yaw=0.3))
    r.tick()
    sx, sy = r.module.speed_control.speed_setpoint
    assert (sx, sy) == (pytest.approx(0.0, abs=1e-9), pytest.approx(-1.0))  # north = the rover's left
    assert r.module.att_control.yaw_setpoint == pytest.approx(0.0)  # flag velocity only: its direction
    r.offboard(velocity=True, attitude=True)
    r.publish(t.trajectory_setpoint, TrajectorySetpoint(r.now_us, velocity_ned=(1.0, 0.0, 0.0), yaw=0.3))
    r.tick()
    assert r.module.att_control.yaw_setpoint == pytest.approx(0.3)
    r.offboard(position=True, attitude=True)
    r.publish(t.trajectory_setpoint, TrajectorySetpoint(r.now_us, (10.0, 0.0, 0.0), yaw=-0.7))
    r.tick()
    assert r.module.pos_control.yaw_setpoint == pytest.approx(-0.7)
    assert r.latest(t.rover_attitude_setpoint).yaw_setpoint == pytest.approx(-0.7)


@pytest.mark.parametrize("cls", TYPES, ids=kind_of)
def test_trajectory_yaw_and_yawspeed_by_flag_and_ackermann_has_no_yaw_setpoint(cls):
    r = Rig(cls)
    r.offboard(attitude=True)
    n_att = r.bus.generation(t.rover_attitude_setpoint)
    r.publish(t.trajectory_setpoint, TrajectorySetpoint(r.now_us, yaw=1.2, yawspeed=0.4))
    r.tick()
    if cls is RoverAckermann:
        assert r.bus.generation(t.rover_attitude_setpoint) == n_att
        assert math.isnan(r.module.att_control.yaw_setpoint)
    else:
        assert r.module.att_control.yaw_setpoint == pytest.approx(1.2)
    r.offboard(body_rate=True)
    r.publish(t.trajectory_setpoint, TrajectorySetpoint(r.now_us, yaw=1.2, yawspeed=0.4))
    r.tick()
    got = r.module.rate_control.yaw_rate_setpoint
    assert math.isnan(got) if cls is RoverAckermann else got == pytest.approx(0.4)


def test_trajectory_is_converted_only_when_one_arrives():
    """Direct rover setpoints in Offboard are not overwritten by an old trajectory_setpoint."""
    r = Rig(RoverDifferential)
    r.offboard(velocity=True)
    r.publish(t.trajectory_setpoint, TrajectorySetpoint(r.now_us, velocity_ned=(1.0, 0.0, 0.0)))
    r.tick()
    r.publish(t.rover_speed_setpoint, RoverSpeedSetpoint(r.now_us, 0.3))
    r.publish(t.rover_attitude_setpoint, RoverAttitudeSetpoint(r.now_us, 1.0))
    r.tick(3)
    assert r.module.speed_control.speed_setpoint[0] == 0.3
    assert r.module.att_control.yaw_setpoint == 1.0


# --- kinematics and limits -------------------------------------------------------------------------

def test_differential_mix_gives_yaw_priority():
    assert differential_mix(0.5, 0.2) == pytest.approx((0.3, 0.7))  # (right, left)
    right, left = differential_mix(0.9, 0.4)
    assert (right, left) == pytest.approx((0.2, 1.0))
    assert differential_mix(-0.9, 0.4) == pytest.approx((-1.0, -0.2))


def test_mecanum_mix_layout_and_saturation():
    rf, lf, rb, lb = mecanum_mix(0.2, 0.3, 0.1)
    assert (rf, lf, rb, lb) == pytest.approx((-0.2, 0.6, 0.4, 0.0))
    out = mecanum_mix(0.8, 0.8, 0.2)
    assert max(abs(v) for v in out) == pytest.approx(1.0)
    assert out[1] - out[0] == pytest.approx(2 * (out[1] + out[0]) / 2 - 2 * out[0])
    assert out[2] == pytest.approx(out[1] - 2 * 0.2)  # steering kept, x = y scaled equally


def test_speed_setpoint_is_clamped_to_ro_speed_lim_and_slewed_by_ro_accel_lim():
    r = Rig(RoverDifferential)
    r.offboard(velocity=True)
    r.publish(t.rover_speed_setpoint, RoverSpeedSetpoint(r.now_us, 0.0))
    r.publish(t.rover_attitude_setpoint, RoverAttitudeSetpoint(r.now_us, 0.0))
    r.tick()
    r.publish(t.rover_speed_setpoint, RoverSpeedSetpoint(r.now_us, 10.0))
    r.tick()
    slew = r.module.speed_control.slew_x.state
    assert slew == pytest.approx(r.params["RO_ACCEL_LIM"] * 0.01)  # 3 m/s² over one 10 ms tick
    r.tick(200)
    assert r.module.speed_control.slew_x.state == pytest.approx(r.params["RO_SPEED_LIM"])


def test_yaw_rate_from_the_attitude_stage_is_limited_to_ro_yaw_rate_lim():
    r = Rig(RoverDifferential)
    r.offboard(attitude=True)
    r.publish(t.rover_attitude_setpoint, RoverAttitudeSetpoint(r.now_us, 3.0))
    r.publish(t.rover_throttle_setpoint, RoverThrottleSetpoint(r.now_us, 0.0, 0.0))
    r.tick(100)
    assert r.latest(t.rover_rate_setpoint).yaw_rate_setpoint == pytest.approx(math.radians(180.0))


def test_ackermann_yaw_rate_is_limited_by_the_steering_geometry_and_centred_at_rest():
    r = Rig(RoverAckermann, RO_YAW_RATE_P=0.0, RO_YAW_RATE_I=0.0, RO_YAW_ACCEL_LIM=-1.0)
    r.offboard(body_rate=True)
    r.publish(t.rover_rate_setpoint, RoverRateSetpoint(r.now_us, 5.0))
    r.publish(t.rover_throttle_setpoint, RoverThrottleSetpoint(r.now_us, 0.0, 0.0))
    r.tick(5)
    assert r.latest(t.rover_steering_setpoint).normalized_steering_setpoint == 0.0  # not moving
    r.publish(t.rover_throttle_setpoint, RoverThrottleSetpoint(r.now_us, 0.5, 0.0))
    r.tick(200)
    v = 0.5 * r.params["RO_MAX_THR_SPEED"]
    assert r.module.rate_control.estimated_speed == pytest.approx(v)
    # the largest feasible yaw rate needs the largest steering angle: steering 1
    assert r.latest(t.rover_steering_setpoint).normalized_steering_setpoint == pytest.approx(1.0)


def test_ackermann_servo_is_slewed_by_ra_str_rate_lim():
    r = Rig(RoverAckermann)
    r.offboard(thrust_and_torque=True)
    r.publish(t.rover_throttle_setpoint, RoverThrottleSetpoint(r.now_us, 0.0, 0.0))
    r.publish(t.rover_steering_setpoint, RoverSteeringSetpoint(r.now_us, 1.0))
    r.tick()
    per_s = math.radians(r.params["RA_STR_RATE_LIM"]) / r.params["RA_MAX_STR_ANG"]
    assert r.latest(t.actuator_servos).control[0] == pytest.approx(per_s * 0.01)
    r.tick(100)
    assert r.latest(t.actuator_servos).control[0] == pytest.approx(1.0)


def test_throttle_slew_and_speed_feed_forward():
    slew = SlewRate()
    assert throttle_control(slew, 1.0, 0.0, 3.0, 4.0, 2.0, 0.01) == pytest.approx(0.015)
    slew.force(0.5)
    assert throttle_control(slew, 0.0, 0.5, 3.0, 4.0, 2.0, 0.01) == pytest.approx(0.5 - 0.02)
    assert math.isnan(throttle_control(slew, NAN, 0.0, 3.0, 4.0, 2.0, 0.01))
    out = speed_control(SlewRate(), Pid(), 1.0, 1.0, -1.0, -1.0, 2.0, 0.01)
    assert out == pytest.approx(0.5)


def test_braking_speed_and_pure_pursuit():
    assert max_speed_from_distance(10.0, 4.0, 0.0, 0.0) == 0.0
    v = max_speed_from_distance(10.0, 4.0, 2.0, 0.0)
    assert 1.5 < v < math.sqrt(2 * 4.0 * 2.0)  # below the jerk-free bound
    # on the line, far from the target: look ahead along it
    line = ((20.0, 0.0), (0.0, 0.0))
    assert pure_pursuit_bearing(1.0, 10.0, 1.0, *line, (5.0, 0.0), 1.0) == pytest.approx(0.0)
    # 5 m off a line with a 1 m lookahead: straight back to it
    assert pure_pursuit_bearing(1.0, 10.0, 1.0, *line, (5.0, 5.0), 1.0) == pytest.approx(-math.pi / 2)
    # within the lookahead of the target: at the target
    b = pure_pursuit_bearing(1.0, 10.0, 1.0, (20.0, 0.0), (0.0, 0.0), (19.5, 0.5), 1.0)
    assert b == pytest.approx(math.atan2(-0.5, 0.5))
    assert wrap_pi(3 * math.pi) == pytest.approx(-math.pi)


def test_differential_turns_on_the_spot_for_a_large_heading_error():
    r = Rig(RoverDifferential)
    r.offboard(position=True)
    r.publish(t.rover_position_setpoint, RoverPositionSetpoint(r.now_us, (0.0, 20.0)))
    r.tick()
    assert r.latest(t.rover_speed_setpoint).speed_body_x == 0.0  # 90° > RD_TRANS_DRV_TRN
    r.set_state(yaw=math.pi / 2 - 0.1)
    r.tick()
    assert r.latest(t.rover_speed_setpoint).speed_body_x > 0.0  # 0.1 < RD_TRANS_TRN_DRV


# --- arming, sanity -------------------------------------------------------------------------------

@pytest.mark.parametrize("cls", TYPES, ids=kind_of)
def test_disarm_resets_and_stops(cls):
    r = Rig(cls)
    r.offboard(thrust_and_torque=True)
    r.publish(t.rover_throttle_setpoint, RoverThrottleSetpoint(r.now_us, 0.6, 0.0))
    r.publish(t.rover_steering_setpoint, RoverSteeringSetpoint(r.now_us, 0.2))
    r.tick(50)
    n = {RoverDifferential: 2, RoverAckermann: 1, RoverMecanum: 4}[cls]
    assert max(abs(v) for v in r.motors(n)) > 0.3
    r.set_mode(NavState.OFFBOARD, armed=False, ocm=OffboardControlMode(r.now_us, thrust_and_torque=True))
    r.tick()
    assert r.motors(n) == (0.0,) * n
    assert all(math.isnan(v) for v in r.latest(t.actuator_motors).control[n:])
    assert math.isnan(r.module.act_control.throttle[0])
    assert math.isnan(r.module.speed_control.speed_setpoint[0])
    r.set_mode(NavState.OFFBOARD, armed=True, ocm=OffboardControlMode(r.now_us, thrust_and_torque=True))
    r.tick(5)
    assert r.motors(n) == (0.0,) * n  # the old throttle is gone: it must be sent again


def test_unset_parameters_stop_the_rover_as_pxs_sanity_checks():
    r = Rig(RoverDifferential, RO_SPEED_LIM=-1.0)
    r.offboard(velocity=True)
    r.publish(t.rover_speed_setpoint, RoverSpeedSetpoint(r.now_us, 1.0))
    r.publish(t.rover_attitude_setpoint, RoverAttitudeSetpoint(r.now_us, 0.0))
    r.tick(20)
    assert r.module.sanity_failures == ["RO_SPEED_LIM"]
    assert r.motors(2) == (0.0, 0.0)
    r.offboard(thrust_and_torque=True)  # the speed stage does not run: nothing to check
    r.publish(t.rover_throttle_setpoint, RoverThrottleSetpoint(r.now_us, 0.4, 0.0))
    r.publish(t.rover_steering_setpoint, RoverSteeringSetpoint(r.now_us, 0.0))
    r.tick(100)
    assert r.module.sanity_failures == [] and r.motors(2) == pytest.approx((0.4, 0.4))


# --- manual and auto modes ---------------------------------------------------------------------------

def sticks(r: Rig, throttle: float = 0.0, roll: float = 0.0, yaw: float = 0.0) -> None:
    r.publish(t.manual_control_setpoint, ManualControlSetpoint(r.now_us, valid=True, throttle=throttle,
                                                               roll=roll, yaw=yaw))


def test_manual_maps_sticks_to_throttle_and_steering():
    r = Rig(RoverDifferential)
    r.set_mode(NavState.MANUAL)
    sticks(r, throttle=0.5, roll=1.0)
    r.tick(100)
    steering = r.latest(t.rover_steering_setpoint).normalized_steering_setpoint
    assert steering == pytest.approx(0.6)  # RD_YAW_STK_GAIN
    right, left = r.motors(2)
    assert (right, left) == pytest.approx((0.4 - 0.6, 0.4 + 0.6))  # yaw priority: throttle 0.5 → 0.4
    r = Rig(RoverMecanum)
    r.set_mode(NavState.MANUAL)
    sticks(r, throttle=0.2, roll=0.3, yaw=0.0)
    r.tick(100)
    assert r.motors(4) == pytest.approx(mecanum_mix(0.2, 0.3, 0.0))


def test_acro_maps_the_stick_to_a_yaw_rate():
    r = Rig(RoverAckermann)
    r.set_mode(NavState.ACRO)
    sticks(r, throttle=0.3, roll=-0.5)
    r.tick()
    assert r.latest(t.rover_rate_setpoint).yaw_rate_setpoint == pytest.approx(-0.5 * math.radians(180.0))


def test_stabilized_holds_the_heading_once_the_stick_is_centred():
    r = Rig(RoverDifferential)
    r.set_mode(NavState.STAB)
    r.set_state(yaw=0.4)
    sticks(r, throttle=0.5, roll=0.5)
    r.tick()
    assert math.isnan(r.latest(t.rover_attitude_setpoint).yaw_setpoint)
    sticks(r, throttle=0.5, roll=0.0)
    r.tick()
    r.set_state(yaw=0.6)
    r.tick()
    assert r.latest(t.rover_attitude_setpoint).yaw_setpoint == pytest.approx(0.4)
    assert r.latest(t.rover_rate_setpoint).yaw_rate_setpoint < 0.0


def test_position_mode_holds_the_course_with_a_line_ahead():
    r = Rig(RoverAckermann)
    r.set_mode(NavState.POSCTL)
    r.set_state(x=1.0, y=2.0, yaw=math.pi / 2)
    sticks(r, throttle=0.5)
    r.tick()
    target = r.module.pos_control.target
    assert r.module.pos_control.start == (1.0, 2.0)
    assert target == (pytest.approx(1.0), pytest.approx(2.0 + r.params["PP_LOOKAHD_MAX"]))
    assert r.module.pos_control.cruising_speed == pytest.approx(0.5 * r.params["RO_SPEED_LIM"])
    assert r.module.pos_control.arrival_speed == r.module.pos_control.cruising_speed  # no braking
    r.set_state(x=1.3, y=7.0, yaw=math.pi / 2)
    r.tick()
    ahead = 7.0 + r.params["PP_LOOKAHD_MAX"]
    assert r.module.pos_control.target == (pytest.approx(1.0), pytest.approx(ahead))
    sticks(r, throttle=0.5, roll=0.3)
    r.tick()
    assert math.isnan(r.module.pos_control.target[0])


def test_mecanum_position_mode_holds_the_line_of_the_speed_vector_and_the_heading():
    r = Rig(RoverMecanum)
    r.set_mode(NavState.POSCTL)
    r.set_state(yaw=math.pi / 2)  # facing east
    sticks(r, throttle=0.0, roll=0.5)  # sideways right: south
    r.tick()
    pc = r.module.pos_control
    assert pc.target == (pytest.approx(-r.params["PP_LOOKAHD_MAX"]), pytest.approx(0.0, abs=1e-9))
    assert pc.yaw_setpoint == pytest.approx(math.pi / 2)
    assert pc.cruising_speed == pytest.approx(0.5 * r.params["RO_SPEED_LIM"])
    r.set_state(yaw=math.pi / 2 + 0.1)
    sticks(r, throttle=0.5, roll=0.5)  # now south-east: 45° > RM_COURSE_CTL_TH, a new line
    r.tick()
    assert pc.yaw_setpoint == pytest.approx(math.pi / 2 + 0.1)
    assert math.atan2(pc.target[1], pc.target[0]) == pytest.approx(math.pi / 2 + 0.1 + math.pi / 4)


def triplet(r: Rig, north: float, east: float, valid: bool = True, kind: int = SETPOINT_TYPE_POSITION,
            speed: float = NAN) -> None:
    lat, lon = MapProjection(*HOME).reproject(north, east)
    cur = PositionSetpoint(valid=valid, type=kind, lat=lat, lon=lon, alt=488.0, cruising_speed=speed)
    prev = PositionSetpoint(valid=True, type=SETPOINT_TYPE_POSITION, lat=HOME[0], lon=HOME[1], alt=488.0)
    r.publish(t.position_setpoint_triplet, PositionSetpointTriplet(r.now_us, previous=prev, current=cur))


@pytest.mark.parametrize("nav", [NavState.AUTO_MISSION, NavState.AUTO_RTL, NavState.AUTO_LOITER])
def test_auto_modes_drive_to_the_triplets_current_setpoint(nav):
    r = Rig(RoverDifferential)
    r.set_mode(nav)
    r.set_state(x=0.0, y=0.0)
    triplet(r, 15.0, 0.0, speed=1.2)
    r.tick()
    pc = r.module.pos_control
    assert pc.target == (pytest.approx(15.0, abs=0.01), pytest.approx(0.0, abs=0.01))
    assert pc.start == (pytest.approx(0.0, abs=0.01), pytest.approx(0.0, abs=0.01))
    assert pc.cruising_speed == 1.2
    r.tick(300)
    assert r.latest(t.rover_throttle_setpoint).throttle_body_x > 0.3


def test_auto_stops_without_a_triplet_and_at_an_idle_or_invalid_setpoint():
    r = Rig(RoverMecanum)
    r.set_mode(NavState.AUTO_LOITER)
    r.tick(5)
    assert r.motors(4) == (0.0,) * 4  # nothing from the navigator yet
    r.set_state(x=3.0, y=4.0)
    triplet(r, 3.2, 4.0, kind=SETPOINT_TYPE_IDLE)  # the navigator's Hold: IDLE where it stopped
    r.tick(5)
    assert r.module.pos_control.arrival_speed == 0.0
    assert r.latest(t.rover_speed_setpoint).speed_body_x == 0.0  # within NAV_ACC_RAD: stay
    triplet(r, 15.0, 0.0, valid=False)
    r.tick()
    assert r.module.pos_control.target == (3.0, 4.0)  # an invalid current setpoint: here


def test_auto_arrival_speed_and_ackermann_corner_cutting():
    r = Rig(RoverDifferential)
    r.set_mode(NavState.AUTO_MISSION)
    proj = MapProjection(*HOME)

    def send(points, kind=SETPOINT_TYPE_POSITION):
        sps = [PositionSetpoint(valid=True, type=kind, lat=lat, lon=lon, alt=488.0)
               for lat, lon in (proj.reproject(n, e) for n, e in points)]
        r.publish(t.position_setpoint_triplet, PositionSetpointTriplet(r.now_us, *sps))
        r.tick()
        return r.module.pos_control.arrival_speed

    assert send([(0, 0), (20, 0), (40, 0)]) == pytest.approx(r.params["RO_SPEED_LIM"])  # straight on
    assert send([(0, 0), (20, 0), (20, 20)]) == 0.0  # 90° > RD_TRANS_DRV_TRN 45°: stop to turn
    assert send([(0, 0), (20, 0), (40, 0)], SETPOINT_TYPE_IDLE) == 0.0
    r = Rig(RoverAckermann, RA_ACC_RAD_MAX=3.0)
    r.set_mode(NavState.AUTO_MISSION)
    arrival = send([(0, 0), (20, 0), (20, 20)])
    p = r.params
    floor = p["RA_WHEEL_BASE"] * math.radians(p["RO_YAW_RATE_LIM"]) / math.tan(p["RA_MAX_STR_ANG"])
    assert arrival == pytest.approx(max(p["RO_MAX_THR_SPEED"] * 0.5, floor))  # 90° turn: half
    radius = 2.0 * p["RA_WHEEL_BASE"] / math.sin(p["RA_MAX_STR_ANG"]) / math.tan(math.pi / 4)
    assert r.module.pos_control.acceptance_radius == pytest.approx(min(radius, 3.0))


def test_other_modes_stop():
    r = Rig(RoverDifferential)
    r.set_mode(NavState.POSCTL)
    sticks(r, throttle=1.0)
    r.tick(50)
    r.set_mode(NavState.AUTO_LAND)
    r.tick()
    assert r.latest(t.rover_throttle_setpoint).throttle_body_x == 0.0
    assert r.latest(t.rover_steering_setpoint).normalized_steering_setpoint == 0.0


# --- land detector, module choice -----------------------------------------------------------------

def test_rover_land_detector_landed_exactly_while_disarmed():
    bus = Bus()
    params, _ = build_parameters(VehicleConfig(airframe=10048))
    ld = LandDetectorModule(bus, params, RoverLandDetector(params))
    bus.publish(t.actuator_armed, ActuatorArmed(0, armed=False))
    ld.update(10_000)
    msg = bus.latest(t.vehicle_land_detected)
    assert msg.landed and msg.ground_contact and not msg.maybe_landed and not msg.freefall
    bus.publish(t.actuator_armed, ActuatorArmed(20_000, armed=True))
    bus.publish(t.vehicle_local_position, VehicleLocalPosition(20_000, v_xy_valid=True))  # standing still
    ld.update(20_000)
    msg = bus.latest(t.vehicle_land_detected)
    assert not msg.landed and not msg.maybe_landed  # a rover is never auto-disarmed as landed


@pytest.mark.parametrize("airframe, cls", [(10048, RoverDifferential), (10045, RoverAckermann),
                                           (10049, RoverMecanum)])
def test_the_airframes_ca_airframe_picks_the_module(airframe, cls):
    params, _ = build_parameters(VehicleConfig(airframe=airframe))
    assert rover_module_for(params) is cls
    assert cls.name == f"rover_{cls.kind}"


def test_ackermann_facing_away_still_drives_the_turn_at_its_minimum_speed():
    """The heading-error speed reduction stops at the speed where full steering gives
    RO_YAW_RATE_LIM (PX4 AckermannPosControl), so a target behind the rover is reached."""
    r = Rig(RoverAckermann)
    r.offboard(position=True)
    r.publish(t.rover_position_setpoint, RoverPositionSetpoint(r.now_us, (-20.0, 0.0)))
    r.tick()
    p = r.params
    floor = p["RA_WHEEL_BASE"] * math.radians(p["RO_YAW_RATE_LIM"]) / math.tan(p["RA_MAX_STR_ANG"])
    assert r.latest(t.rover_speed_setpoint).speed_body_x == pytest.approx(floor)
    r = Rig(RoverDifferential)  # the differential rover turns on the spot instead
    r.offboard(position=True)
    r.publish(t.rover_position_setpoint, RoverPositionSetpoint(r.now_us, (-20.0, 0.0)))
    r.tick()
    assert r.latest(t.rover_speed_setpoint).speed_body_x == 0.0


def test_at_the_target_the_standing_rover_holds_where_it_stopped():
    r = Rig(RoverDifferential)
    r.offboard(position=True)
    r.publish(t.rover_position_setpoint, RoverPositionSetpoint(r.now_us, (0.3, 0.0)))
    r.tick()
    assert r.latest(t.rover_speed_setpoint).speed_body_x == 0.0  # within NAV_ACC_RAD 0.5
    assert r.module.pos_control.target == (0.0, 0.0)
