"""The ``ekf2`` module: raw sensors or ground truth in, PX4's estimate topics out.

Outputs: ``vehicle_angular_velocity``, ``vehicle_attitude``, ``vehicle_local_position`` and
``vehicle_global_position``, each through :class:`fcu.estimator.estimator.Estimator`: its
injected faults act on both inputs, its EMU_EKF_* noise and EMU_EKF_EPH/EPV only on ground truth
(the sensor fusion has its own noise and accuracies).

**Which input** (EMU_EKF_SRC), decided per output group:

* 0 *auto* (default): the IMU group (rates, attitude) comes from the sensor fusion
  (:class:`fcu.estimator.sensor_estimator.SensorEstimator`) from the first ``sensor_gyro`` /
  ``sensor_accel`` sample on, else from ``vehicle_angular_velocity_groundtruth`` /
  ``vehicle_attitude_groundtruth``; the position group (local and global position) from the
  fusion from the first ``sensor_gps`` sample on (and only with the IMU group on sensors), else
  from ``vehicle_local/global_position_groundtruth``. The switch to sensors happens once and is
  never undone: a sensor that then fails is a sensor failure (timeouts, invalid flags,
  failsafes), not a silent return to the truth. So the built-in world (which publishes both)
  flies on its sensor models, and an external simulator that sends HIL_SENSOR + HIL_GPS flies
  on them, while one that sends only HIL_STATE_QUATERNION flies on its ground truth — PX4's
  state-level HIL, which its newer versions only keep as ``*_groundtruth``.
* 1 *ground truth*: today's pass-through of the truth with EMU_EKF_* noise (sensors ignored).
* 2 *sensors*: only the fusion; nothing is published until sensors arrive.

This is an EMU_ parameter, not PX4's EKF2_EN: EKF2_EN = 0 means "no ekf2 at all" in PX4 (another
estimator must run), never "use the simulator's truth". :attr:`EstimatorModule.imu_source` and
:attr:`EstimatorModule.position_source` say what is in use ("sensors" | "groundtruth" | None).
"""

from __future__ import annotations

import random

