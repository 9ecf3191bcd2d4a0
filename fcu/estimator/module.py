"""The ``ekf2`` module: ground-truth topics in, PX4's estimate topics out."""

from __future__ import annotations

import random

from fcu.bus import Bus
from fcu.estimator.estimator import Estimator
from fcu.msg.topics import (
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


class EstimatorModule:
    """Publishes ``vehicle_angular_velocity``, ``vehicle_attitude``, ``vehicle_local_position``
    and ``vehicle_global_position`` each time the matching ``*_groundtruth`` topic has a new
    message (so at the ground truth's rates: 400 / 200 / 100 / 100 Hz by default).

    Args:
        bus, params: bus and parameter store (EMU_EKF_*).
        rng: noise source; default ``random.Random(EMU_SEED)`` (0 if EMU_SEED is undeclared).
        estimator: the algorithm; default ``Estimator(params, rng)``.

    Faults: :meth:`inject_fault` / :meth:`clear_faults` (see :mod:`fcu.estimator.estimator`).
    """

    name = "ekf2"
    rate_hz = 400.0

    def __init__(self, bus: Bus, params: Parameters, rng: random.Random | None = None,
                 estimator: Estimator | None = None) -> None:
        if rng is None:
            rng = random.Random(params["EMU_SEED"] if "EMU_SEED" in params else 0)
        self.estimator = estimator if estimator is not None else Estimator(params, rng)
        self.bus = bus
        self._gt_rates = bus.subscribe(vehicle_angular_velocity_groundtruth)
        self._gt_att = bus.subscribe(vehicle_attitude_groundtruth)
        self._gt_lpos = bus.subscribe(vehicle_local_position_groundtruth)
        self._gt_gpos = bus.subscribe(vehicle_global_position_groundtruth)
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
        est = self.estimator
        gt = self._gt_rates.update()
        if gt is not None:
            out = est.angular_velocity(gt, now_us)
            if out is not None:
                self._rates_pub.publish(out)
        gt = self._gt_att.update()
        if gt is not None:
            out = est.attitude(gt, now_us)
            if out is not None:
                self._att_pub.publish(out)
        gt = self._gt_lpos.update()
        if gt is not None:
            out = est.local_position(gt, now_us)
            if out is not None:
                self._lpos_pub.publish(out)
        gt = self._gt_gpos.update()
        if gt is not None:
            out = est.global_position(gt, now_us)
            if out is not None:
                self._gpos_pub.publish(out)
