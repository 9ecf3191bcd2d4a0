"""Fixed-wing control allocation (CA_AIRFRAME 1): PX4 airframe 10041's motor + three surfaces."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fcu.allocation.fixedwing import (
    control_surfaces_from_params,
    fixedwing_allocation,
    fixedwing_effectiveness,
    forward_motors_from_params,
)
from fcu.allocation.module import ControlAllocator
from fcu.msg.offboard import VehicleThrustSetpoint, VehicleTorqueSetpoint
from fcu.msg.status import VehicleControlMode
from fcu.msg.topics import (
    actuator_motors,
    actuator_servos,
    control_allocator_status,
    vehicle_control_mode,
    vehicle_thrust_setpoint,
    vehicle_torque_setpoint,
)

AIRFRAME_10041 = {
    "CA_AIRFRAME": 1, "CA_ROTOR_COUNT": 1, "CA_ROTOR0_PX": 0.0, "CA_ROTOR0_PY": 0.0,
    "CA_SV_CS_COUNT": 3,
    "CA_SV_CS0_TYPE": 1, "CA_SV_CS0_TRQ_R": -0.5,
    "CA_SV_CS1_TYPE": 3, "CA_SV_CS1_TRQ_P": 1.0,
    "CA_SV_CS2_TYPE": 4, "CA_SV_CS2_TRQ_Y": 1.0,
}


@pytest.fixture
def fw_params(params):
    for k, v in AIRFRAME_10041.items():
        params.set(k, v)
    return params


def _effectiveness(p):
    return fixedwing_effectiveness(forward_motors_from_params(p), control_surfaces_from_params(p))


def _alloc(p):
    return fixedwing_allocation(forward_motors_from_params(p), control_surfaces_from_params(p))


def test_effectiveness_columns(fw_params) -> None:
    b = _effectiveness(fw_params)
    assert b.shape == (6, 4)
    assert b[:, 0] == pytest.approx([0, 0, 0, 6.5, 0, 0])  # motor: thrust +x only, no propeller torque
    assert b[:, 1] == pytest.approx([-0.5, 0, 0, 0, 0, 0])
    assert b[:, 2] == pytest.approx([0, 1, 0, 0, 0, 0])
    assert b[:, 3] == pytest.approx([0, 0, 1, 0, 0, 0])


def test_motor_axis_and_km_ignored(fw_params) -> None:
    fw_params.set("CA_ROTOR0_AZ", -1.0)
    fw_params.set("CA_ROTOR0_KM", 0.05)
    b = _effectiveness(fw_params)
    assert b[:, 0] == pytest.approx([0, 0, 0, 6.5, 0, 0])


def test_offset_motor_gives_yaw_torque(fw_params) -> None:
    fw_params.set("CA_ROTOR0_PY", 0.2)  # right of the centreline: pushing forward yaws left
    b = _effectiveness(fw_params)
    assert b[2, 0] == pytest.approx(-0.2 * 6.5)


def test_flaps_have_no_torque(fw_params) -> None:
    fw_params.set("CA_SV_CS_COUNT", 4)
    fw_params.set("CA_SV_CS3_TYPE", 9)
    fw_params.set("CA_SV_CS3_TRQ_R", 0.7)
    assert control_surfaces_from_params(fw_params)[3].torque_rpy == (0.0, 0.0, 0.0)


def test_pseudo_inverse_without_rpy_normalisation(fw_params) -> None:
    a = _alloc(fw_params)
    # roll torque 0.2 needs −0.4 on the left aileron (TRQ_R −0.5); thrust x maps 1:1 to the motor
    assert a.allocate((0.2, -0.3, 0.1), (0.6, 0.0, 0.0)) == pytest.approx([0.6, -0.4, -0.3, 0.1])


def test_clipping_per_actuator(fw_params) -> None:
    a = _alloc(fw_params)
    u = a.allocate((0.8, 1.5, -2.0), (1.3, 0.0, 0.0))
    assert u == pytest.approx([1.0, -1.0, 1.0, -1.0])
    assert a.saturated


def test_negative_thrust_clipped_at_zero(fw_params) -> None:
    assert _alloc(fw_params).allocate((0.0, 0.0, 0.0), (-0.5, 0.0, 0.0))[0] == 0.0


def _module(bus, params, armed=True):
    ca = ControlAllocator(bus, params)
    bus.publish(vehicle_control_mode, VehicleControlMode(0, flag_armed=armed))
    motors, servos, status = (bus.subscribe(actuator_motors), bus.subscribe(actuator_servos),
                              bus.subscribe(control_allocator_status))
    return ca, motors, servos, status


def test_module_publishes_motor_and_servos(bus, fw_params) -> None:
    fw_params.set("CA_SV_CS1_TRIM", 0.1)
    ca, motors, servos, status = _module(bus, fw_params)
    bus.publish(vehicle_thrust_setpoint, VehicleThrustSetpoint(1000, 1000, (0.7, 0.0, 0.0)))
    bus.publish(vehicle_torque_setpoint, VehicleTorqueSetpoint(1000, 1000, (-0.1, 0.2, 0.05)))
    ca.update(1000)
    m = motors.get().control
    s = servos.get().control
    assert m[0] == pytest.approx(0.7)
    assert all(math.isnan(v) for v in m[1:])
    assert s[:3] == pytest.approx((0.2, 0.3, 0.05))  # elevator 0.2 + its trim 0.1
    assert all(math.isnan(v) for v in s[3:])
    st = status.get()
    assert st.torque_setpoint_achieved and st.thrust_setpoint_achieved


def test_module_saturation_reported_for_rate_loop(bus, fw_params) -> None:
    ca, motors, servos, status = _module(bus, fw_params)
    bus.publish(vehicle_thrust_setpoint, VehicleThrustSetpoint(1000, 1000, (0.5, 0.0, 0.0)))
    bus.publish(vehicle_torque_setpoint, VehicleTorqueSetpoint(1000, 1000, (0.8, 0.0, 0.0)))
    ca.update(1000)
    st = status.get()
    assert servos.get().control[0] == -1.0
    assert not st.torque_setpoint_achieved
    assert st.unallocated_torque[0] == pytest.approx(0.3)


def test_trim_does_not_widen_the_range(bus, fw_params) -> None:
    fw_params.set("CA_SV_CS2_TRIM", 0.3)
    ca, motors, servos, status = _module(bus, fw_params)
    bus.publish(vehicle_torque_setpoint, VehicleTorqueSetpoint(1000, 1000, (0.0, 0.0, 0.9)))
    ca.update(1000)
    assert servos.get().control[2] == pytest.approx(1.0)


def test_module_disarmed_all_nan(bus, fw_params) -> None:
    ca, motors, servos, status = _module(bus, fw_params, armed=False)
    bus.publish(vehicle_torque_setpoint, VehicleTorqueSetpoint(1000, 1000, (0.1, 0.1, 0.1)))
    ca.update(1000)
    assert all(math.isnan(v) for v in motors.get().control)
    assert all(math.isnan(v) for v in servos.get().control)


def test_multicopter_path_publishes_no_servos(bus, params) -> None:
    ca, motors, servos, status = _module(bus, params)
    bus.publish(vehicle_thrust_setpoint, VehicleThrustSetpoint(1000, 1000, (0.0, 0.0, -0.5)))
    bus.publish(vehicle_torque_setpoint, VehicleTorqueSetpoint(1000, 1000, (0.0, 0.0, 0.0)))
    ca.update(1000)
    assert motors.get().control[:4] == pytest.approx([0.5] * 4)
    assert servos.get() is None
    assert not ca.fixedwing
    assert np.isfinite(ca.allocation.mix).all()
