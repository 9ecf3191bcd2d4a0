"""Fixtures for the MAVLink endpoint tests: a real UDP link on 127.0.0.1 driven by a manual
µs counter, and a pymavlink peer (GCS / companion) on its own socket."""

from __future__ import annotations

import select
import socket
import struct

from pymavlink.dialects.v20 import common as mavlink2

from fcu.bus import Bus
from fcu.mavlink import MavlinkEndpoint, open_link
from fcu.mavlink.params import PARAMS
from fcu.params import Parameters, param_float, param_int

TEST_PARAMS = (
    param_float("COM_OF_LOSS_T", 1.0, 0.0, 60.0, "s", "Offboard loss timeout"),
    param_float("MIS_TAKEOFF_ALT", 2.5, 0.0, 80.0, "m", "Takeoff altitude"),
    param_float("RTL_RETURN_ALT", 30.0, 0.0, 150.0, "m", "Return altitude"),
    param_int("SYS_AUTOSTART", 4001, 0, 9999999, description="Airframe"),
    param_int("TEST_RAW_I32", 0, description="Any int32 (bytewise tests)"),
)


def make_params() -> Parameters:
    return Parameters(PARAMS + TEST_PARAMS)


class Peer:
    """A pymavlink endpoint (sysid 255, compid 190 by default) on a UDP socket."""

    def __init__(self, target: tuple[str, int], sysid: int = 255, compid: int = 190) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.setblocking(False)
        self.target = target
        self.mav = mavlink2.MAVLink(None, srcSystem=sysid, srcComponent=compid)
        self.mav.robust_parsing = True
        self.inbox: list[mavlink2.MAVLink_message] = []

    def send(self, msg: mavlink2.MAVLink_message) -> None:
        buf = msg.pack(self.mav)
        self.mav.seq = (self.mav.seq + 1) & 0xFF
        self.sock.sendto(buf, self.target)

    def send_bytes(self, data: bytes) -> None:
        self.sock.sendto(data, self.target)

    def poll(self, wait_s: float = 0.0) -> list[mavlink2.MAVLink_message]:
        """Read everything queued; return (and keep in inbox) the new messages."""
        out: list[mavlink2.MAVLink_message] = []
        if wait_s:
            select.select([self.sock], [], [], wait_s)
        while True:
            try:
                data = self.sock.recv(65535)
            except BlockingIOError:
                break
            msgs = self.mav.parse_buffer(data) or []
            out.extend(m for m in msgs if m.get_type() != "BAD_DATA")
        self.inbox.extend(out)
        return out

    def of_type(self, mtype: str) -> list[mavlink2.MAVLink_message]:
        return [m for m in self.inbox if m.get_type() == mtype]

    def close(self) -> None:
        self.sock.close()


class Harness:
    """Endpoint with one UDP link per profile and a peer for each; ``tick`` drives time."""

    def __init__(self, profiles: tuple[str, ...] = ("onboard",)) -> None:
        self.bus = Bus()
        self.params = make_params()
        self.links = [open_link("udp://127.0.0.1:0", p) for p in profiles]
        self.ep = MavlinkEndpoint(self.bus, self.params, self.links)
        self.peers = [Peer(link.transport.local_address) for link in self.links]
        self.now_us = 1_000_000
        for peer in self.peers:
            peer.send(peer.mav.heartbeat_encode(6, 8, 0, 0, 0, 3))
        self.pump()

    @property
    def link(self):
        return self.links[0]

    @property
    def peer(self) -> Peer:
        return self.peers[0]

    def tick(self, n: int = 1, dt_us: int = 2500) -> None:
        for _ in range(n):
            self.ep.receiver.update(self.now_us)
            self.ep.streamer.update(self.now_us)
            self.now_us += dt_us

    def pump(self) -> None:
        """Wait until our sockets have the peers' datagrams, then run one tick."""
        socks = [link.transport for link in self.links]
        select.select(socks, [], [], 0.5)
        self.tick()

    def send(self, msg: mavlink2.MAVLink_message, peer: Peer | None = None) -> list:
        (peer or self.peer).send(msg)
        self.pump()
        return (peer or self.peer).poll(0.05)

    def command_long(self, command: int, *params: float, target=(1, 1), peer: Peer | None = None,
                     nan_fill: bool = True) -> list:
        p = list(params) + [float("nan") if nan_fill else 0.0] * (7 - len(params))
        pr = peer or self.peer
        return self.send(pr.mav.command_long_encode(target[0], target[1], command, 0, *p), pr)

    def acks(self, peer: Peer | None = None) -> list:
        return (peer or self.peer).of_type("COMMAND_ACK")

    def close(self) -> None:
        self.ep.close()
        for p in self.peers:
            p.close()


def raw_value(msg: mavlink2.MAVLink_message) -> bytes:
    """The 4 raw value bytes of a received PARAM_VALUE (MAVLink 2)."""
    buf = bytes(msg.get_msgbuf())
    payload = buf[10:10 + buf[1]] + bytes(25)
    return payload[:4]


