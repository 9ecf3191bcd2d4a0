"""Per-step cost of the simulated vehicle and its state estimate (µs, median of repeats).

Run: ``.venv/bin/python benchmarks/bench_dynamics.py [--steps N] [--repeats R]``

Rows:
* ``Multicopter.step``: one 2.5 ms integration step in flight (quad, SIH defaults).
* ``GzMulticopter.step (x500)``: the same for PX4's gz x500 (airframe 4001's model), hovering
  with a small yaw command so it stays airborne for the whole run.
* ``DynamicsModule.update``: reading actuator_motors + one step.
* ``GroundTruth+Estimator per tick``: both modules per 400 Hz tick, averaged over their
  decimation (rates every tick, attitude every 2nd, positions every 4th), zero noise.
* the same with all EMU_EKF_* noise on.
* ``LandDetectorModule.update``: one 100 Hz cycle.
"""

from __future__ import annotations

import argparse
import random
import statistics
import time

from fcu.bus import Bus
from fcu.estimator import EstimatorModule
from fcu.estimator.params import PARAMS as EST_PARAMS
from fcu.land_detector import LandDetectorModule
from fcu.land_detector.params import PARAMS as LND_PARAMS
from fcu.msg.actuators import ActuatorMotors
from fcu.msg.offboard import VehicleThrustSetpoint
from fcu.msg.topics import actuator_motors, vehicle_thrust_setpoint
from fcu.params import Parameters
from fcu.system_params import PARAMS as SYS_PARAMS
from hil.dynamics import DynamicsModule, Multicopter
from hil.dynamics.gz_multicopter import GzMulticopter
from hil.dynamics.params import PARAMS as SIH_PARAMS
from hil.sensors import GroundTruthModule

TICK_US = 2500


def median_us(fn, steps: int, repeats: int) -> float:
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        fn(steps)
        runs.append((time.perf_counter_ns() - t0) / steps / 1000.0)
    return statistics.median(runs)


def bench_step(steps: int) -> None:
    m = Multicopter()
    m.reset((0.0, 0.0, -50.0))
    cmds = (0.5, 0.49, 0.5, 0.49)
    step = m.step
    for _ in range(steps):
        step(cmds, 0.0025)


def bench_gz_step(steps: int) -> None:
    m = GzMulticopter()
    h = m.hover_thrust
    step = m.step
    cmds = (h + 0.001, h + 0.001, h - 0.001, h - 0.001)
    for start in range(0, steps, 4000):
        m.reset((0.0, 0.0, -50.0))
        m.set_rotor_speeds([150.0 + 850.0 * h] * 4)
        for _ in range(min(4000, steps - start)):
            step(cmds, 0.0025)
    assert not m.on_ground


def rig(noise: bool):
    bus = Bus()
    params = Parameters([*SIH_PARAMS, *SYS_PARAMS, *EST_PARAMS, *LND_PARAMS])
    if noise:
        for n, v in (("EMU_EKF_POS_STD", 0.1), ("EMU_EKF_HGT_STD", 0.1), ("EMU_EKF_VEL_STD", 0.05),
                     ("EMU_EKF_ATT_STD", 0.005), ("EMU_EKF_GYR_STD", 0.01)):
            params.set(n, v)
    dyn = DynamicsModule(bus, params)
    dyn.model.reset((0.0, 0.0, -50.0))
    bus.publish(actuator_motors, ActuatorMotors(0, control=(0.5, 0.49, 0.5, 0.49)))
    gt = GroundTruthModule(bus, params, dyn.model)
    return bus, params, dyn, gt, EstimatorModule(bus, params, random.Random(1))


def bench_dyn_module(steps: int) -> None:
    _, _, dyn, _, _ = rig(False)
    for k in range(steps):
        dyn.update(k * TICK_US)


def bench_gt_est(noise: bool):
    def run(steps: int) -> None:
        _, _, _, gt, est = rig(noise)
        for k in range(steps):
            t = k * TICK_US
            gt.update(t)
            est.update(t)
    return run


def bench_land_detector(steps: int) -> None:
    bus, params, dyn, gt, est = rig(False)
    for k in range(4):
        gt.update(k * TICK_US)
        est.update(k * TICK_US)
    bus.publish(vehicle_thrust_setpoint, VehicleThrustSetpoint(0, 0, (0.0, 0.0, -0.5)))
    ld = LandDetectorModule(bus, params)
    for k in range(steps):
        ld.update(k * 10_000)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=40_000)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    rows = [
        ("Multicopter.step", bench_step),
        ("GzMulticopter.step (x500)", bench_gz_step),
        ("DynamicsModule.update", bench_dyn_module),
        ("GroundTruth+Estimator per tick", bench_gt_est(False)),
        ("GroundTruth+Estimator per tick, noise", bench_gt_est(True)),
        ("LandDetectorModule.update (100 Hz)", bench_land_detector),
    ]
    for name, fn in rows:
        fn(1000)
        print(f"{name:42s} {median_us(fn, a.steps, a.repeats):7.2f} µs/step "
              f"(median of {a.repeats} × {a.steps})")


if __name__ == "__main__":
    main()