from fcu.bus import Bus
from fcu.estimator.estimator import Estimator
from fcu.estimator.params import EKF_SRC_AUTO, EKF_SRC_GROUNDTRUTH, EKF_SRC_SENSORS
from fcu.estimator.position_filter import HGT_REF_BARO, HGT_REF_GPS
from fcu.estimator.sensor_estimator import SensorEstimator
from fcu.msg.topics import (
    sensor_accel,
    sensor_baro,
    sensor_gps,
    sensor_gyro,
    sensor_mag,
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

SENSORS = "sensors"
GROUNDTRUTH = "groundtruth"


def _get(params: Parameters, name: str, default: float) -> float:
    return params[name] if name in params else default


class EstimatorModule:
    """Publishes PX4's estimate topics from sensors or ground truth (see the module docstring).

    Args:
        bus, params: bus and parameter store (EMU_EKF_*, EKF2_HGT_REF, IMU_GYRO_RATEMAX,
            IMU_INTEG_RATE).
        rng: noise source; default ``random.Random(EMU_SEED)`` (0 if EMU_SEED is undeclared).
        estimator: the output stage; default ``Estimator(params, rng)``.
        home_lat_deg, home_lon_deg: where the magnetic declination is looked up before a fix.

    Faults: :meth:`inject_fault` / :meth:`clear_faults` (see :mod:`fcu.estimator.estimator`);
    they act on both inputs.
    """

    name = "ekf2"
    rate_hz = 400.0

    def __init__(self, bus: Bus, params: Parameters, rng: random.Random | None = None,
                 estimator: Estimator | None = None, home_lat_deg: float = 47.397742,
                 home_lon_deg: float = 8.545594) -> None:
        if rng is None:
            rng = random.Random(params["EMU_SEED"] if "EMU_SEED" in params else 0)
        self.params = params
        self.estimator = estimator if estimator is not None else Estimator(params, rng)
        self.bus = bus
        baro = int(_get(params, "EKF2_HGT_REF", HGT_REF_GPS)) == HGT_REF_BARO
        hgt_ref = HGT_REF_BARO if baro else HGT_REF_GPS
        self.fusion = SensorEstimator(float(_get(params, "IMU_GYRO_RATEMAX", 400)),
                                      float(_get(params, "IMU_INTEG_RATE", 200)), hgt_ref,
                                      home_lat_deg, home_lon_deg)
        self.imu_source: str | None = None
        self.position_source: str | None = None
        self._mode = int(_get(params, "EMU_EKF_SRC", EKF_SRC_AUTO))
        self._param_gen = params.generation
        self._gt_rates = bus.subscribe(vehicle_angular_velocity_groundtruth)
        self._gt_att = bus.subscribe(vehicle_attitude_groundtruth)
        self._gt_lpos = bus.subscribe(vehicle_local_position_groundtruth)
        self._gt_gpos = bus.subscribe(vehicle_global_position_groundtruth)
        self._c_accel = bus.channel(sensor_accel)
        self._c_gyro = bus.channel(sensor_gyro)
        self._accel_gen = self._gyro_gen = 0
        self._c_mag = bus.channel(sensor_mag)
        self._c_baro = bus.channel(sensor_baro)
        self._c_gps = bus.channel(sensor_gps)
        self._mag_gen = self._baro_gen = self._gps_gen = 0
        self._rates_pub = bus.advertise(vehicle_angular_velocity)
        self._att_pub = bus.advertise(vehicle_attitude)
        self._lpos_pub = bus.advertise(vehicle_local_position)
        self._gpos_pub = bus.advertise(vehicle_global_position)

    def inject_fault(self, kind: str, active: bool = True, at_us: int | None = None) -> None:
        """See :meth:`Estimator.inject_fault`."""
        self.estimator.inject_fault(kind, active, at_us)

    def clear_faults(self) -> None:
        self.estimator.clear_faults()

    def update(self, now_us: int) -> None:
        if self.params.generation != self._param_gen:
            self._param_gen = self.params.generation
            self._mode = int(_get(self.params, "EMU_EKF_SRC", EKF_SRC_AUTO))
        mode = self._mode
        est = self.estimator
        imu_sensors = False
        if mode != EKF_SRC_GROUNDTRUTH:
            imu_sensors = self.imu_source == SENSORS
            if not imu_sensors and (self._c_gyro.generation or self._c_accel.generation):
                self.imu_source = SENSORS
                imu_sensors = True
        if imu_sensors:
            self._update_sensors(now_us, mode)
            return
        if mode == EKF_SRC_SENSORS:
            return
        gt = self._gt_rates.update()
        if gt is not None:
            self.imu_source = GROUNDTRUTH
            out = est.angular_velocity(gt, now_us)
            if out is not None:
                self._rates_pub.publish(out)
        gt = self._gt_att.update()
        if gt is not None:
            out = est.attitude(gt, now_us)
            if out is not None:
                self._att_pub.publish(out)
        self._groundtruth_position(now_us)

    def _groundtruth_position(self, now_us: int) -> None:
        est = self.estimator
        gt = self._gt_lpos.update()
        if gt is not None:
            self.position_source = GROUNDTRUTH
            out = est.local_position(gt, now_us)
            if out is not None:
                self._lpos_pub.publish(out)
        gt = self._gt_gpos.update()
        if gt is not None:
            out = est.global_position(gt, now_us)
            if out is not None:
                self._gpos_pub.publish(out)

    def _update_sensors(self, now_us: int, mode: int) -> None:
        est = self.estimator
        fusion = self.fusion
        faults = est._faults
        ch = self._c_gyro
        if ch.generation != self._gyro_gen:
            self._gyro_gen = ch.generation
            out = fusion.add_gyro(ch.latest)
            if faults:
                out = est.angular_velocity(out, now_us)
            if out is not None:
                self._rates_pub.publish(out)
        ch = self._c_mag
        if ch.generation != self._mag_gen:
            self._mag_gen = ch.generation
            fusion.add_mag(ch.latest)
        ch = self._c_baro
        if ch.generation != self._baro_gen:
            self._baro_gen = ch.generation
            fusion.add_baro(ch.latest)
        ch = self._c_gps
        if ch.generation != self._gps_gen:
            self._gps_gen = ch.generation
            if self.position_source != SENSORS:
                self.position_source = SENSORS
                self._gt_lpos.get()
                self._gt_gpos.get()
            fusion.add_gps(ch.latest)
        att = None
        if now_us >= fusion.next_step_us:
            ch = self._c_accel
            if ch.generation != self._accel_gen:
                self._accel_gen = ch.generation
                fusion.add_accel(ch.latest)
            att = fusion.attitude_step(now_us)
        if att is not None:
            if faults:
                att = est.attitude(att, now_us)
            if att is not None:
                self._att_pub.publish(att)
        if self.position_source != SENSORS:
            if mode == EKF_SRC_AUTO:
                self._groundtruth_position(now_us)
            return
        if fusion.position_due(now_us):
            lpos = fusion.local_position(now_us)
            if lpos is None:
                return
            out = est.local_position(lpos, now_us, keep_accuracy=True) if faults else lpos
            if out is not None:
                self._lpos_pub.publish(out)
            gpos = fusion.global_position(lpos)
            if gpos is not None:
                out = est.global_position(gpos, now_us, keep_accuracy=True) if faults else gpos
                if out is not None:
                    self._gpos_pub.publish(out)