def int_of(msg: mavlink2.MAVLink_message) -> int:
    return struct.unpack("<i", raw_value(msg))[0]


def publish_everything(bus: Bus, now: int, esc: bool = False) -> None:
    """Publish every topic a stream reads, with non-trivial values (NaNs included); esc_status
    only if ``esc`` (ESC_INFO/ESC_STATUS are not in pymavlink's dialect)."""
    from fcu.msg import topics
    from fcu.msg.actuators import ActuatorMotors
    from fcu.msg.estimate import (
        BatteryStatus,
        VehicleAngularVelocity,
        VehicleAttitude,
        VehicleGlobalPosition,
        VehicleLocalPosition,
    )
    from fcu.msg.offboard import VehicleAttitudeSetpoint, VehicleLocalPositionSetpoint, VehicleRatesSetpoint
    from fcu.msg.rc import RcChannels
    from fcu.msg.status import HomePosition, VehicleLandDetected, VehicleStatus

    nan = float("nan")
    bus.publish(topics.vehicle_status, VehicleStatus(now, arming_state=2, nav_state=14))
    bus.publish(topics.vehicle_attitude, VehicleAttitude(now, q=(0.9, 0.1, -0.2, 0.3742)))
    bus.publish(topics.vehicle_angular_velocity, VehicleAngularVelocity(now, xyz=(0.1, -0.2, 0.3)))
    bus.publish(topics.vehicle_local_position, VehicleLocalPosition(
        now, x=1.5, y=-2.0, z=-3.25, vx=0.5, vy=-0.25, vz=0.1, heading=1.2, xy_global=True, z_global=True,
        ref_lat=47.397742, ref_lon=8.545594, ref_alt=488.0))
    bus.publish(topics.vehicle_global_position, VehicleGlobalPosition(
        now, lat=47.3977, lon=8.5456, alt=491.25, lat_lon_valid=True, eph=0.5, epv=0.8))
    bus.publish(topics.home_position, HomePosition(now, lat=47.397742, lon=8.545594, alt=488.0, yaw=0.3,
                                                   valid_hpos=True, valid_alt=True, valid_lpos=True))
    bus.publish(topics.actuator_motors, ActuatorMotors(now, control=(0.5, 0.6, nan, 1.2) + (nan,) * 8))
    bus.publish(topics.vehicle_attitude_setpoint, VehicleAttitudeSetpoint(now, (1.0, 0.0, 0.0, 0.0),
                                                                          (0.0, 0.0, -0.55)))
    bus.publish(topics.vehicle_rates_setpoint, VehicleRatesSetpoint(now, 0.1, 0.2, -0.3, (0.0, 0.0, -0.5)))
    bus.publish(topics.vehicle_local_position_setpoint, VehicleLocalPositionSetpoint(
        now, x=1.0, y=nan, z=-5.0, vx=nan, vy=0.5, vz=0.0, yaw=nan))
    bus.publish(topics.vehicle_land_detected, VehicleLandDetected(now, landed=False))
    bus.publish(topics.battery_status, BatteryStatus(now, connected=True, voltage_v=16.2, current_a=12.5,
                                                     remaining=0.7, cell_count=4))
    bus.publish(topics.rc_channels, RcChannels(now, channel_count=8, raw_us=(1500,) * 8 + (0,) * 10, rssi=80))
    from fcu.msg.outputs import ActuatorOutputs, EscReport, EscStatus
    pwm = (1500.0, 1600.0, 1000.0, 2000.0) + (0.0,) * 12
    bus.publish(topics.actuator_outputs, ActuatorOutputs(now, 4, pwm, "PWM_MAIN"))
    from fcu.msg.sensors import SensorAccel, SensorBaro, SensorGps, SensorGyro, SensorMag
    bus.publish(topics.sensor_accel, SensorAccel(now, now, 1, 0.1, -0.2, -9.8, 25.0))
    bus.publish(topics.sensor_gyro, SensorGyro(now, now, 1, 0.01, 0.02, -0.03, 25.0))
    bus.publish(topics.sensor_mag, SensorMag(now, now, 2, 0.21, 0.01, 0.43))
    bus.publish(topics.sensor_baro, SensorBaro(now, now, 3, 95598.3, 11.8))
    bus.publish(topics.sensor_gps, SensorGps(now, now, 4, 47.3977, 8.5456, 491.25, 491.25, 3, 0.9, 1.78, 0.7,
                                             1.1, 0.5, 0.4, 0.3, -0.1, 0.64, True, 0.4, 10))
    if esc:
        bus.publish(topics.esc_status, EscStatus(now, 1, 4, esc_online_flags=0b1011,
                                                 esc=(EscReport(now, 2, 5400, 16.1, 3.5, 41.25),) * 4))
