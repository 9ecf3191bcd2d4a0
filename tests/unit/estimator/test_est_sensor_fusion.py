"""The sensor-fed estimator: accuracy against the truth on a kinematic flight, source selection
(EMU_EKF_SRC), validity on sensor loss, faults on the sensor path, the attitude filter alone."""

from __future__ import annotations

import math
import random

import pytest

from fcu.bus import Bus
from fcu.estimator import EstimatorModule
from fcu.estimator.attitude_filter import AttitudeFilter
from fcu.estimator.geomag import SITL_HOME_FIELD
from fcu.estimator.params import PARAMS as EST_PARAMS
from fcu.msg.topics import (
    vehicle_angular_velocity,
    vehicle_attitude,
    vehicle_attitude_groundtruth,
    vehicle_global_position,
    vehicle_global_position_groundtruth,
    vehicle_local_position,
    vehicle_local_position_groundtruth,
)
from fcu.params import Parameters
from fcu.system_params import PARAMS as SYS_PARAMS
from hil.dynamics import Multicopter
from hil.sensors import GroundTruthModule
from hil.sensors.baro import BaroSimModule
from hil.sensors.gps import GpsSimModule
from hil.sensors.imu import ImuSimModule
from hil.sensors.mag import MagSimModule
from hil.sensors.params import PARAMS as SENSOR_PARAMS

G = 9.80665
TICK = 2500
ESTIMATES = (vehicle_attitude, vehicle_local_position, vehicle_angular_velocity)
HOME = (47.397742, 8.545594, 488.0)


def quat(roll: float, yaw: float, pitch: float = 0.0) -> tuple[float, float, float, float]:
    """ZYX Euler angles → q (w, x, y, z)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)


class KinematicFlight:
    """Truth set analytically each tick, as a multicopter flies it: a circle of ``radius_m`` at
    ``omega`` rad/s at ground level, yawing at ``yaw_rate`` rad/s, tilted so that the thrust
    gives the acceleration, with a ±``wobble_deg`` roll wobble at 0.3 Hz on top; body rates from
    the attitude's derivative (the sensors only see these kinematics). ``moving`` False: at rest."""

    def __init__(self, model: Multicopter, moving: bool = True, radius_m: float = 3.0, omega: float = 0.5,
                 yaw_rate: float = 0.2, wobble_deg: float = 5.0) -> None:
        self.model = model
        self.moving = moving
        self.r, self.w, self.yaw_rate, self.wobble = radius_m, omega, yaw_rate, math.radians(wobble_deg)

    def attitude(self, t: float) -> tuple[float, float, float, float]:
        w, r = self.w, self.r
        ax, ay = -r * w * w * math.cos(w * t), -r * w * w * math.sin(w * t)
        yaw = self.yaw_rate * t
        fwd = ax * math.cos(yaw) + ay * math.sin(yaw)
        right = -ax * math.sin(yaw) + ay * math.cos(yaw)
        pitch = -math.atan2(fwd, G)
        roll = math.atan2(right, math.hypot(G, fwd)) + self.wobble * math.sin(2 * math.pi * 0.3 * t)
        return quat(roll, yaw, pitch)

    def set(self, t: float) -> None:
        m = self.model
        if not self.moving:
            m.position_ned, m.velocity_ned, m.accel_ned = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
            m.q, m.rates_frd = (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
            return
        w, r = self.w, self.r
        m.position_ned = (r * math.cos(w * t) - r, r * math.sin(w * t), 0.0)
        m.velocity_ned = (-r * w * math.sin(w * t), r * w * math.cos(w * t), 0.0)
        m.accel_ned = (-r * w * w * math.cos(w * t), -r * w * w * math.sin(w * t), 0.0)
        m.q = q = self.attitude(t)
        h = 1e-4
        q1, q0 = self.attitude(t + h), self.attitude(t - h)
        dq = tuple((a - b) / (2 * h) for a, b in zip(q1, q0, strict=True))
        qw, qx, qy, qz = q
        dw, dx, dy, dz = dq
        # ω_body = 2 · conj(q) ⊗ dq/dt (vector part)
        m.rates_frd = (2 * (qw * dx - qx * dw - qy * dz + qz * dy),
                       2 * (qw * dy + qx * dz - qy * dw - qz * dx),
                       2 * (qw * dz - qx * dy + qy * dx - qz * dw))
        m.on_ground = False


class Rig:
    def __init__(self, sensors: bool = True, seed: int = 2, moving: bool = True, flight: dict | None = None,
                 **param_values) -> None:
        self.bus = bus = Bus()
        self.params = params = Parameters([*SYS_PARAMS, *EST_PARAMS, *SENSOR_PARAMS])
        for k, v in param_values.items():
            params.set(k, v)
        self.model = Multicopter()
        self.flight = KinematicFlight(self.model, moving, **(flight or {}))
        rng = random.Random(seed)
        self.gt = GroundTruthModule(bus, params, self.model, *HOME)
        self.sensors = [ImuSimModule(bus, params, self.model, rng),
                        MagSimModule(bus, params, self.model, rng),
                        BaroSimModule(bus, params, self.model, rng, HOME[2]),
                        GpsSimModule(bus, params, self.model, rng, *HOME)] if sensors else []
        self.ekf = EstimatorModule(bus, params, rng)
        self.modules = [self.gt, *self.sensors, self.ekf]
        self._due = [0] * len(self.modules)
        self.t = 0

    def run(self, seconds: float, each=None) -> None:
        for _ in range(round(seconds * 400)):
            self.flight.set(self.t * 1e-6)
            for i, m in enumerate(self.modules):
                if self.t >= self._due[i]:
                    self._due[i] += round(1e6 / m.rate_hz)
                    m.update(self.t)
            if each is not None:
                each()
            self.t += TICK

    def sensor(self, cls):
        return next(m for m in self.sensors if isinstance(m, cls))

    def latest(self, topic):
        return self.bus.latest(topic)


def tilt_yaw_error_deg(q_est, q_true) -> tuple[float, float]:
    def eul(q):
        w, x, y, z = q
        return (math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
                math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x)))),
                math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
    a, b = eul(q_est), eul(q_true)
    dyaw = (a[2] - b[2] + math.pi) % (2 * math.pi) - math.pi
    return math.degrees(math.hypot(a[0] - b[0], a[1] - b[1])), abs(math.degrees(dyaw))


