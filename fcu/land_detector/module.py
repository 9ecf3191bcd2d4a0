"""The ``land_detector`` module: bus in/out around :class:`MulticopterLandDetector`."""

from __future__ import annotations

from fcu.bus import Bus
from fcu.land_detector.detector import MulticopterLandDetector
from fcu.msg.status import VehicleLandDetected
from fcu.msg.topics import (
    actuator_armed,
    trajectory_setpoint,
    vehicle_angular_velocity,
    vehicle_control_mode,
    vehicle_land_detected,
    vehicle_local_position,
    vehicle_status,
    vehicle_thrust_setpoint,
)
from fcu.params import Parameters

REPUBLISH_US = 1_000_000
"""PX4 republishes an unchanged result every second."""


class LandDetectorModule:
    """Publishes ``vehicle_land_detected`` on the first update, whenever landed / freefall /
    maybe_landed / ground_contact / in_ground_effect / at_rest change, and every second.

    Reads ``vehicle_local_position``, ``vehicle_angular_velocity``, ``vehicle_thrust_setpoint``
    (throttle = −xyz[2]), ``vehicle_control_mode`` (climb-rate flag), ``trajectory_setpoint``
    (commanded descent) and the arming state from ``actuator_armed`` (PX4's source), falling back
    to ``vehicle_status`` while nothing was published on actuator_armed.

    Keeps PX4's total flight time: on disarm after a takeoff, adds the time since takeoff to
    LND_FLIGHT_T_HI/LO (when declared).

    Args:
        bus, params: bus and parameter store.
        detector: the algorithm; default ``MulticopterLandDetector(params)``.
    """

    name = "land_detector"
    rate_hz = 100.0

    def __init__(self, bus: Bus, params: Parameters, detector: MulticopterLandDetector | None = None) -> None:
        self.bus = bus
        self.params = params
        self.detector = detector if detector is not None else MulticopterLandDetector(params)
        self._lpos = bus.subscribe(vehicle_local_position)
        self._rates = bus.subscribe(vehicle_angular_velocity)
        self._thrust = bus.subscribe(vehicle_thrust_setpoint)
        self._mode = bus.subscribe(vehicle_control_mode)
        self._traj = bus.subscribe(trajectory_setpoint)
        self._armed = bus.subscribe(actuator_armed)
        self._status = bus.subscribe(vehicle_status)
        self._throttle = 0.0
        self._climb_rate = False
        self._was_armed = False
        self._takeoff_us = 0
        self._last: VehicleLandDetected | None = None
        self._last_state: tuple[bool, ...] = ()
        self._pub = bus.advertise(vehicle_land_detected)

    def _is_armed(self) -> bool:
        a = self._armed.peek()
        if a is not None:
            return a.armed
        s = self._status.peek()
        return s is not None and s.armed

    def update(self, now_us: int) -> None:
        t = self._thrust.update()
        if t is not None:
            z = t.xyz[2]
            self._throttle = -z if z == z else 0.0
        m = self._mode.update()
        if m is not None:
            self._climb_rate = m.flag_control_climb_rate_enabled
        traj = self._traj.get() if self._traj.updated() else None
        rates = self._rates.peek()
        armed = self._is_armed()
        d = self.detector
        d.update(now_us, armed, self._lpos.peek(), rates.xyz if rates is not None else None,
                 self._throttle, self._climb_rate, traj.velocity_ned[2] if traj is not None else None)

        last = self._last
        state = (d.landed, d.freefall, d.maybe_landed, d.ground_contact, d.in_ground_effect, d.at_rest)
        if last is None or now_us - last.timestamp_us >= REPUBLISH_US or state != self._last_state:
            self._last_state = state
            if last is not None and last.landed and not d.landed and self._takeoff_us == 0:
                self._takeoff_us = now_us
            msg = VehicleLandDetected(
                now_us, d.landed, d.maybe_landed, d.ground_contact, d.freefall, d.at_rest,
                d.in_ground_effect, d.in_descend, d.has_low_throttle, d.vertical_movement,
                d.horizontal_movement, d.rotational_movement, d.close_to_ground_or_skipped_check)
            self._pub.publish(msg)
            self._last = msg

        if self._takeoff_us and not armed and self._was_armed:
            self._add_flight_time(now_us - self._takeoff_us)
            self._takeoff_us = 0
        self._was_armed = armed

    def _add_flight_time(self, dt_us: int) -> None:
        p = self.params
        if "LND_FLIGHT_T_HI" not in p or "LND_FLIGHT_T_LO" not in p:
            return
        total = (int(p["LND_FLIGHT_T_HI"]) << 32) | (int(p["LND_FLIGHT_T_LO"]) & 0xFFFFFFFF)
        total += dt_us
        lo = total & 0xFFFFFFFF
        p.set("LND_FLIGHT_T_HI", (total >> 32) & 0x7FFFFFFF)
        p.set("LND_FLIGHT_T_LO", lo - (1 << 32) if lo >= 1 << 31 else lo)
