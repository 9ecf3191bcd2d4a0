"""fcu.estimator: truth pass-through, seeded noise, validity flags, fault injection."""

import random
import statistics

import pytest

from fcu.bus import Bus
from fcu.estimator import FAULT_KINDS, Estimator, EstimatorModule
from fcu.estimator.params import PARAMS as EST_PARAMS
from fcu.msg.actuators import ActuatorMotors
from fcu.msg.topics import (
    actuator_motors,
    vehicle_angular_velocity,
    vehicle_angular_velocity_groundtruth,
    vehicle_attitude,
    vehicle_attitude_groundtruth,
    vehicle_global_position,
    vehicle_global_position_groundtruth,
    vehicle_local_position,
    vehicle_local_position_groundtruth,
)
from fcu.params import Parameters
from fcu.system_params import PARAMS as SYS_PARAMS
from hil.dynamics import DynamicsModule
from hil.dynamics.params import PARAMS as SIH_PARAMS
from hil.sensors import GroundTruthModule

TICK = 2500
EST = (vehicle_angular_velocity, vehicle_attitude, vehicle_local_position, vehicle_global_position)
GT = (vehicle_angular_velocity_groundtruth, vehicle_attitude_groundtruth, vehicle_local_position_groundtruth,
      vehicle_global_position_groundtruth)


class Rig:
    def __init__(self, rng=None, **param_values):
        self.bus = Bus()
        self.params = Parameters([*SIH_PARAMS, *SYS_PARAMS, *EST_PARAMS])
        for k, v in param_values.items():
            self.params.set(k, v)
        self.dyn = DynamicsModule(self.bus, self.params)
        self.gt = GroundTruthModule(self.bus, self.params, self.dyn.model)
        self.ekf = EstimatorModule(self.bus, self.params, rng)
        self.t = 0
        self.counts = {t.name: 0 for t in EST}
        self._subs = {t.name: self.bus.subscribe(t) for t in EST}
        self.bus.publish(actuator_motors, ActuatorMotors(0, control=(0.62, 0.6, 0.6, 0.6)))

    def run(self, ticks: int) -> None:
        for _ in range(ticks):
            self.gt.update(self.t)
            self.ekf.update(self.t)
            self.dyn.update(self.t)
            for n, s in self._subs.items():
                if s.update() is not None:
                    self.counts[n] += 1
            self.t += TICK

    def latest(self, topic):
        return self.bus.latest(topic)


def test_zero_noise_equals_truth():
    rig = Rig()
    rig.run(801)
    for est, gt in zip(EST, GT, strict=True):
        e, g = rig.latest(est), rig.latest(gt)
        assert e is not None and g is not None
        if est is vehicle_local_position:
            assert (e.x, e.y, e.z, e.vx, e.vy, e.vz, e.ax, e.ay, e.az, e.heading) == \
                   (g.x, g.y, g.z, g.vx, g.vy, g.vz, g.ax, g.ay, g.az, g.heading)
            assert (e.ref_lat, e.ref_lon, e.ref_alt, e.dist_bottom) == \
                   (g.ref_lat, g.ref_lon, g.ref_alt, g.dist_bottom)
            assert e.z < -1.0 and e.x != 0.0  # it is flying, and tilted by the uneven motors
            assert (e.eph, e.epv) == (0.5, 0.5)
        elif est is vehicle_global_position:
            assert (e.lat, e.lon, e.alt) == (g.lat, g.lon, g.alt)
        elif est is vehicle_attitude:
            assert e.q == g.q
        else:
            assert e.xyz == g.xyz
    lpos = rig.latest(vehicle_local_position)
    assert all((lpos.xy_valid, lpos.z_valid, lpos.v_xy_valid, lpos.v_z_valid, lpos.xy_global, lpos.z_global,
                lpos.heading_good_for_control))
    gpos = rig.latest(vehicle_global_position)
    assert gpos.lat_lon_valid and gpos.alt_valid
    assert rig.counts == {"vehicle_angular_velocity": 801, "vehicle_attitude": 401,
                          "vehicle_local_position": 201, "vehicle_global_position": 201}


NOISY = {"EMU_EKF_POS_STD": 0.5, "EMU_EKF_HGT_STD": 0.2, "EMU_EKF_VEL_STD": 0.1, "EMU_EKF_ATT_STD": 0.01,
         "EMU_EKF_GYR_STD": 0.02}


def snapshot(rig):
    lp, gp, att, av = (rig.latest(t) for t in EST[2:] + EST[1:2] + EST[:1])
    return (lp.x, lp.y, lp.z, lp.vx, gp.lat, gp.lon, gp.alt, att.q, av.xyz)


def test_seeded_noise_is_reproducible():
    a, b = Rig(random.Random(42), **NOISY), Rig(random.Random(42), **NOISY)
    c = Rig(random.Random(43), **NOISY)
    for r in (a, b, c):
        r.run(40)
    assert snapshot(a) == snapshot(b)
    assert snapshot(a) != snapshot(c)
    d = Rig(random.Random(42))
    d.run(40)
    assert snapshot(d) != snapshot(a)


