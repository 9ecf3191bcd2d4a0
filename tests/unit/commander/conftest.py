"""Fixtures: a bus with a Commander, healthy estimates published by a helper, manual time."""

from __future__ import annotations

import math

import pytest

from fcu import system_params
from fcu.bus import Bus
from fcu.commander import params as commander_params
from fcu.commander.commander import Commander
from fcu.msg import (
    OffboardControlMode,
    VehicleAngularVelocity,
    VehicleAttitude,
    VehicleCommand,
    VehicleGlobalPosition,
    VehicleLandDetected,
    VehicleLocalPosition,
)
from fcu.msg import topics as t
from fcu.params import Parameters

NAN = math.nan


class Rig:
    """Drives a Commander by publishing topics; time advances in 10 ms commander steps."""

    def __init__(self, params: Parameters | None = None) -> None:
        self.params = params or Parameters([*commander_params.PARAMS, *system_params.PARAMS])
        self.bus = Bus()
        self.commander = Commander(self.bus, self.params)
        self.now_us = 0
        self.acks = self.bus.subscribe(t.vehicle_command_ack)
        self.logs = self.bus.subscribe(t.mavlink_log)
        self.texts: list[tuple[str, int]] = []
        self.all_acks = []
        self.estimate_ok = True
        self.xy_valid = True
        self.z_valid = True
        self.global_ok = True
        self.landed = True
        self.z = 0.0
        self.stream: dict | None = None
        self._last_sp_us = -(10**9)
        self.sp_period_us = 50_000

    def publish_estimates(self) -> None:
        n, b = self.now_us, self.bus
        if not self.estimate_ok:
            return
        b.publish(
            t.vehicle_local_position,
            VehicleLocalPosition(
                timestamp_us=n,
                xy_valid=self.xy_valid,
                z_valid=self.z_valid,
                v_xy_valid=self.xy_valid,
                v_z_valid=self.z_valid,
                z=self.z,
                xy_global=True,
                z_global=True,
                ref_timestamp_us=1,
                ref_lat=47.0,
                ref_lon=8.0,
                ref_alt=400.0,
            ),
        )
        b.publish(
            t.vehicle_global_position,
            VehicleGlobalPosition(
                timestamp_us=n,
                lat=47.0,
                lon=8.0,
                alt=400.0 - self.z,
                lat_lon_valid=self.global_ok,
                alt_valid=self.global_ok,
            ),
        )
        b.publish(t.vehicle_attitude, VehicleAttitude(timestamp_us=n))
        b.publish(t.vehicle_angular_velocity, VehicleAngularVelocity(timestamp_us=n))

    def set_landed(self, landed: bool) -> None:
        self.landed = landed
        self.bus.publish(
            t.vehicle_land_detected,
            VehicleLandDetected(
                timestamp_us=self.now_us, landed=landed, maybe_landed=landed, ground_contact=landed
            ),
        )

    def start_stream(self, **flags: bool) -> None:
        self.stream = flags or {"position": True}

    def stop_stream(self) -> None:
        self.stream = None

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self.publish_estimates()
            if self.stream is not None and self.now_us - self._last_sp_us >= self.sp_period_us:
                self.bus.publish(
                    t.offboard_control_mode, OffboardControlMode(timestamp_us=self.now_us, **self.stream)
                )
                self._last_sp_us = self.now_us
            self.commander.update(self.now_us)
            while (a := self.acks.update()) is not None:
                self.all_acks.append(a)
            while (m := self.logs.update()) is not None:
                self.texts.append((m.text, m.severity))
            self.now_us += 10_000

    def run_s(self, seconds: float) -> None:
        self.step(round(seconds * 100))

    def command(
        self, command: int, *params: float, source_component: int = 0, from_external: bool = True
    ) -> int | None:
        p = list(params) + [NAN] * (7 - len(params))
        n_before = len(self.all_acks)
        self.bus.publish(
            t.vehicle_command,
            VehicleCommand(
                timestamp_us=self.now_us,
                command=command,
                param1=p[0],
                param2=p[1],
                param3=p[2],
                param4=p[3],
                param5=p[4],
                param6=p[5],
                param7=p[6],
                source_system=255,
                source_component=source_component,
                from_external=from_external,
            ),
        )
        self.step()
        new = [a for a in self.all_acks[n_before:] if a.command == command]
        return new[-1].result if new else None

    def arm(self, force: bool = False) -> int | None:
        return self.command(400, 1.0, 21196.0 if force else 0.0)

    def disarm(self, force: bool = False) -> int | None:
        return self.command(400, 0.0, 21196.0 if force else 0.0)

    def set_mode(self, main: int, sub: int = 0) -> int | None:
        return self.command(176, 1.0, float(main), float(sub))

    @property
    def status(self):
        return self.bus.latest(t.vehicle_status)

    @property
    def control_mode(self):
        return self.bus.latest(t.vehicle_control_mode)

    def text_list(self) -> list[str]:
        return [x for x, _ in self.texts]


@pytest.fixture
def rig() -> Rig:
    r = Rig()
    r.set_landed(True)
    r.run_s(0.5)
    return r


@pytest.fixture
def make_rig():
    """Factory: ``make_rig(**param_overrides)`` → a Rig booted for 0.5 s on the ground."""

    def make(**overrides: float | int) -> Rig:
        r = Rig()
        for k, v in overrides.items():
            r.params.set(k, v)
        r.set_landed(True)
        r.run_s(0.5)
        return r

    return make
