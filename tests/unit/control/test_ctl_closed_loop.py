"""The whole cascade (pos → att → rate → allocation) on a tiny rigid-body quad stub.

Not the project's dynamics model: a linear-thrust quad (hover at u = 0.5) with the same
geometry as the CA_* defaults, so sign errors anywhere in the chain show up as divergence.
"""

from __future__ import annotations

import math

from fcu.allocation.module import ControlAllocator
from fcu.allocation.params import QUAD_X
from fcu.control.mc.attitude_control import MulticopterAttitudeControl
from fcu.control.mc.control_math import ONE_G, q_mul, q_normalized, q_to_euler
from fcu.control.mc.position_control import MulticopterPositionControl
from fcu.control.mc.rate_control import MulticopterRateControl
from fcu.control.mc.takeoff import TakeoffState
from fcu.msg.estimate import VehicleAngularVelocity, VehicleAttitude, VehicleLocalPosition
from fcu.msg.offboard import TrajectorySetpoint
from fcu.msg.status import VehicleControlMode, VehicleLandDetected
from fcu.msg.topics import (
    actuator_motors,
    trajectory_setpoint,
    vehicle_angular_velocity,
    vehicle_attitude,
    vehicle_control_mode,
    vehicle_land_detected,
    vehicle_local_position,
)

DT_US = 2500
MASS, IXX, IYY, IZZ = 1.5, 0.03, 0.03, 0.05
K_MOTOR = MASS * ONE_G / 2.0  # N per unit command


class QuadStub:
    def __init__(self) -> None:
        self.p = [0.0, 0.0, 0.0]
        self.v = [0.0, 0.0, 0.0]
        self.q = (1.0, 0.0, 0.0, 0.0)
        self.w = [0.0, 0.0, 0.0]
        self.w_dot = [0.0, 0.0, 0.0]

    def step(self, u: tuple[float, ...], dt: float) -> None:
        f = [K_MOTOR * (0.0 if x != x else max(0.0, min(1.0, x))) for x in u[:4]]
        tx = sum(-py * fi for (_, py, _), fi in zip(QUAD_X, f, strict=True))
        ty = sum(px * fi for (px, _, _), fi in zip(QUAD_X, f, strict=True))
        tz = sum(km * fi for (_, _, km), fi in zip(QUAD_X, f, strict=True))
        wx, wy, wz = self.w
        self.w_dot = [(tx - (IZZ - IYY) * wy * wz) / IXX, (ty - (IXX - IZZ) * wx * wz) / IYY,
                      (tz - (IYY - IXX) * wx * wy) / IZZ]
        self.w = [w + a * dt for w, a in zip(self.w, self.w_dot, strict=True)]
        w, x, y, z = self.q
        total = sum(f)
        acc = (-2.0 * (x * z + w * y) * total / MASS, -2.0 * (y * z - w * x) * total / MASS,
               -(w * w - x * x - y * y + z * z) * total / MASS + ONE_G)
        self.v = [v + a * dt for v, a in zip(self.v, acc, strict=True)]
        self.p = [p + v * dt for p, v in zip(self.p, self.v, strict=True)]
        if self.p[2] > 0.0:
            self.p[2] = 0.0
            self.v = [0.0, 0.0, min(self.v[2], 0.0)]
            self.w = [0.0, 0.0, 0.0]
        self.q = q_normalized(q_mul(self.q, (1.0, 0.5 * self.w[0] * dt, 0.5 * self.w[1] * dt,
                                             0.5 * self.w[2] * dt)))

    @property
    def on_ground(self) -> bool:
        return self.p[2] > -0.02


def test_offboard_takeoff_then_fly_north(bus, params) -> None:
    mods = [MulticopterPositionControl(bus, params), MulticopterAttitudeControl(bus, params),
            MulticopterRateControl(bus, params), ControlAllocator(bus, params)]
    every = [4, 2, 1, 1]
    quad = QuadStub()
    bus.publish(vehicle_control_mode, VehicleControlMode(
        1, flag_armed=True, flag_multicopter_position_control_enabled=True,
        flag_control_offboard_enabled=True, flag_control_position_enabled=True,
        flag_control_velocity_enabled=True, flag_control_altitude_enabled=True,
        flag_control_climb_rate_enabled=True, flag_control_acceleration_enabled=True,
        flag_control_attitude_enabled=True, flag_control_rates_enabled=True))
    target = (0.0, 0.0, -3.0)
    max_pitch_fwd = 0.0
    for k in range(1, 400 * 16):
        t = k * DT_US
        if k == 400 * 8:
            target = (4.0, 0.0, -3.0)
        if k % 20 == 0:
            bus.publish(trajectory_setpoint, TrajectorySetpoint(t, position_ned=target))
        g = quad.on_ground
        bus.publish(vehicle_land_detected, VehicleLandDetected(t, landed=g, maybe_landed=g, ground_contact=g))
        bus.publish(vehicle_angular_velocity, VehicleAngularVelocity(t, t, tuple(quad.w), tuple(quad.w_dot)))
        bus.publish(vehicle_attitude, VehicleAttitude(t, t, quad.q))
        if k % 4 == 0:
            roll, pitch, yaw = q_to_euler(quad.q)
            bus.publish(vehicle_local_position, VehicleLocalPosition(
                t, t, True, True, True, True, *quad.p, *quad.v, heading=yaw))
        for m, e in zip(mods, every, strict=True):
            if k % e == 0:
                m.update(t)
        quad.step(bus.latest(actuator_motors).control, DT_US * 1e-6)
        if k == 400 * 7:
            assert mods[0].takeoff_state == TakeoffState.FLIGHT
            assert abs(quad.p[2] + 3.0) < 0.3 and math.hypot(quad.p[0], quad.p[1]) < 0.2
        if k > 400 * 8:
            max_pitch_fwd = min(max_pitch_fwd, q_to_euler(quad.q)[1])
    assert max_pitch_fwd < math.radians(-3.0)  # nose down to go north
    assert abs(quad.p[0] - 4.0) < 0.3 and abs(quad.p[1]) < 0.2 and abs(quad.p[2] + 3.0) < 0.3
    assert abs(q_to_euler(quad.q)[2]) < math.radians(5.0)