def max_errors(rig: Rig, seconds: float) -> dict[str, float]:
    errs = {"tilt": 0.0, "yaw": 0.0, "pos": 0.0, "vel": 0.0, "rate": 0.0}

    def check():
        att, lp = rig.latest(vehicle_attitude), rig.latest(vehicle_local_position)
        av = rig.latest(vehicle_angular_velocity)
        m = rig.model
        tilt, yaw = tilt_yaw_error_deg(att.q, m.q)
        errs["tilt"] = max(errs["tilt"], tilt)
        errs["yaw"] = max(errs["yaw"], yaw)
        errs["pos"] = max(errs["pos"], math.dist((lp.x, lp.y, lp.z), m.position_ned))
        errs["vel"] = max(errs["vel"], math.dist((lp.vx, lp.vy, lp.vz), m.velocity_ned))
        errs["rate"] = max(errs["rate"], math.dist(av.xyz, m.rates_frd))

    rig.run(seconds, check)
    return errs


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_hover_estimate_tracks_the_truth(seed):
    """In place, yawing at 0.2 rad/s with a ±5° roll wobble: PX4-SITL-tight tracking."""
    rig = Rig(seed=seed, flight={"radius_m": 0.0})
    rig.run(5.0)  # alignment and convergence
    errs = max_errors(rig, 40.0)
    assert rig.ekf.imu_source == rig.ekf.position_source == "sensors"
    assert errs["tilt"] < 0.5 and errs["yaw"] < 1.0, errs
    assert errs["pos"] < 0.3 and errs["vel"] < 0.1, errs
    assert errs["rate"] < 0.05, errs  # gyro white noise 0.0068 rad/s per axis, bias removed
    lp = rig.latest(vehicle_local_position)
    assert lp.xy_valid and lp.z_valid and lp.v_xy_valid and lp.v_z_valid and lp.heading_good_for_control
    assert lp.xy_global and lp.z_global and lp.dist_bottom_valid
    assert lp.ref_lat == pytest.approx(HOME[0], abs=1e-6) and lp.ref_alt == pytest.approx(HOME[2], abs=0.2)
    gp, gt = rig.latest(vehicle_global_position), rig.bus.latest(vehicle_global_position_groundtruth)
    assert (gp.lat, gp.lon) == pytest.approx((gt.lat, gt.lon), abs=3e-6)
    assert gp.alt == pytest.approx(gt.alt, abs=0.3)
    assert 0.3 < lp.eph < 1.0 and 0.5 < lp.epv < 1.5


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_circle_estimate_tracks_the_truth(seed):
    """A sustained 0.75 m/s² turn (3 m circle at 0.5 rad/s) while yawing: position and velocity
    stay SITL-tight; attitude errors reach ~0.9° tilt and ~4° heading (measured max over seeds
    1-3), because the heading fusion is magnetometer-only and a heading error turns the
    sustained acceleration into a tilt error (PX4's EKF2 also fuses GNSS velocity for heading;
    this filter does not). Transient manoeuvres, as the scenario tests fly, stay far below."""
    rig = Rig(seed=seed)
    rig.run(8.0)
    errs = max_errors(rig, 40.0)
    assert errs["tilt"] < 1.2 and errs["yaw"] < 5.0, errs
    assert errs["pos"] < 0.3 and errs["vel"] < 0.15, errs


