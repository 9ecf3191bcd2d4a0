"""A kinematic vehicle that follows trajectory setpoints, plus Commander + FlightModeManager."""

from __future__ import annotations

import math

import pytest

from fcu import system_params
from fcu.bus import Bus
from fcu.commander import params as commander_params
from fcu.commander.commander import Commander
from fcu.msg import (
    VehicleAngularVelocity,
    VehicleAttitude,
    VehicleCommand,
    VehicleGlobalPosition,
    VehicleLandDetected,
    VehicleLocalPosition,
)
from fcu.msg import topics as t
from fcu.navigation import params as navigation_params
from fcu.navigation.flight_mode_manager import FlightModeManager
from fcu.params import Parameters

NAN = math.nan
REF_ALT = 400.0


class Sim:
    """Commander (100 Hz) + FlightModeManager (50 Hz) + a point mass tracking the setpoint."""

    def __init__(self) -> None:
        self.params = Parameters([*commander_params.PARAMS, *navigation_params.PARAMS, *system_params.PARAMS])
        self.bus = Bus()
        self.commander = Commander(self.bus, self.params)
        self.fmm = FlightModeManager(self.bus, self.params)
        self.pos = [0.0, 0.0, 0.0]
        self.vel = [0.0, 0.0, 0.0]
        self.heading = 0.0
        self.now_us = 0
        self.landed = True
        self.sp = self.bus.subscribe(t.trajectory_setpoint)
        self.logs = self.bus.subscribe(t.mavlink_log)
        self.texts: list[str] = []
        self.setpoints = []
        self.max_climb_rate = 0.0
        self._publish_land()

    def _publish_land(self) -> None:
        self.bus.publish(
            t.vehicle_land_detected,
            VehicleLandDetected(
                timestamp_us=self.now_us,
                landed=self.landed,
                maybe_landed=self.landed,
                ground_contact=self.landed,
            ),
        )

    def _publish_estimate(self) -> None:
        n, (x, y, z), (vx, vy, vz) = self.now_us, self.pos, self.vel
        self.bus.publish(
            t.vehicle_local_position,
            VehicleLocalPosition(
                timestamp_us=n,
                xy_valid=True,
                z_valid=True,
                v_xy_valid=True,
                v_z_valid=True,
                x=x,
                y=y,
                z=z,
                vx=vx,
                vy=vy,
                vz=vz,
                heading=self.heading,
                xy_global=True,
                z_global=True,
                ref_timestamp_us=1,
                ref_lat=47.0,
                ref_lon=8.0,
                ref_alt=REF_ALT,
            ),
        )
        self.bus.publish(
            t.vehicle_global_position,
            VehicleGlobalPosition(
                timestamp_us=n,
                lat=47.0 + x / 111195.0,
                lon=8.0,
                alt=REF_ALT - z,
                lat_lon_valid=True,
                alt_valid=True,
            ),
        )
        self.bus.publish(t.vehicle_attitude, VehicleAttitude(timestamp_us=n))
        self.bus.publish(t.vehicle_angular_velocity, VehicleAngularVelocity(timestamp_us=n))

    def _move(self, dt: float) -> None:
        sp = self.sp.peek()
        status = self.bus.latest(t.vehicle_status)
        if sp is None or status is None or not status.armed:
            self.vel = [0.0, 0.0, 0.0]
            return
        for i in range(3):
            p, v = sp.position_ned[i], sp.velocity_ned[i]
            if math.isfinite(p):
                vff = v if math.isfinite(v) else 0.0
                cmd = vff + 1.5 * (p - self.pos[i])
            elif math.isfinite(v):
                cmd = v
            else:
                cmd = 0.0
            lim = 12.0 if i < 2 else 4.0
            self.vel[i] = max(-lim, min(lim, cmd))
        if self.landed and self.vel[2] > 0:
            self.vel[2] = 0.0
        for i in range(3):
            self.pos[i] += self.vel[i] * dt
        if self.pos[2] > 0.0:
            self.pos[2] = 0.0
        self.max_climb_rate = max(self.max_climb_rate, -self.vel[2])
        if math.isfinite(sp.yaw):
            self.heading = sp.yaw
        landed = self.pos[2] > -0.05 and self.vel[2] >= 0.0
        if landed != self.landed:
            self.landed = landed
            self._publish_land()

    def step(self) -> None:
        """10 ms: estimate → commander → (every 20 ms) FMM → vehicle moves."""
        self._publish_estimate()
        self.commander.update(self.now_us)
        if self.now_us % 20_000 == 0:
            self.fmm.update(self.now_us)
        self._move(0.01)
        while (m := self.logs.update()) is not None:
            self.texts.append(m.text)
        self.now_us += 10_000

    def run_s(self, s: float, until=None) -> float:
        start = self.now_us
        while self.now_us - start < s * 1e6:
            self.step()
            if until is not None and until(self):
                break
        return (self.now_us - start) / 1e6

    def command(self, command: int, *params: float) -> None:
        p = list(params) + [NAN] * (7 - len(params))
        self.bus.publish(t.vehicle_command, VehicleCommand(self.now_us, command, *p))
        self.step()

    @property
    def status(self):
        return self.bus.latest(t.vehicle_status)

    @property
    def alt(self) -> float:
        return -self.pos[2]


@pytest.fixture
def sim() -> Sim:
    s = Sim()
    s.run_s(0.5)
    return s
