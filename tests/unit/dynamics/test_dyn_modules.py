"""DynamicsModule (actuator_motors → model) and GroundTruthModule (model → *_groundtruth)."""

import math

import pytest

from fcu.bus import Bus
from fcu.geo import MapProjection
from fcu.msg.actuators import ActuatorMotors
from fcu.msg.outputs import ActuatorArmed
from fcu.msg.topics import (
    actuator_armed,
    actuator_motors,
    vehicle_angular_velocity_groundtruth,
    vehicle_attitude_groundtruth,
    vehicle_global_position_groundtruth,
    vehicle_local_position_groundtruth,
)
from fcu.params import Parameters
from fcu.system_params import PARAMS as SYS_PARAMS
from hil.dynamics import DynamicsModule, Multicopter
from hil.dynamics.params import PARAMS as SIH_PARAMS
from hil.sensors import GroundTruthModule
from hil.sensors.groundtruth import PX4_SITL_HOME

TICK = 2500


def motors(bus: Bus, value: float, t: int = 0) -> None:
    bus.publish(actuator_motors, ActuatorMotors(t, control=(value,) * 4 + (float("nan"),) * 8))


def make():
    bus = Bus()
    params = Parameters([*SIH_PARAMS, *SYS_PARAMS])
    dyn = DynamicsModule(bus, params)
    return bus, params, dyn


def test_no_motor_message_keeps_vehicle_on_ground():
    bus, _, dyn = make()
    for k in range(400):
        dyn.update(k * TICK)
    assert dyn.model.position_ned == (0.0, 0.0, 0.0)
    assert dyn.model.time_s == pytest.approx(399 * TICK * 1e-6)


def test_disarmed_nan_motors_stay_on_ground_and_thrust_climbs():
    bus, _, dyn = make()
    bus.publish(actuator_motors, ActuatorMotors(0))
    for k in range(400):
        dyn.update(k * TICK)
    assert dyn.model.position_ned == (0.0, 0.0, 0.0)
    motors(bus, 0.7)
    for k in range(400, 800):
        dyn.update(k * TICK)
    assert dyn.model.position_ned[2] < -1.0


def test_long_gap_is_integrated_in_substeps():
    bus, params, dyn = make()
    ref = Multicopter()
    motors(bus, 0.7)
    dyn.update(0)
    dyn.update(20_000)
    for _ in range(8):
        ref.step((0.7,) * 4, 0.0025)
    assert dyn.model.position_ned == pytest.approx(ref.position_ned, rel=1e-12)
    dyn.update(20_000)  # same time: no step
    assert dyn.model.time_s == pytest.approx(0.02)


def test_a_real_time_tick_slightly_late_is_one_step():
    """A wall-clock tick 300 µs later than the one before is one 2.8 ms step (not two of 1.4 ms);
    beyond a quarter of a step over it is split as before."""
    bus, params, dyn = make()
    calls = []
    inner = dyn.model.step
    dyn.model.step = lambda m, dt, s=(): (calls.append(round(dt * 1e6)), inner(m, dt, s))
    motors(bus, 0.7)
    dyn.update(0)
    dyn.update(2800)
    dyn.update(2800 + 3125)
    dyn.update(2800 + 3125 + 3200)
    assert calls == [2800, 3125, 1600, 1600]


def test_param_change_rebuilds_model_constants():
    bus, params, dyn = make()
    params.set("SIH_MASS", 3.0)
    dyn.update(0)
    assert dyn.model.config.mass_kg == 3.0
    params.set("SIH_IXX", 0.0)
    dyn.update(TICK)
    assert dyn.config_error is not None and dyn.model.config.inertia[0][0] == 0.025


def gt_run(ticks: int, thrust: float = 0.0, start_z: float = 0.0):
    bus, params, dyn = make()
    gt = GroundTruthModule(bus, params, dyn.model)
    dyn.model.reset((0.0, 0.0, start_z))
    topics = (vehicle_angular_velocity_groundtruth, vehicle_attitude_groundtruth,
              vehicle_local_position_groundtruth, vehicle_global_position_groundtruth)
    subs = {t.name: bus.subscribe(t) for t in topics}
    counts = dict.fromkeys(subs, 0)
    motors(bus, thrust)
    for k in range(ticks):
        gt.update(k * TICK)
        dyn.update(k * TICK)
        for n, s in subs.items():
            if s.update() is not None:
                counts[n] += 1
    return bus, dyn, gt, counts


