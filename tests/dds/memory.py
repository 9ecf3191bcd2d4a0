"""An in-memory DdsTransport and a px4_ros_com-like client for lockstep bridge tests."""

from __future__ import annotations

import math

from drivers.dds.cli import Ros2Interface
from fcu.dds.cdr import codec
from fcu.dds.topics import IN_BY_NAME
from hil.clock import LockstepClock
from hil.runner import SimulatedVehicle, VehicleConfig

EPOCH0_US = 1_766_000_000_000_000
"""The agent's clock at simulated time 0 (Unix epoch µs, as rclcpp stamps)."""

VEHICLE_CMD_DO_SET_MODE = 176
VEHICLE_CMD_COMPONENT_ARM_DISARM = 400
NAN = float("nan")


class MemoryTransport:
    """Samples in (``inbox``) and out (``outbox``) as bytes; the agent's clock follows the
    vehicle's clock at a fixed offset."""

    description = "memory"

    def __init__(self, clock) -> None:
        self.clock = clock
        self.inbox: list[tuple[str, bytes]] = []
        self.outbox: list[tuple[str, bytes]] = []
        self.closed = False

    def take(self) -> list[tuple[str, bytes]]:
        out, self.inbox = self.inbox, []
        return out

    def write(self, name: str, data: bytes) -> None:
        self.outbox.append((name, data))

    def epoch_us(self) -> int:
        return EPOCH0_US + self.clock.now_us()

    def close(self) -> None:
        self.closed = True

    def received(self, name: str) -> list[dict]:
        """Every sample written on /fmu/out/<name>, decoded."""
        typ = {"vehicle_gps_position": "SensorGps"}.get(name)
        if typ is None:
            from fcu.dds.topics import OUT_BY_NAME
            typ = OUT_BY_NAME[name].px4_type
        c = codec(typ)
        return [c.decode(d) for n, d in self.outbox if n == name]


class DdsVehicle:
    """A lockstep vehicle with the bridge on a :class:`MemoryTransport`."""

    def __init__(self, config: VehicleConfig | None = None) -> None:
        self.clock = LockstepClock()
        self.transport = MemoryTransport(self.clock)
        self.ros2 = Ros2Interface([self.transport])
        self.vehicle = SimulatedVehicle(self.clock, config or VehicleConfig(),
                                        extra_modules=self.ros2.modules)
        self.ros2.bind(self.vehicle)
        self.bridge = self.ros2.bridges[0]

    @property
    def now_us(self) -> int:
        return self.clock.now_us()

    def ros_time_us(self) -> int:
        return self.transport.epoch_us()

    def publish(self, name: str, **fields) -> None:
        """Queue one /fmu/in sample (unset fields zero, ``timestamp`` = ROS time unless given)."""
        c = codec(IN_BY_NAME[name].px4_type)
        values = c.defaults()
        values["timestamp"] = self.ros_time_us()
        values.update(fields)
        self.transport.inbox.append((name, c.encode(values)))

    def command(self, command: int, param1: float = 0.0, param2: float = 0.0, **kw) -> None:
        """VehicleCommand as px4_ros_com's publish_vehicle_command fills it."""
        self.publish("vehicle_command", command=command, param1=param1, param2=param2,
                     target_system=1, target_component=1, source_system=1, source_component=1,
                     from_external=True, **kw)

    def run(self, seconds: float, until=None) -> bool:
        return self.vehicle.run_for(seconds, until)

    def status(self) -> dict | None:
        got = self.transport.received("vehicle_status")
        return got[-1] if got else None

    def close(self) -> None:
        self.vehicle.shutdown()
        self.ros2.close()


def offboard_control_replay(v: DdsVehicle, seconds: float, setpoint=None, ocm=None) -> None:
    """What px4_ros_com's offboard_control.cpp does, at 10 Hz: offboard_control_mode +
    a setpoint every 100 ms; after 10 of them DO_SET_MODE(1, 6) and ARM."""
    ocm = ocm or {"position": True}
    setpoint = setpoint or (lambda: v.publish("trajectory_setpoint", position=(0.0, 0.0, -5.0),
                                              velocity=(NAN,) * 3, acceleration=(NAN,) * 3,
                                              jerk=(NAN,) * 3, yaw=-3.14, yawspeed=NAN))
    n = 0
    for _ in range(int(round(seconds * 10))):
        if n == 10:
            v.command(VEHICLE_CMD_DO_SET_MODE, 1.0, 6.0)
            v.command(VEHICLE_CMD_COMPONENT_ARM_DISARM, 1.0)
        v.publish("offboard_control_mode", **ocm)
        setpoint()
        n += 1
        v.run(0.1)


def climbed(v: DdsVehicle, z: float, tol: float = 0.5) -> bool:
    lp = v.vehicle.local_position
    return lp is not None and math.isfinite(lp.z) and abs(lp.z - z) < tol
