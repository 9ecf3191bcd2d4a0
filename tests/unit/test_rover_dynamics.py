"""Rover dynamics (hil.dynamics.rover): kinematics per type, PX4's actuator layout and signs,
limits, bad input, parameters, registry entries and the rover in the simulated world's sensors."""

from __future__ import annotations

import math
import random

import pytest

from fcu.bus import Bus
from fcu.msg.actuators import ActuatorMotors, ActuatorServos
from fcu.msg.topics import (
    actuator_motors,
    actuator_servos,
    sensor_accel,
    sensor_baro,
    sensor_gps,
    sensor_gyro,
    sensor_mag,
    vehicle_local_position_groundtruth,
)
from fcu.params.airframe import airframe_path, airframe_sim_model
from hil.dynamics.rover import AckermannRover, DifferentialRover, MecanumRover, RoverConfig
from hil.dynamics.rover.entries import (
    ACKERMANN_DEFAULTS,
    DIFFERENTIAL_DEFAULTS,
    MECANUM_DEFAULTS,
    ROVER_ACKERMANN,
    ROVER_DIFFERENTIAL,
    ROVER_MECANUM,
)
from hil.dynamics.rover.planar import GRAVITY, SPEED_LIMIT_MPS, YAW_RATE_LIMIT_RADPS
from hil.sensors.groundtruth import PX4_SITL_HOME
from hil.startup import SimulatedWorld, StartContext
from hil.vehicles import find_vehicle
from hil.vehicles.params import vehicle_parameters

DT = 0.0025
NAN = math.nan
MU_R_G = 0.3 * GRAVITY


def run(model, seconds: float, motors=(), servos=()) -> None:
    for _ in range(round(seconds / DT)):
        model.step(motors, DT, servos)


def config_of(defaults: dict, **changes) -> RoverConfig:
    """The RoverConfig an entry's defaults give, with ``changes``."""
    base = dict(mass_kg=defaults["SIH_MASS"], izz=defaults["SIH_IZZ"], drag_kdv=defaults.get("SIH_KDV", 1.0),
                damping_kdw=defaults["SIH_KDW"], force_max_n=defaults["EMU_RV_F_MAX"],
                wheel_speed_max_mps=defaults["EMU_RV_V_MAX"],
                wheel_base_m=defaults.get("EMU_RV_WHL_BASE", 0.321),
                wheel_track_m=defaults.get("EMU_RV_WHL_TRACK", 0.6))
    base.update(changes)
    return RoverConfig(**base)


def ackermann(**changes) -> AckermannRover:
    return AckermannRover(config_of(ACKERMANN_DEFAULTS, steer_max_rad=0.5236, **changes))


def differential(**changes) -> DifferentialRover:
    return DifferentialRover(config_of(DIFFERENTIAL_DEFAULTS, **changes))


def mecanum(**changes) -> MecanumRover:
    return MecanumRover(config_of(MECANUM_DEFAULTS, **changes))


def motor_top_speed(force: float, vmax: float, drag: float, mass: float = 20.0) -> float:
    """Root of F·(1 − u/V) = μ_r·m·g + KDV·u² (a wheel drive against SIH's friction and drag)."""
    a, b, c = drag, force / vmax, mass * MU_R_G - force
    return (-b + math.sqrt(b * b - 4.0 * a * c)) / (2.0 * a)


# --- straight line -----------------------------------------------------------------------------
def test_ackermann_top_speed_is_where_drive_friction_and_drag_balance():
    rover = ackermann()
    run(rover, 15.0, (1.0,))
    u, v = rover.velocity_body
    expected = math.sqrt((400.0 - 20.0 * MU_R_G) / 50.0)
    assert u == pytest.approx(expected, rel=1e-4) and abs(v) < 1e-12
    assert rover.position_ned[1] == 0.0 and rover.rates_frd == (0.0, 0.0, 0.0)
    run(rover, 15.0, (-1.0,))
    assert rover.velocity_body[0] == pytest.approx(-expected, rel=1e-4), "reverse: same top speed backwards"