def test_groundtruth_rates():
    _, _, _, counts = gt_run(400)
    assert counts["vehicle_angular_velocity_groundtruth"] == 400
    assert counts["vehicle_attitude_groundtruth"] == 200
    assert counts["vehicle_local_position_groundtruth"] == 100
    assert counts["vehicle_global_position_groundtruth"] == 100


def test_groundtruth_on_ground_at_home():
    bus, _, _, _ = gt_run(8)
    lpos = bus.latest(vehicle_local_position_groundtruth)
    assert (lpos.x, lpos.y, lpos.z) == (0.0, 0.0, 0.0)
    assert lpos.dist_bottom == 0.0 and lpos.dist_bottom_valid
    assert (lpos.ref_lat, lpos.ref_lon, lpos.ref_alt) == PX4_SITL_HOME
    assert all((lpos.xy_valid, lpos.z_valid, lpos.v_xy_valid, lpos.v_z_valid, lpos.xy_global, lpos.z_global,
                lpos.heading_good_for_control))
    assert lpos.ref_timestamp_us > 0
    gpos = bus.latest(vehicle_global_position_groundtruth)
    assert (gpos.lat, gpos.lon, gpos.alt) == PX4_SITL_HOME
    assert gpos.lat_lon_valid and gpos.alt_valid


def test_groundtruth_follows_the_model_in_flight():
    bus, dyn, _, _ = gt_run(801, thrust=0.7)
    m = dyn.model
    lpos = bus.latest(vehicle_local_position_groundtruth)
    assert lpos.timestamp_us == 800 * TICK
    # ground truth is published before the dynamics step of the same tick: compare with the
    # state the model had then, i.e. one step back; a climb of a few m/s moves ~1 cm per step
    assert lpos.z == pytest.approx(m.position_ned[2], abs=0.02)
    assert lpos.z < -1.0 and lpos.vz < 0.0
    assert lpos.dist_bottom == -lpos.z
    gpos = bus.latest(vehicle_global_position_groundtruth)
    assert gpos.alt == pytest.approx(PX4_SITL_HOME[2] - lpos.z)
    lat, lon = MapProjection(*PX4_SITL_HOME[:2]).reproject(lpos.x, lpos.y)
    assert (gpos.lat, gpos.lon) == (lat, lon)
    att = bus.latest(vehicle_attitude_groundtruth)
    assert sum(v * v for v in att.q) == pytest.approx(1.0)
    rates = bus.latest(vehicle_angular_velocity_groundtruth)
    assert rates.timestamp_us == 800 * TICK and rates.valid


def test_groundtruth_heading_and_custom_home():
    bus = Bus()
    params = Parameters([*SYS_PARAMS])
    m = Multicopter()
    m.reset((10.0, -5.0, -2.0), yaw=-2.0)
    gt = GroundTruthModule(bus, params, m, home_lat_deg=-33.0, home_lon_deg=151.0, home_alt_m=10.0)
    gt.update(1000)
    lpos = bus.latest(vehicle_local_position_groundtruth)
    assert lpos.heading == pytest.approx(-2.0)
    assert (lpos.ref_lat, lpos.ref_lon, lpos.ref_alt) == (-33.0, 151.0, 10.0)
    gpos = bus.latest(vehicle_global_position_groundtruth)
    assert gpos.alt == pytest.approx(12.0) and gpos.lat > -33.0 and gpos.lon < 151.0
    assert lpos.dist_bottom == pytest.approx(2.0)


def test_angular_velocity_derivative():
    bus = Bus()
    m = Multicopter()
    gt = GroundTruthModule(bus, Parameters([]), m)
    gt.update(0)
    m.rates_frd = (0.1, 0.0, -0.2)
    gt.update(2500)
    msg = bus.latest(vehicle_angular_velocity_groundtruth)
    assert msg.xyz == (0.1, 0.0, -0.2)
    assert msg.xyz_derivative == pytest.approx((40.0, 0.0, -80.0))
    assert not any(math.isnan(v) for v in msg.xyz_derivative)


@pytest.mark.parametrize("armed, kill, termination, lockdown, flies",
                         [(True, False, False, False, True), (False, False, False, False, False),
                          (True, True, False, False, False), (True, False, True, False, False),
                          (True, False, False, True, True)])
def test_actuator_armed_gates_the_motors(armed, kill, termination, lockdown, flies):
    bus, _, dyn = make()
    bus.publish(actuator_armed, ActuatorArmed(0, armed=armed, kill=kill, termination=termination,
                                              lockdown=lockdown))
    motors(bus, 0.8)
    for k in range(200):
        dyn.update(k * TICK)
    assert (dyn.model.position_ned[2] < -0.1) == flies