def test_gyro_bias_is_learnt():
    rig = Rig(seed=4, moving=False)
    rig.run(30.0)
    true_bias = rig.sensor(ImuSimModule).gyro_bias
    est = rig.ekf.fusion.att.bias
    assert max(abs(b) for b in true_bias) > 1e-3  # a turn-on bias of ~0.1 °/s
    assert max(abs(a - b) for a, b in zip(est, true_bias, strict=True)) < 5e-4  # learnt to 0.03 °/s
    av = rig.latest(vehicle_angular_velocity)
    assert max(abs(v) for v in av.xyz) < 0.03


def test_without_sensors_the_ground_truth_is_passed_through():
    rig = Rig(sensors=False)
    rig.run(2.0)
    assert rig.ekf.imu_source == rig.ekf.position_source == "groundtruth"
    lp = rig.latest(vehicle_local_position)
    gt = rig.latest(vehicle_local_position_groundtruth)
    assert (lp.x, lp.y, lp.z, lp.vx, lp.vy, lp.vz) == (gt.x, gt.y, gt.z, gt.vx, gt.vy, gt.vz)
    assert rig.latest(vehicle_attitude) is rig.latest(vehicle_attitude_groundtruth)


def test_emu_ekf_src_1_ignores_the_sensors():
    rig = Rig(EMU_EKF_SRC=1)
    rig.run(2.0)
    assert rig.ekf.imu_source == rig.ekf.position_source == "groundtruth"
    assert rig.latest(vehicle_attitude) is rig.latest(vehicle_attitude_groundtruth)


def test_emu_ekf_src_2_without_sensors_publishes_nothing():
    rig = Rig(sensors=False, EMU_EKF_SRC=2)
    rig.run(1.0)
    assert all(rig.latest(t) is None for t in ESTIMATES)


def test_gps_loss_dead_reckons_then_invalidates_horizontal_only():
    rig = Rig(moving=False)
    rig.run(5.0)
    rig.sensor(GpsSimModule).inject_failure("gps", "off")
    rig.run(4.5)
    lp = rig.latest(vehicle_local_position)
    assert lp.xy_valid and lp.eph > 4.0  # dead reckoning, eph growing
    rig.run(1.0)
    lp = rig.latest(vehicle_local_position)
    assert not lp.xy_valid and not lp.v_xy_valid and not lp.xy_global
    assert lp.z_valid and lp.z_global  # baro keeps the height
    assert not rig.latest(vehicle_global_position).lat_lon_valid
    rig.sensor(GpsSimModule).inject_failure("gps", "ok")
    rig.run(0.5)
    assert rig.latest(vehicle_local_position).xy_valid