@pytest.mark.parametrize("make, motors", [
    (differential, (1.0, 1.0)),
    (mecanum, (1.0, 1.0, 1.0, 1.0)),
], ids=["differential", "mecanum"])
def test_wheel_drive_top_speed_forward_and_backward(make, motors):
    rover = make()
    run(rover, 15.0, motors)
    expected = motor_top_speed(400.0, 2.4, 1.0)
    assert rover.velocity_body[0] == pytest.approx(expected, rel=1e-4)
    assert expected == pytest.approx(2.0, abs=0.03), "the airframes' RO_MAX_THR_SPEED at full command"
    assert abs(rover.velocity_body[1]) < 1e-12 and rover.yaw == 0.0
    run(rover, 15.0, tuple(-m for m in motors))
    assert rover.velocity_body[0] == pytest.approx(-expected, rel=1e-4)


def test_heading_rotates_the_straight_line_into_ned():
    rover = differential()
    rover.reset((5.0, -3.0, 0.0), math.radians(120.0))
    run(rover, 4.0, (1.0, 1.0))
    vn, ve, vd = rover.velocity_ned
    speed = rover.velocity_body[0]
    heading = math.radians(120.0)
    assert (vn, ve, vd) == pytest.approx((speed * math.cos(heading), speed * math.sin(heading), 0.0),
                                         abs=1e-9)
    x, y, _ = rover.position_ned
    assert math.atan2(y + 3.0, x - 5.0) == pytest.approx(math.radians(120.0), abs=1e-9)


def test_motor_lag_is_sih_t_tau():
    rover = differential(motor_tau_s=0.2)
    rover.step((1.0, 1.0), 0.2)
    assert rover.motor_outputs == pytest.approx((1.0 - math.exp(-1.0),) * 2, rel=1e-12)
    instant = differential(motor_tau_s=0.0)
    instant.step((0.5, -0.25), DT)
    assert instant.motor_outputs == (0.5, -0.25)


def test_static_friction_holds_a_weak_drive_at_rest():
    """SIH: at rest the drive must exceed μ_s·m·g (0.5·20·g = 98 N: throttle 0.245)."""
    weak = ackermann()
    run(weak, 3.0, (0.2,))
    assert weak.position_ned == (0.0, 0.0, 0.0) and weak.velocity_ned == (0.0, 0.0, 0.0)
    strong = ackermann()
    run(strong, 3.0, (0.3,))
    assert strong.velocity_body[0] > 0.1


def test_rolling_friction_stops_a_coasting_rover_without_reversing():
    rover = ackermann()
    run(rover, 5.0, (1.0,))
    run(rover, 5.0, (0.0,))
    assert rover.velocity_ned == (0.0, 0.0, 0.0) and rover.accel_ned == (0.0, 0.0, 0.0)
    x = rover.position_ned[0]
    run(rover, 2.0, (0.0,))
    assert rover.position_ned[0] == x


# --- Ackermann steering ------------------------------------------------------------------------
@pytest.mark.parametrize("wheel_base, steer", [(0.321, 1.0), (0.321, 0.5), (0.8, 1.0), (0.8, -0.4)])
def test_ackermann_turn_radius_is_wheel_base_over_steering_angle(wheel_base, steer):
    """Without the angular damper the bicycle model's steady yaw rate is u·δ/L."""
    rover = ackermann(wheel_base_m=wheel_base, damping_kdw=0.0)
    run(rover, 8.0, (0.5,), (steer,))
    u = rover.velocity_body[0]
    delta = 0.5236 * steer
    r = rover.rates_frd[2]
    assert u > 0.5 and rover.steering_angle_rad == pytest.approx(delta, rel=1e-9)
    assert u / r == pytest.approx(wheel_base / delta, rel=1e-3)
    assert math.copysign(1.0, r) == math.copysign(1.0, steer), "+ steering turns right"


