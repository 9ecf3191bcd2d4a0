"""The ``control_allocator`` module: vehicle_torque_setpoint + vehicle_thrust_setpoint →
actuator_motors (+ actuator_servos for a fixed-wing) (PX4
``src/modules/control_allocator/ControlAllocator.cpp``)."""

from __future__ import annotations

import logging
import math

import numpy as np

from fcu.allocation.allocation import AllocationMethod, ControlAllocation
from fcu.allocation.effectiveness import effectiveness_matrix, rotors_from_params
from fcu.allocation.fixedwing import (
    control_surfaces_from_params,
    fixedwing_allocation,
    forward_motors_from_params,
)
from fcu.bus import Bus
from fcu.msg.actuators import (
    MOTORS_DISARMED,
    NUM_MOTORS,
    NUM_SERVOS,
    SERVOS_DISARMED,
    ActuatorMotors,
    ActuatorServos,
    ControlAllocatorStatus,
)
from fcu.msg.status import VehicleControlMode
from fcu.msg.topics import (
    actuator_motors,
    actuator_servos,
    control_allocator_status,
    failure_detector_status,
    vehicle_control_mode,
    vehicle_thrust_setpoint,
    vehicle_torque_setpoint,
)
from fcu.params import Parameters

_NAN = math.nan
_THRUST_ONLY_MIN_US = 5_000
_BACKUP_US = 50_000
_STATUS_MIN_US = 5_000
_EPS = 1.1920929e-07

log = logging.getLogger("fcu.control_allocator")