def test_baro_loss_with_gps_height_reference_keeps_height():
    rig = Rig(moving=False)
    rig.run(3.0)
    rig.sensor(BaroSimModule).inject_failure("baro", "off")
    rig.run(8.0)
    lp = rig.latest(vehicle_local_position)
    assert lp.z_valid and abs(lp.z) < 0.3


def test_baro_height_reference_without_gps():
    rig = Rig(moving=False, EKF2_HGT_REF=0, SIM_GPS_USED=3)  # no fix: never fused
    rig.run(3.0)
    lp = rig.latest(vehicle_local_position)
    assert lp.z_valid and not lp.xy_valid and not lp.z_global and abs(lp.z) < 0.3
    assert rig.latest(vehicle_global_position) is None  # no origin yet, as ekf2


@pytest.mark.parametrize("sensor", ["gyro", "accel"])
def test_imu_loss_stops_attitude_and_position(sensor):
    rig = Rig(moving=False)
    rig.run(2.0)
    rig.sensor(ImuSimModule).inject_failure(sensor, "off")
    rig.run(0.2)
    n = {t.name: rig.bus.generation(t) for t in ESTIMATES}
    rig.run(1.0)
    assert rig.bus.generation(vehicle_attitude) == n["vehicle_attitude"]
    assert rig.bus.generation(vehicle_local_position) == n["vehicle_local_position"]
    rates_published = rig.bus.generation(vehicle_angular_velocity) > n["vehicle_angular_velocity"]
    assert rates_published == (sensor == "accel")  # rates need the gyro only


def test_stuck_gps_is_not_caught_but_flagged_by_nothing():
    """A stuck receiver keeps "fusing" the same fix (PX4's EKF2 would reject it by its
    innovation gates; not modelled): the position is pulled to the stuck fix."""
    rig = Rig()
    rig.run(5.0)
    rig.sensor(GpsSimModule).inject_failure("gps", "stuck")
    rig.run(5.0)
    lp = rig.latest(vehicle_local_position)
    assert lp.xy_valid and math.dist((lp.x, lp.y), rig.model.position_ned[:2]) > 1.0


@pytest.mark.parametrize("fault, flags", [
    ("gps", (False, True)), ("position", (False, False)), ("height", (True, False))])
def test_injected_faults_act_on_the_sensor_path(fault, flags):
    rig = Rig(moving=False)
    rig.run(2.0)
    rig.ekf.inject_fault(fault)
    rig.run(0.05)
    lp = rig.latest(vehicle_local_position)
    assert (lp.xy_valid, lp.z_valid) == flags
    rig.ekf.clear_faults()
    rig.run(0.05)
    lp = rig.latest(vehicle_local_position)
    assert lp.xy_valid and lp.z_valid


def test_injected_attitude_and_stale_faults_on_the_sensor_path():
    rig = Rig(moving=False)
    rig.run(1.0)
    rig.ekf.inject_fault("attitude")
    n = rig.bus.generation(vehicle_attitude)
    rig.run(0.1)
    assert rig.bus.generation(vehicle_attitude) == n
    assert not rig.latest(vehicle_local_position).heading_good_for_control
    rig.ekf.inject_fault("stale")
    n = {t.name: rig.bus.generation(t) for t in (vehicle_angular_velocity, vehicle_local_position)}
    rig.run(0.1)
    assert {t.name: rig.bus.generation(t) for t in (vehicle_angular_velocity, vehicle_local_position)} == n


def test_attitude_filter_converges_from_a_wrong_start():
    dec = math.radians(SITL_HOME_FIELD.declination_deg)
    n, e, d = SITL_HOME_FIELD.ned()
    f = AttitudeFilter(dec)
    f.init((0.0, 0.0, -G), (n, e, d))
    assert abs(f.yaw) < 1e-9 and f.heading_aligned
    f.q = quat(math.radians(5.0), math.radians(10.0))  # 5° roll, 10° yaw off
    for i in range(200 * 40):
        f.update(0.005, (0.0, 0.0, 0.0), (0.0, 0.0, -G), (n, e, d) if i % 4 == 0 else None, None, 0.02)
    tilt, yaw = tilt_yaw_error_deg(f.q, (1.0, 0.0, 0.0, 0.0))
    assert tilt < 0.05 and yaw < 0.1