def test_ackermann_yaw_rate_with_sih_damper():
    """SIH's yaw moment with SIH_KDW: r = C·L·δ / (C·L²/u + KDW) (understeer)."""
    rover = ackermann()
    run(rover, 8.0, (1.0,), (0.5,))
    u = rover.velocity_body[0]
    c, wheel_base, delta = 500.0, 0.321, 0.2618
    expected = c * wheel_base * delta / (c * wheel_base ** 2 / u + 10.0)
    assert rover.rates_frd[2] == pytest.approx(expected, rel=1e-3)


def test_ackermann_circle_is_closed():
    rover = ackermann(damping_kdw=0.0)
    run(rover, 6.0, (0.4,), (1.0,))
    u, r = rover.velocity_body[0], rover.rates_frd[2]
    speed = math.hypot(*rover.velocity_body)
    period = 2.0 * math.pi / r
    start = rover.position_ned
    run(rover, period, (0.4,), (1.0,))
    assert math.dist(start, rover.position_ned) < 0.02 * speed * period
    assert u > 0.3


def test_ackermann_reversing_turns_as_sih_or_as_a_car():
    """SIH's |u|·δ turns a reversing rover right with right steering; corrected: left."""
    sih = ackermann()
    run(sih, 5.0, (-0.6,), (1.0,))
    assert sih.velocity_body[0] < -0.5 and sih.rates_frd[2] > 0.1
    car = ackermann(sih_lateral=False)
    run(car, 5.0, (-0.6,), (1.0,))
    assert car.velocity_body[0] < -0.5 and car.rates_frd[2] < -0.1


@pytest.mark.parametrize("sih_lateral, centripetal", [(True, 2.0), (False, 1.0)], ids=["sih", "corrected"])
def test_ackermann_side_slip_in_a_steady_turn(sih_lateral, centripetal):
    """Steady lateral balance C·δ − 2·C·v/u − D·v = k·m·u·r (D: rolling friction and drag along
    the velocity): SIH's literal equations count the centripetal term twice (k = 2), the
    corrected model once."""
    rover = ackermann(sih_lateral=sih_lateral)
    run(rover, 10.0, (1.0,), (0.6,))
    (u, v), r = rover.velocity_body, rover.rates_frd[2]
    c, delta, m, speed = 500.0, 0.6 * 0.5236, 20.0, math.hypot(u, v)
    resistance = m * MU_R_G / speed + 50.0 * speed
    assert v == pytest.approx((c * delta - centripetal * m * u * r) / (2.0 * c / u + resistance), abs=1e-3)
    assert r > 1.0


def test_ackermann_no_yaw_at_standstill():
    rover = ackermann()
    run(rover, 3.0, (0.0,), (1.0,))
    assert rover.rates_frd == (0.0, 0.0, 0.0) and rover.position_ned == (0.0, 0.0, 0.0)
    assert rover.steering_angle_rad == pytest.approx(0.5236), "the wheels still steer"


def test_ackermann_steering_slew_and_lag():
    rover = ackermann(steer_rate_max_radps=2.0, motor_tau_s=0.0)
    rover.step((), DT, (1.0,))
    assert rover.steering_angle_rad == pytest.approx(2.0 * DT)
    run(rover, 0.25, (), (1.0,))
    assert rover.steering_angle_rad == pytest.approx(2.0 * (0.25 + DT)), "2 rad/s"
    run(rover, 0.05, (), (1.0,))
    assert rover.steering_angle_rad == pytest.approx(0.5236), "full angle after 0.2618 s at 2 rad/s"
    run(rover, 0.1, (), (NAN,))
    assert rover.steering_angle_rad == pytest.approx(0.5236 - 0.2, abs=1e-9), "NaN centres, at the slew rate"
    run(rover, 0.5, (), (NAN,))
    assert rover.steering_angle_rad == 0.0
    lagged = ackermann(steer_rate_max_radps=0.0, motor_tau_s=0.1)
    lagged.step((), 0.1, (1.0,))
    assert lagged.steering_angle_rad == pytest.approx(0.5236 * (1.0 - math.exp(-1.0)), rel=1e-12)


