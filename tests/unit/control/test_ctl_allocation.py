"""Effectiveness, mix normalisation, desaturation, and the control_allocator module."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fcu.allocation.allocation import AllocationMethod, ControlAllocation
from fcu.allocation.effectiveness import effectiveness_matrix, rotors_from_params
from fcu.allocation.module import ControlAllocator
from fcu.msg.actuators import NUM_MOTORS
from fcu.msg.offboard import VehicleThrustSetpoint, VehicleTorqueSetpoint
from fcu.msg.status import VehicleControlMode
from fcu.msg.topics import (
    actuator_motors,
    control_allocator_status,
    vehicle_control_mode,
    vehicle_thrust_setpoint,
    vehicle_torque_setpoint,
)

S = math.sqrt(0.5)
# reference §4.5 derived mix: rows motors 1-4, columns roll, pitch, yaw, Tz
REF_MIX = np.array([[-S, S, 1, -1], [S, -S, 1, -1], [S, S, -1, -1], [-S, -S, -1, -1]])


def _alloc(params, method=AllocationMethod.AUTOMATIC) -> ControlAllocation:
    b = effectiveness_matrix(rotors_from_params(params))
    return ControlAllocation(b, [0.0] * 4, [1.0] * 4, method)


def test_effectiveness_quad_x(params) -> None:
    b = effectiveness_matrix(rotors_from_params(params))
    assert b.shape == (6, 4)
    assert b[0] == pytest.approx([-0.975, 0.975, 0.975, -0.975])
    assert b[1] == pytest.approx([0.975, -0.975, 0.975, -0.975])
    assert b[2] == pytest.approx([0.325, 0.325, -0.325, -0.325])
    assert np.all(b[3:5] == 0.0)
    assert b[5] == pytest.approx([-6.5] * 4)


def test_mix_matches_reference_derivation(params) -> None:
    a = _alloc(params)
    assert a.mix[:, [0, 1, 2, 5]] == pytest.approx(REF_MIX, abs=1e-6)


def test_hover_split(params) -> None:
    assert _alloc(params).allocate((0.0, 0.0, 0.0), (0.0, 0.0, -0.5)) == pytest.approx([0.5] * 4)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_pure_torque_follows_mix_signs(params, axis) -> None:
    torque = [0.0, 0.0, 0.0]
    torque[axis] = 0.1
    u = _alloc(params).allocate(tuple(torque), (0.0, 0.0, -0.5))
    expected = [0.5 + 0.1 * REF_MIX[i, axis] for i in range(4)]
    assert u == pytest.approx(expected, abs=1e-9)


def test_saturation_keeps_roll_authority_and_reduces_thrust(params) -> None:
    u = _alloc(params).allocate((0.5, 0.0, 0.0), (0.0, 0.0, -0.9))
    assert max(u) == pytest.approx(1.0)
    assert u[1] - u[0] == pytest.approx(2 * 0.5 * S)  # full roll differential kept
    assert sum(u) / 4 < 0.9  # collective reduced


def test_low_thrust_saturation_does_not_raise_thrust(params) -> None:
    u = _alloc(params).allocate((0.5, 0.0, 0.0), (0.0, 0.0, -0.1))
    assert min(u) == pytest.approx(0.0)
    assert sum(u) / 4 <= 0.1 + 1e-9  # airmode off: never increases thrust


def test_yaw_is_reduced_before_roll_pitch(params) -> None:
    a = _alloc(params)
    u = a.allocate((0.3, 0.0, 1.0), (0.0, 0.0, -0.5))
    achieved = a.allocated_control(u)
    assert achieved[0] == pytest.approx(0.3, abs=1e-6)
    assert 0.0 < achieved[2] < 1.0


def test_pseudo_inverse_method_clips(params) -> None:
    u = _alloc(params, AllocationMethod.PSEUDO_INVERSE).allocate((0.5, 0.0, 0.0), (0.0, 0.0, -0.9))
    assert u == pytest.approx([0.9 - 0.5 * S, 1.0, 1.0, 0.9 - 0.5 * S])


def test_allocated_control_roundtrip_when_unsaturated(params) -> None:
    a = _alloc(params)
    c = (0.05, -0.03, 0.02)
    assert a.allocated_control(a.allocate(c, (0.0, 0.0, -0.5))) == pytest.approx(c + (0.0, 0.0, -0.5))


def test_hexa_geometry_builds_and_hovers(params) -> None:
    params.set("CA_ROTOR_COUNT", 6)
    for i in range(6):
        ang = math.radians(60 * i + 30)
        params.set(f"CA_ROTOR{i}_PX", 0.2 * math.cos(ang))
        params.set(f"CA_ROTOR{i}_PY", 0.2 * math.sin(ang))
        params.set(f"CA_ROTOR{i}_KM", 0.05 if i % 2 else -0.05)
    b = effectiveness_matrix(rotors_from_params(params))
    a = ControlAllocation(b, [0.0] * 6, [1.0] * 6)
    assert a.allocate((0.0, 0.0, 0.0), (0.0, 0.0, -0.4)) == pytest.approx([0.4] * 6)


def _mode(bus, armed: bool, alloc: bool = True) -> None:
    bus.publish(vehicle_control_mode, VehicleControlMode(0, flag_armed=armed,
                                                         flag_control_allocation_enabled=alloc))


def _sp(bus, t_us: int, torque=(0.0, 0.0, 0.0), thrust=(0.0, 0.0, -0.5)) -> None:
    bus.publish(vehicle_torque_setpoint, VehicleTorqueSetpoint(t_us, t_us, torque))
    bus.publish(vehicle_thrust_setpoint, VehicleThrustSetpoint(t_us, t_us, thrust))


def test_module_disarmed_publishes_all_nan(bus, params) -> None:
    m = ControlAllocator(bus, params)
    _mode(bus, armed=False)
    _sp(bus, 2500)
    m.update(2500)
    out = bus.latest(actuator_motors)
    assert len(out.control) == NUM_MOTORS and all(math.isnan(v) for v in out.control)


def test_module_armed_hover_and_unused_slots_nan(bus, params) -> None:
    m = ControlAllocator(bus, params)
    params.set("CA_R_REV", 0b0010)
    _mode(bus, armed=True)
    _sp(bus, 2500)
    m.update(2500)
    out = bus.latest(actuator_motors)
    assert out.control[:4] == pytest.approx((0.5,) * 4)
    assert all(math.isnan(v) for v in out.control[4:])
    assert out.reversible_flags == 0b0010
    assert out.timestamp_sample_us == 2500


def test_module_silent_when_allocation_disabled(bus, params) -> None:
    m = ControlAllocator(bus, params)
    _mode(bus, armed=True, alloc=False)
    _sp(bus, 2500)
    m.update(2500)
    assert bus.latest(actuator_motors) is None


def test_module_run_schedule(bus, params) -> None:
    m = ControlAllocator(bus, params)
    _mode(bus, armed=True)
    _sp(bus, 2500)
    m.update(2500)
    m.update(5000)  # nothing new
    assert bus.generation(actuator_motors) == 1
    bus.publish(vehicle_thrust_setpoint, VehicleThrustSetpoint(6000, 6000, (0.0, 0.0, -0.6)))
    m.update(6000)  # thrust only, < 5 ms since last run
    assert bus.generation(actuator_motors) == 1
    m.update(2500 + 50_000)  # backup schedule
    assert bus.generation(actuator_motors) == 2
    assert bus.latest(actuator_motors).control[0] == pytest.approx(0.6)
    _mode(bus, armed=False)
    m.update(2500 + 50_001)  # arming change
    assert math.isnan(bus.latest(actuator_motors).control[0])


def test_module_status_reports_unallocated_torque(bus, params) -> None:
    m = ControlAllocator(bus, params)
    _mode(bus, armed=True)
    _sp(bus, 2500, torque=(0.9, 0.0, 0.0), thrust=(0.0, 0.0, -0.5))
    m.update(2500)
    st = bus.latest(control_allocator_status)
    assert not st.torque_setpoint_achieved and st.unallocated_torque[0] > 0.0
    assert 1 in st.actuator_saturation


def test_module_nan_thrust_stops_motors(bus, params) -> None:
    m = ControlAllocator(bus, params)
    _mode(bus, armed=True)
    _sp(bus, 2500, thrust=(0.0, 0.0, math.nan))
    m.update(2500)
    assert all(math.isnan(v) for v in bus.latest(actuator_motors).control)


def test_module_status_returns_to_achieved_then_goes_quiet(bus, params) -> None:
    m = ControlAllocator(bus, params)
    _mode(bus, armed=True)
    _sp(bus, 2500, torque=(0.9, 0.0, 0.0))
    m.update(2500)
    assert not bus.latest(control_allocator_status).torque_setpoint_achieved
    _sp(bus, 10_000)
    m.update(10_000)
    st = bus.latest(control_allocator_status)
    assert st.torque_setpoint_achieved and st.unallocated_torque == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)
    gen = bus.generation(control_allocator_status)
    for k in range(5, 20):
        _sp(bus, k * 2500 * 4)
        m.update(k * 2500 * 4)
    assert bus.generation(control_allocator_status) == gen


def test_reversible_motor_may_go_negative(params) -> None:
    b = effectiveness_matrix(rotors_from_params(params))
    a = ControlAllocation(b, [-1.0, 0.0, 0.0, 0.0], [1.0] * 4, AllocationMethod.PSEUDO_INVERSE)
    u = a.allocate((0.0, 0.0, 0.0), (0.0, 0.0, 0.2))  # downward thrust
    assert u[0] == pytest.approx(-0.2) and u[1:] == [0.0, 0.0, 0.0]


def test_unrolled_unsaturated_path_gives_the_same_floats_as_the_generic_path(params):
    import random

    fast = _alloc(params)
    slow = _alloc(params)
    assert fast._fast is not None
    slow._fast = None
    rng = random.Random(4)
    cases = [((0.0, 0.0, 0.0), (0.0, 0.0, -0.5)), ((math.nan, 0.0, 0.0), (0.0, 0.0, -0.5)),
             ((0.0, 0.0, 0.0), (0.0, 0.0, math.nan)), ((0.3, -0.2, 0.2), (0.0, 0.0, -0.9))]
    cases += [((rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)),
               (0.0, 0.0, rng.uniform(-1.0, 0.0))) for _ in range(300)]
    hits = 0
    for torque, thrust in cases:
        a, b = fast.allocate(torque, thrust), slow.allocate(torque, thrust)
        assert [repr(x) for x in a] == [repr(x) for x in b], (torque, thrust)
        assert fast.saturated == slow.saturated
        hits += not slow.saturated
    assert 0 < hits < len(cases)  # both branches exercised