class ControlAllocator:
    """Module ``control_allocator`` for a multirotor (CA_AIRFRAME 0).

    Runs on each new ``vehicle_torque_setpoint``, on a ``vehicle_thrust_setpoint`` when ≥ 5 ms
    passed since the last run, on an arming change, and every 50 ms otherwise (PX4's backup
    schedule). Publishes only while ``vehicle_control_mode.flag_control_allocation_enabled``
    (so nothing in direct-actuator offboard). While disarmed every ``control`` slot is NaN
    (= disarmed, stop); armed, slots 0..CA_ROTOR_COUNT−1 hold the clipped setpoints and the
    rest NaN; a NaN setpoint stays NaN (motor stopped). ``reversible_flags`` = CA_R_REV.
    Also publishes ``control_allocator_status`` (at most every 5 ms) for the rate controller's
    anti-windup; to save time it is not republished while nothing is saturated and the last
    status already said "all achieved" (PX4 republishes at 200 Hz; consumers keep the last one).
    The geometry is re-read whenever parameters change, except while a motor failure is handled.

    CA_AIRFRAME 1 (fixed-wing, :mod:`fcu.allocation.fixedwing`): the CA_ROTOR_COUNT forward
    motors and CA_SV_CS_COUNT control surfaces share one pseudo-inverse allocation with clipping
    (PX4's choice for a fixed-wing, whatever CA_METHOD says: AUTOMATIC resolves to it);
    ``actuator_motors`` gets the motors, ``actuator_servos`` the surfaces (+ CA_SV_CSn_TRIM),
    NaN beyond them and everything NaN (disarmed values) while disarmed; motor failure
    handling is not applied; ``actuator_saturation`` covers the motors.

    Motor failures (PX4 ``check_for_motor_failures``, CA_FAILURE_MODE): with 0 (Ignore, PX4's
    default) ``failure_detector_status`` is not even read. With 1 (Remove first failed motor from
    effectiveness), when it reports ``fd_motor`` with a ``motor_failure_mask`` different from the
    handled one: if nothing is handled yet and exactly one motor failed, that motor's column of
    the effectiveness matrix is zeroed and the mix is recomputed once, keeping the healthy
    normalisation scales (PX4's ``_had_actuator_failure``); the motor's output is NaN (stopped)
    from then on. Further failures are not handled. When ``fd_motor`` clears, all motors are
    restored. The matrix is only recomputed on such a change, never per tick.
    ``handled_motor_failure_mask`` is the mask in use.
    """

    name = "control_allocator"

    def __init__(self, bus: Bus, params: Parameters, rate_hz: float = 400.0) -> None:
        self.rate_hz = rate_hz
        self._bus = bus
        self._params = params
        self._gen = -1
        self._torque_sub = bus.subscribe(vehicle_torque_setpoint)
        self._thrust_sub = bus.subscribe(vehicle_thrust_setpoint)
        self._mode_sub = bus.subscribe(vehicle_control_mode)
        self._mode = VehicleControlMode(0)
        self._torque: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self._thrust: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self._sample_us = 0
        self._last_run_us: int | None = None
        self._last_status_us: int | None = None
        self._was_armed = False
        self._status_clean = False
        self.allocation: ControlAllocation | None = None
        self.num_motors = 0
        self.reversible_flags = 0
        self._pad: tuple[float, ...] = ()
        self._sat_pad: tuple[int, ...] = ()
        self._fd_sub = bus.subscribe(failure_detector_status)
        self.failure_mode = 0
        self.handled_motor_failure_mask = 0
        self._effectiveness: np.ndarray | None = None
        self._limits: tuple[list[float], list[float]] = ([], [])
        self._method = AllocationMethod.AUTOMATIC
        self._healthy_scale: np.ndarray | None = None
        self.fixedwing = False
        self.num_servos = 0
        self._servo_trim: tuple[float, ...] = ()
        self._servo_pad: tuple[float, ...] = ()
        self._motors_pub = bus.advertise(actuator_motors)
        self._status_pub = bus.advertise(control_allocator_status)
        self._servos_pub = bus.advertise(actuator_servos)

    def _update_params(self) -> None:
        p = self._params
        self._gen = p.generation
        self.failure_mode = int(p["CA_FAILURE_MODE"])
        self.fixedwing = int(p["CA_AIRFRAME"]) == 1
        if self.fixedwing:
            self._update_fixedwing_params()
            return
        if self.handled_motor_failure_mask:
            return  # PX4 keeps the geometry while a motor failure is handled
        rotors = rotors_from_params(p)
        self.num_motors = len(rotors)
        rev = int(p["CA_R_REV"])
        self.reversible_flags = rev & ((1 << self.num_motors) - 1) if self.num_motors else 0
        self._pad = (_NAN,) * (NUM_MOTORS - self.num_motors)
        self._sat_pad = (0,) * (NUM_MOTORS - self.num_motors)
        lo = [-1.0 if rev & (1 << i) else 0.0 for i in range(self.num_motors)]
        hi = [1.0] * self.num_motors
        self._limits = (lo, hi)
        self._method = AllocationMethod(int(p["CA_METHOD"]))
        if self.num_motors:
            self._effectiveness = effectiveness_matrix(rotors)
            self.allocation = ControlAllocation(self._effectiveness, lo, hi, self._method)
            self._healthy_scale = self.allocation.scale
        else:
            self._effectiveness = self._healthy_scale = None
            self.allocation = None

    def _update_fixedwing_params(self) -> None:
        p = self._params
        motors = forward_motors_from_params(p)
        surfaces = control_surfaces_from_params(p)
        n = len(motors)
        self.num_motors = n
        self.num_servos = len(surfaces)
        rev = int(p["CA_R_REV"])
        self.reversible_flags = rev & ((1 << n) - 1) if n else 0
        self._pad = (_NAN,) * (NUM_MOTORS - n)
        self._sat_pad = (0,) * (NUM_MOTORS - n)
        self._servo_trim = tuple(s.trim for s in surfaces)
        self._servo_pad = (_NAN,) * (NUM_SERVOS - len(surfaces))
        self._effectiveness = self._healthy_scale = None
        self.allocation = (fixedwing_allocation(motors, surfaces, self.reversible_flags)
                           if n + len(surfaces) else None)

    def _check_for_motor_failures(self) -> None:
        st = self._fd_sub.update()
        if st is None or self._effectiveness is None:
            return
        mask = st.motor_failure_mask
        handled = self.handled_motor_failure_mask
        if st.fd_motor:
            if mask == handled or handled != 0 or mask.bit_count() != 1:
                return
            if mask >= 1 << self.num_motors:
                return
            log.warning("Removing motor from allocation (0x%x)", mask)
            self.handled_motor_failure_mask = mask
            b = self._effectiveness.copy()
            b[:, mask.bit_length() - 1] = 0.0
            self.allocation = ControlAllocation(b, *self._limits, self._method, scale=self._healthy_scale)
        elif handled:
            log.warning("Restoring all motors")
            self.handled_motor_failure_mask = 0
            self.allocation = ControlAllocation(self._effectiveness, *self._limits, self._method)
            self._gen = -1  # re-read parameters changed meanwhile

    def update(self, now_us: int) -> None:
        if self._params.generation != self._gen:
            self._update_params()
        if self.failure_mode and not self.fixedwing:
            self._check_for_motor_failures()
        mode = self._mode_sub.update()
        if mode is not None:
            self._mode = mode
        torque = self._torque_sub.update()
        thrust = self._thrust_sub.update()
        if torque is not None:
            self._torque = torque.xyz
            self._sample_us = torque.timestamp_sample_us
        if thrust is not None:
            self._thrust = thrust.xyz
        mode = self._mode
        if not mode.flag_control_allocation_enabled:
            return
        armed = mode.flag_armed
        last = self._last_run_us
        due = (torque is not None or armed != self._was_armed or last is None
               or now_us - last >= _BACKUP_US
               or (thrust is not None and now_us - last >= _THRUST_ONLY_MIN_US))
        if not due:
            return
        self._last_run_us = now_us
        self._was_armed = armed
        alloc = self.allocation
        if not armed or alloc is None:
            self._motors_pub.publish(ActuatorMotors(now_us, self._sample_us, self.reversible_flags,
                                                    MOTORS_DISARMED))
            if self.fixedwing:
                self._servos_pub.publish(ActuatorServos(now_us, self._sample_us, SERVOS_DISARMED))
            return
        if self.fixedwing:
            self._update_fixedwing(now_us, alloc)
            return
        u = alloc.allocate(self._torque, self._thrust)
        out = u
        if self.handled_motor_failure_mask:
            out = [_NAN if self.handled_motor_failure_mask >> i & 1 else v for i, v in enumerate(u)]
        self._motors_pub.publish(ActuatorMotors(now_us, self._sample_us, self.reversible_flags,
                                                (*out, *self._pad)))
        f = self._thrust
        clean = not alloc.saturated and alloc.torque_controllable and f[0] == 0.0 and f[1] == 0.0
        if clean and self._status_clean:
            return  # nothing changed for the consumers: everything achieved, nothing saturated
        if self._last_status_us is None or now_us - self._last_status_us >= _STATUS_MIN_US:
            self._last_status_us = now_us
            st = self._status(now_us, alloc, u)
            self._status_clean = clean and st.torque_setpoint_achieved and st.thrust_setpoint_achieved
            self._status_pub.publish(st)

    def _update_fixedwing(self, now_us: int, alloc: ControlAllocation) -> None:
        u = alloc.allocate(self._torque, self._thrust)
        n = self.num_motors
        servos = [v + t for v, t in zip(u[n:], self._servo_trim, strict=True)]
        self._motors_pub.publish(ActuatorMotors(now_us, self._sample_us, self.reversible_flags,
                                                (*u[:n], *self._pad)))
        self._servos_pub.publish(ActuatorServos(now_us, self._sample_us, (*servos, *self._servo_pad)))
        if self._last_status_us is None or now_us - self._last_status_us >= _STATUS_MIN_US:
            self._last_status_us = now_us
            st = self._status(now_us, alloc, u)
            st.actuator_saturation = st.actuator_saturation[:n] + self._sat_pad
            self._status_pub.publish(st)

    def _status(self, now_us: int, alloc: ControlAllocation, u: list[float]) -> ControlAllocatorStatus:
        a0, a1, a2, a3, a4, a5 = alloc.allocated_control(u)
        t, f = self._torque, self._thrust
        ut = (t[0] - a0, t[1] - a1, t[2] - a2)
        uf = (f[0] - a3, f[1] - a4, f[2] - a5)
        lo, hi = alloc.actuator_min, alloc.actuator_max
        sat = tuple([1 if v > hi[i] - _EPS else (2 if v < lo[i] + _EPS else 0) for i, v in enumerate(u)])
        return ControlAllocatorStatus(
            now_us, ut[0] * ut[0] + ut[1] * ut[1] + ut[2] * ut[2] < 1e-6, ut,
            uf[0] * uf[0] + uf[1] * uf[1] + uf[2] * uf[2] < 1e-6, uf, sat + self._sat_pad)