# --- differential ------------------------------------------------------------------------------
def test_differential_spins_in_place():
    rover = differential()
    rover.reset((2.0, 1.0, 0.0), 0.3)
    run(rover, 5.0, (-1.0, 1.0))
    assert rover.position_ned == (2.0, 1.0, 0.0) and rover.velocity_ned == (0.0, 0.0, 0.0)
    f, w, vmax, kdw = 400.0, 0.6, 2.4, 1.0
    expected = (0.25 * f * w * 2.0) / (0.25 * f * w * w / vmax + kdw)
    assert rover.rates_frd[2] == pytest.approx(expected, rel=1e-6)
    run(rover, 5.0, (1.0, -1.0))
    assert rover.rates_frd[2] == pytest.approx(-expected, rel=1e-6), "the other way"
    assert rover.position_ned[:2] == pytest.approx((2.0, 1.0), abs=1e-12)


def test_differential_yaw_rate_from_the_speed_difference():
    """r = (F·W/4)(c_L − c_R) / (F·W²/(4V) + KDW): left faster than right turns right."""
    rover = differential()
    run(rover, 8.0, (0.4, 0.8))
    f, w, vmax, kdw = 400.0, 0.6, 2.4, 1.0
    expected = 0.25 * f * w * 0.4 / (0.25 * f * w * w / vmax + kdw)
    assert rover.rates_frd[2] == pytest.approx(expected, rel=1e-3)
    u, v = rover.velocity_body
    assert u > 0.8 and abs(v) < 0.05 * u, "the tyres hold it from sliding sideways"
    mirrored = differential()
    run(mirrored, 8.0, (0.8, 0.4))
    assert mirrored.rates_frd[2] == pytest.approx(-rover.rates_frd[2], rel=1e-9)


# --- mecanum -----------------------------------------------------------------------------------
def test_mecanum_drives_sideways_without_turning():
    rover = mecanum()
    run(rover, 10.0, (-1.0, 1.0, 1.0, -1.0))
    u, v = rover.velocity_body
    assert v == pytest.approx(motor_top_speed(400.0, 2.4, 1.0), rel=1e-4) and abs(u) < 1e-12
    assert rover.yaw == 0.0 and rover.position_ned[0] == 0.0 and rover.position_ned[1] > 15.0
    left = mecanum()
    run(left, 3.0, (1.0, -1.0, -1.0, 1.0))
    assert left.velocity_body[1] < -1.0


def test_mecanum_diagonal():
    rover = mecanum()
    rover.reset((0.0, 0.0, 0.0), math.pi / 2)
    run(rover, 6.0, (0.0, 1.0, 1.0, 0.0))
    u, v = rover.velocity_body
    assert u == pytest.approx(v, rel=1e-12) and u > 0.5
    x, y, _ = rover.position_ned
    assert -x == pytest.approx(y, rel=1e-9) and y > 3.0, "forward-right of a rover heading east = south-east"


def test_mecanum_spin_and_decoupled_yaw():
    rover = mecanum()
    run(rover, 5.0, (-1.0, 1.0, -1.0, 1.0))
    f, arm, vmax, kdw = 400.0, 0.55, 2.4, 1.0
    expected = (0.25 * f * arm * 4.0) / (f * arm * arm / vmax + kdw)
    assert rover.rates_frd[2] == pytest.approx(expected, rel=1e-6)
    assert rover.position_ned == (0.0, 0.0, 0.0)
    both = mecanum()
    run(both, 6.0, (0.5 - 0.2, 0.5 + 0.2, 0.5 - 0.2, 0.5 + 0.2))
    assert both.rates_frd[2] > 0.1 and both.velocity_body[0] > 0.3, "x and yaw together"


# --- limits and bad input ----------------------------------------------------------------------
def test_speed_and_yaw_rate_limits():
    fast = MecanumRover(RoverConfig(force_max_n=1e6, wheel_speed_max_mps=0.0, drag_kdv=0.0, mu_rolling=0.0))
    run(fast, 1.0, (1.0, 1.0, 1.0, 1.0))
    assert fast.velocity_body[0] == SPEED_LIMIT_MPS
    spin = MecanumRover(RoverConfig(force_max_n=1e6, wheel_speed_max_mps=0.0, damping_kdw=0.0))
    run(spin, 1.0, (-1.0, 1.0, -1.0, 1.0))
    assert spin.rates_frd[2] == YAW_RATE_LIMIT_RADPS
    assert -math.pi <= spin.yaw <= math.pi


