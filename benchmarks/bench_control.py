"""µs per call of each multicopter controller and the allocator (algorithm and module).

Run: ``.venv/bin/python benchmarks/bench_control.py``. Algorithm rows call the pure classes with
fixed inputs; module rows include the bus reads/publishes of one ``update`` with fresh inputs.
"""

from __future__ import annotations

import math
import time

from fcu.allocation.allocation import ControlAllocation
from fcu.allocation.effectiveness import effectiveness_matrix, rotors_from_params
from fcu.allocation.module import ControlAllocator
from fcu.allocation.params import PARAMS as CA_PARAMS
from fcu.bus import Bus
from fcu.control.mc.attitude_control import AttitudeControl, MulticopterAttitudeControl
from fcu.control.mc.control_math import q_from_euler
from fcu.control.mc.params import PARAMS as MC_PARAMS
from fcu.control.mc.position_control import MulticopterPositionControl, PositionControl
from fcu.control.mc.rate_control import MulticopterRateControl, RateControl
from fcu.msg.estimate import VehicleAngularVelocity, VehicleAttitude, VehicleLocalPosition
from fcu.msg.offboard import (
    TrajectorySetpoint,
    VehicleAttitudeSetpoint,
    VehicleRatesSetpoint,
    VehicleThrustSetpoint,
    VehicleTorqueSetpoint,
)
from fcu.msg.status import VehicleControlMode, VehicleLandDetected
from fcu.msg.topics import (
    trajectory_setpoint,
    vehicle_angular_velocity,
    vehicle_attitude,
    vehicle_attitude_setpoint,
    vehicle_control_mode,
    vehicle_land_detected,
    vehicle_local_position,
    vehicle_rates_setpoint,
    vehicle_thrust_setpoint,
    vehicle_torque_setpoint,
)
from fcu.params import Parameters

N = 20000
NAN3 = (math.nan,) * 3


def bench(label: str, fn, n: int = N) -> None:
    for _ in range(200):
        fn()
    best = math.inf
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t0) / n * 1e6)
    print(f"{label:<44s} {best:7.2f} µs/call")


def main() -> None:
    params = Parameters(MC_PARAMS + CA_PARAMS)
    q = q_from_euler(0.05, -0.03, 0.4)

    rc = RateControl()
    bench("RateControl.update", lambda: rc.update((0.1, -0.2, 0.05), (0.3, 0.1, 0.0), (1.0, 0.5, 0.0),
                                                 0.0025, False))
    ac = AttitudeControl()
    ac.set_attitude_setpoint(q_from_euler(0.1, 0.0, 0.5), 0.1)
    bench("AttitudeControl.update", lambda: ac.update(q))
    pc = PositionControl()
    pc.set_state((0.0, 0.0, -5.0), (0.5, 0.0, 0.1), (0.0, 0.0, 0.0), 0.3)

    def pos_step() -> None:
        pc.set_input_setpoint((3.0, 1.0, -6.0), NAN3, NAN3, 0.5, math.nan)
        pc.update(0.01)
        pc.attitude_setpoint()
    bench("PositionControl.update + attitude_setpoint", pos_step)
    b = effectiveness_matrix(rotors_from_params(params))
    al = ControlAllocation(b, [0.0] * 4, [1.0] * 4)
    bench("ControlAllocation.allocate (unsaturated)",
          lambda: al.allocate((0.05, -0.02, 0.01), (0.0, 0.0, -0.5)))
    bench("ControlAllocation.allocate (saturated)", lambda: al.allocate((0.5, 0.2, 0.3), (0.0, 0.0, -0.9)))

    bus = Bus()
    bus.publish(vehicle_control_mode, VehicleControlMode(
        0, flag_armed=True, flag_multicopter_position_control_enabled=True,
        flag_control_offboard_enabled=True, flag_control_attitude_enabled=True,
        flag_control_rates_enabled=True))
    bus.publish(vehicle_land_detected, VehicleLandDetected(0, landed=False, maybe_landed=False,
                                                           ground_contact=False))
    t = [0]

    rm = MulticopterRateControl(bus, params)

    def rate_mod() -> None:
        t[0] += 2500
        bus.publish(vehicle_angular_velocity, VehicleAngularVelocity(t[0], t[0], (0.1, -0.2, 0.05)))
        bus.publish(vehicle_rates_setpoint, VehicleRatesSetpoint(t[0], 0.3, 0.1, 0.0, (0.0, 0.0, -0.5)))
        rm.update(t[0])
    bench("MulticopterRateControl.update (+2 publishes)", rate_mod)

    am = MulticopterAttitudeControl(bus, params)
    att_sp = VehicleAttitudeSetpoint(0, q_from_euler(0.1, 0.0, 0.5), (0.0, 0.0, -0.5), 0.0)

    def att_mod() -> None:
        t[0] += 5000
        bus.publish(vehicle_attitude, VehicleAttitude(t[0], t[0], q))
        bus.publish(vehicle_attitude_setpoint, att_sp)
        am.update(t[0])
    bench("MulticopterAttitudeControl.update (+2 pub)", att_mod)

    ca = ControlAllocator(bus, params)

    def alloc_mod() -> None:
        t[0] += 2500
        bus.publish(vehicle_torque_setpoint, VehicleTorqueSetpoint(t[0], t[0], (0.05, -0.02, 0.01)))
        bus.publish(vehicle_thrust_setpoint, VehicleThrustSetpoint(t[0], t[0], (0.0, 0.0, -0.5)))
        ca.update(t[0])
    bench("ControlAllocator.update (+2 publishes)", alloc_mod)

    pm = MulticopterPositionControl(bus, params)

    def pos_mod() -> None:
        t[0] += 10000
        bus.publish(vehicle_local_position, VehicleLocalPosition(
            t[0], t[0], True, True, True, True, 0.0, 0.0, -5.0, 0.5, 0.0, 0.1, heading=0.3))
        bus.publish(trajectory_setpoint, TrajectorySetpoint(t[0], position_ned=(3.0, 1.0, -6.0)))
        pm.update(t[0])
    bench("MulticopterPositionControl.update (+2 pub)", pos_mod, n=5000)


if __name__ == "__main__":
    main()