def test_default_rng_follows_emu_seed():
    a, b = Rig(EMU_SEED=7, **NOISY), Rig(EMU_SEED=7, **NOISY)
    a.run(12)
    b.run(12)
    assert snapshot(a) == snapshot(b)


def test_noise_statistics_and_consistent_global_position():
    rig = Rig(random.Random(1), EMU_EKF_POS_STD=0.5)
    rig.dyn.model.reset()
    rig.bus.publish(actuator_motors, ActuatorMotors(0))
    xs = []
    sub_l = rig.bus.subscribe(vehicle_local_position)
    for _ in range(2000):
        rig.run(4)
        lp = sub_l.update()
        gp = rig.latest(vehicle_global_position)
        xs.append(lp.x)
        assert lp.z == 0.0 and lp.vx == 0.0
        assert gp.lat - lp.ref_lat == pytest.approx(lp.x / 111194.93, rel=1e-3)
    assert statistics.pstdev(xs) == pytest.approx(0.5, rel=0.1)
    assert abs(statistics.fmean(xs)) < 0.05


def make_est():
    return Estimator(Parameters(EST_PARAMS))


def groundtruth_messages():
    rig = Rig()
    rig.run(5)
    return [rig.latest(t) for t in GT]


@pytest.mark.parametrize("kind, xy, z",
                         [("gps", False, True), ("position", False, False), ("height", True, False)])
def test_position_faults_clear_flags(kind, xy, z):
    av, att, lp, gp = groundtruth_messages()
    est = make_est()
    est.inject_fault(kind)
    out = est.local_position(lp, 100)
    assert (out.xy_valid, out.v_xy_valid, out.xy_global) == (xy, xy, xy)
    assert (out.z_valid, out.v_z_valid, out.z_global) == (z, z, z)
    assert out.heading_good_for_control
    g = est.global_position(gp, 100)
    assert (g.lat_lon_valid, g.alt_valid) == (xy, z)
    assert est.attitude(att, 100) is att and est.angular_velocity(av, 100) is av
    est.inject_fault(kind, active=False)
    out = est.local_position(lp, 200)
    assert out.xy_valid and out.z_valid and out.v_xy_valid and out.v_z_valid


def test_attitude_heading_gyro_stale_faults():
    av, att, lp, gp = groundtruth_messages()
    est = make_est()
    est.inject_fault("attitude")
    assert est.attitude(att, 0) is None
    assert not est.local_position(lp, 0).heading_good_for_control
    assert est.local_position(lp, 0).xy_valid
    est.clear_faults()
    est.inject_fault("heading")
    assert est.attitude(att, 0) is att and not est.local_position(lp, 0).heading_good_for_control
    est.clear_faults()
    est.inject_fault("gyro")
    assert est.angular_velocity(av, 0) is None and est.attitude(att, 0) is att
    est.clear_faults()
    est.inject_fault("stale")
    assert [est.angular_velocity(av, 0), est.attitude(att, 0), est.local_position(lp, 0),
            est.global_position(gp, 0)] == [None] * 4


def test_fault_from_a_given_time_through_the_module():
    rig = Rig()
    rig.ekf.inject_fault("gps", at_us=1_000_000)
    rig.run(400)
    assert rig.latest(vehicle_local_position).xy_valid
    rig.run(8)
    lp = rig.latest(vehicle_local_position)
    assert not lp.xy_valid and lp.z_valid and lp.v_z_valid
    assert not rig.latest(vehicle_global_position).lat_lon_valid
    assert rig.ekf.estimator.active_faults(rig.t) == {"gps"}
    rig.ekf.inject_fault("attitude")
    before = rig.counts["vehicle_attitude"]
    rig.run(8)
    assert rig.counts["vehicle_attitude"] == before
    rig.ekf.clear_faults()
    rig.run(8)
    assert rig.counts["vehicle_attitude"] == before + 4
    assert rig.latest(vehicle_local_position).xy_valid


def test_unknown_fault_is_an_error():
    with pytest.raises(ValueError, match="unknown fault"):
        make_est().inject_fault("compass")
    assert set(FAULT_KINDS) >= {"gps", "position", "attitude"}


def test_noise_parameters_apply_at_runtime():
    av, att, lp, gp = groundtruth_messages()
    params = Parameters(EST_PARAMS)
    est = Estimator(params, random.Random(5))
    assert est.local_position(lp, 0).x == lp.x
    params.set("EMU_EKF_POS_STD", 1.0)
    params.set("EMU_EKF_ATT_STD", 0.1)
    params.set("EMU_EKF_EPH", 3.0)
    out = est.local_position(lp, 0)
    assert out.x != lp.x and out.z == lp.z and out.eph == 3.0
    assert est.attitude(att, 0).q != att.q