@pytest.mark.parametrize("make, n", [(ackermann, 1), (differential, 2), (mecanum, 4)],
                         ids=["ackermann", "differential", "mecanum"])
def test_commands_are_clamped_and_nan_is_stopped(make, n):
    clamped, one = make(), make()
    run(clamped, 2.0, (math.inf,) * n + (-math.inf,) * 3, (1e9,))
    run(one, 2.0, (1.0,) * n + (-1.0,) * 3, (1.0,))
    assert clamped.position_ned == one.position_ned and clamped.velocity_ned == one.velocity_ned
    assert clamped.rates_frd == one.rates_frd
    run(clamped, 10.0, (NAN,) * 12, (NAN,) * 8)
    assert clamped.velocity_ned == (0.0, 0.0, 0.0) and clamped.rates_frd == (0.0, 0.0, 0.0)
    assert all(o == 0.0 for o in clamped.motor_outputs)


@pytest.mark.parametrize("make", [ackermann, differential, mecanum],
                         ids=["ackermann", "differential", "mecanum"])
def test_long_steps_and_garbage_stay_finite(make):
    rover = make()
    rng = random.Random(11)
    odd = (NAN, math.inf, -math.inf, 1e300, -1e300, 0.7, -0.3)
    for dt in (1e-6, 0.01, 0.5, 10.0, 1000.0):
        for _ in range(20):
            rover.step(tuple(rng.choice(odd) for _ in range(rng.choice((0, 2, 4, 12)))), dt,
                       tuple(rng.choice(odd) for _ in range(rng.choice((0, 1, 8)))))
            state = (*rover.position_ned, *rover.velocity_ned, *rover.accel_ned, *rover.q, *rover.rates_frd,
                     *rover.specific_force_frd())
            assert all(math.isfinite(s) for s in state), f"dt {dt}: {state}"
            assert rover.on_ground and rover.position_ned[2] == 0.0
    with pytest.raises(ValueError):
        rover.step((), -0.1)
    with pytest.raises(ValueError):
        rover.reset((NAN, 0.0, 0.0))


# --- accelerometer -----------------------------------------------------------------------------
def test_accelerometer_reads_centripetal_and_forward_acceleration():
    rover = differential()
    rover.step((1.0, 1.0), DT)
    run(rover, 0.2, (1.0, 1.0))
    u0 = rover.velocity_body[0]
    rover.step((1.0, 1.0), DT)
    fx, fy, fz = rover.specific_force_frd()
    assert fx == pytest.approx((rover.velocity_body[0] - u0) / DT, rel=1e-6) and fx > 1.0
    assert fz == -GRAVITY and abs(fy) < 1e-9
    turning = differential()
    run(turning, 8.0, (0.4, 0.8))
    fx, fy, fz = turning.specific_force_frd()
    (u, v), r = turning.velocity_body, turning.rates_frd[2]
    assert (fx, fy) == pytest.approx((-v * r, u * r), abs=0.005), "centripetal, with the side slip"
    assert fy > 1.0 and fz == -GRAVITY


# --- parameters and entries --------------------------------------------------------------------
def test_apply_params_changes_the_constants_and_keeps_the_state():
    entry = ROVER_DIFFERENTIAL
    params = vehicle_parameters(entry)
    rover = entry.create(params)
    run(rover, 2.0, (1.0, 1.0))
    before = (rover.position_ned, rover.velocity_ned)
    params.set("EMU_RV_V_MAX", 4.0)
    rover.apply_params(params)
    assert (rover.position_ned, rover.velocity_ned) == before and rover.config.wheel_speed_max_mps == 4.0
    run(rover, 15.0, (1.0, 1.0))
    assert rover.velocity_body[0] == pytest.approx(motor_top_speed(400.0, 4.0, 1.0), rel=1e-4)
    params.set("SIH_MASS", 0.0)
    with pytest.raises(ValueError):
        rover.apply_params(params)


@pytest.mark.parametrize("entry, cls, airframe, defaults", [
    (ROVER_ACKERMANN, AckermannRover, 10045, ACKERMANN_DEFAULTS),
    (ROVER_DIFFERENTIAL, DifferentialRover, 10048, DIFFERENTIAL_DEFAULTS),
    (ROVER_MECANUM, MecanumRover, 10049, MECANUM_DEFAULTS),
], ids=["ackermann", "differential", "mecanum"])
def test_entries_are_registered_and_named_by_their_airframes(entry, cls, airframe, defaults):
    assert find_vehicle(entry.name).factory is entry.factory
    assert airframe_sim_model(airframe_path(airframe)) == entry.name
    model = entry.create(vehicle_parameters(entry))
    assert type(model) is cls and model.vehicle_type == "rover" and model.hover_thrust is None
    assert model.on_ground and model.position_ned == (0.0, 0.0, 0.0)
    assert model.config == config_of(defaults, steer_max_rad=defaults.get("EMU_RV_STR_MAX", 0.5236))
    assert model.config.sih_lateral, "PX4 SIH's equations by default"
    assert defaults["MAV_TYPE"] == 10


# --- in the simulated world --------------------------------------------------------------------
@pytest.mark.parametrize("name, motors, servos", [
    ("rover_ackermann", (1.0,), (0.1,)),
    ("rover_differential", (0.9, 1.0), ()),
    ("rover_mecanum", (-1.0, 1.0, 1.0, -1.0), ()),
])
def test_sensors_see_the_rover(name, motors, servos):
    """SimulatedWorld with a rover: ground truth, IMU, mag, baro and GPS follow the model."""
    entry = find_vehicle(name)
    params = vehicle_parameters(entry)
    model = entry.create(params)
    bus = Bus()
    world = SimulatedWorld(StartContext(bus, params, random.Random(1), PX4_SITL_HOME), model, name)
    modules = [*world.sense_modules, *world.act_modules]
    bus.publish(actuator_motors, ActuatorMotors(0, control=tuple(motors) + (NAN,) * (12 - len(motors))))
    bus.publish(actuator_servos, ActuatorServos(0, control=tuple(servos) + (NAN,) * (8 - len(servos))))
    due = [0] * len(modules)
    accel_z: list[float] = []
    gyro_z: list[float] = []
    for k in range(1, 2401):
        now = k * 2500
        for i, m in enumerate(modules):
            if now >= due[i]:
                m.update(now)
                due[i] = now + round(1e6 / m.rate_hz)
        if k > 2000:
            accel_z.append(bus.latest(sensor_accel).z)
            gyro_z.append(bus.latest(sensor_gyro).z)
    truth = bus.latest(vehicle_local_position_groundtruth)
    x, y, _ = model.position_ned
    assert math.hypot(x, y) > 3.0 and math.hypot(*model.velocity_ned) > 1.0 and model.position_ned[2] == 0.0
    assert (truth.x, truth.y, truth.z) == pytest.approx((x, y, 0.0), abs=0.1)
    gps = bus.latest(sensor_gps)
    north = math.radians(gps.latitude_deg - PX4_SITL_HOME[0]) * 6_378_137.0
    east = (math.radians(gps.longitude_deg - PX4_SITL_HOME[1]) * 6_378_137.0
            * math.cos(math.radians(PX4_SITL_HOME[0])))
    assert math.hypot(north - x, east - y) < 3.0
    assert math.hypot(gps.vel_n_m_s - model.velocity_ned[0], gps.vel_e_m_s - model.velocity_ned[1]) < 0.5
    assert sum(accel_z) / len(accel_z) == pytest.approx(-GRAVITY, abs=0.05)
    assert sum(gyro_z) / len(gyro_z) == pytest.approx(model.rates_frd[2], abs=0.05)
    assert bus.latest(sensor_baro) is not None and bus.latest(sensor_mag) is not None
