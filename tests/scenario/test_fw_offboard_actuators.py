"""Fixed-wing Offboard below the attitude loop, as the Offboard page lists it for ROS 2
(thrust_and_torque: VehicleThrustSetpoint + VehicleTorqueSetpoint; direct_actuator:
ActuatorMotors + ActuatorServos): a companion publishes PX4's uORB topics on the vehicle's bus at
20 Hz (what the DDS bridge does with a ROS 2 node's messages) while PX4 SIH's airplane flies,
in lockstep. The airplane is put in the air at cruise speed in Stabilized first (as
tests/scenario/test_fw_attitude.py does), then switched to Offboard; the pilot's joystick stays
connected (sticks centred, MANUAL_CONTROL at 10 Hz)."""

from __future__ import annotations

import math

import pytest

from fcu.msg import NavState
from fcu.msg import topics as t
from fcu.msg.actuators import NUM_MOTORS, NUM_SERVOS, ActuatorMotors, ActuatorServos
from fcu.msg.offboard import OffboardControlMode, VehicleThrustSetpoint, VehicleTorqueSetpoint
from tests.scenario.test_fw_attitude import MAIN_OFFBOARD, airplane, joy, stabilized_in_flight, true_euler_deg

NAN = math.nan


@pytest.fixture
def flying():
    s = airplane(truth_estimator=True)
    stabilized_in_flight(s)
    s.stream(lambda: joy(s), 3.0, rate_hz=10)
    s.every(0.1, lambda: s.send(joy(s)))  # the pilot's joystick stays connected, sticks centred
    yield s
    s.close()


def companion(s, flags: dict[str, bool], setpoints):
    """Publish offboard_control_mode(flags) and ``setpoints(now_us)`` every 50 ms."""
    def publish() -> None:
        bus, now = s.vehicle.bus, s.vehicle.now_us
        bus.publish(t.offboard_control_mode, OffboardControlMode(now, **flags))
        for topic, msg in setpoints(now):
            bus.publish(topic, msg)
    return s.every(0.05, publish)


def test_thrust_and_torque_roll_the_airplane_through_the_allocator(flying):
    s = flying
    torque = {"roll": 0.0}

    def setpoints(now):
        return [(t.vehicle_thrust_setpoint, VehicleThrustSetpoint(now, now, (0.6, 0.0, 0.0))),
                (t.vehicle_torque_setpoint, VehicleTorqueSetpoint(now, now, (torque["roll"], 0.0, 0.0)))]

    companion(s, {"thrust_and_torque": True}, setpoints)
    s.run(0.5)
    assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
    assert s.status.nav_state == NavState.OFFBOARD
    cm = s.vehicle.bus.latest(t.vehicle_control_mode)
    assert cm.flag_control_allocation_enabled and not cm.flag_control_rates_enabled
    torque["roll"] = 0.3
    start = true_euler_deg(s)[0]
    s.run(0.6)
    servos = s.vehicle.bus.latest(t.actuator_servos).control
    motors = s.vehicle.bus.latest(t.actuator_motors).control
    assert servos[0] < -0.1  # right roll torque: left aileron up (CA_SV_CS0_TRQ_R -0.5)
    assert motors[0] == pytest.approx(0.6, abs=0.05)  # the thrust setpoint, body x
    assert true_euler_deg(s)[0] - start > 10.0 and s.vehicle.model.rates_frd[0] > 0.0
    torque["roll"] = -0.3
    top = true_euler_deg(s)[0]
    s.run(1.2)
    assert s.vehicle.bus.latest(t.actuator_servos).control[0] > 0.1
    assert true_euler_deg(s)[0] < top - 10.0
    assert s.status.nav_state == NavState.OFFBOARD and s.status.armed


def test_direct_actuators_move_the_surfaces_and_the_motor_without_the_allocator(flying):
    s = flying
    cmd = {"elevator": 0.0, "throttle": 0.5}

    def setpoints(now):
        servos = (0.0, cmd["elevator"], 0.0) + (NAN,) * (NUM_SERVOS - 3)
        motors = (cmd["throttle"],) + (NAN,) * (NUM_MOTORS - 1)
        return [(t.actuator_motors, ActuatorMotors(now, control=motors)),
                (t.actuator_servos, ActuatorServos(now, control=servos))]

    companion(s, {"direct_actuator": True}, setpoints)
    s.run(0.5)
    assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
    cm = s.vehicle.bus.latest(t.vehicle_control_mode)
    assert not cm.flag_control_allocation_enabled  # PX4: the allocator publishes nothing
    cmd["elevator"] = 0.5  # positive elevator: nose up
    pitch0 = true_euler_deg(s)[1]
    s.run(0.5)
    assert s.vehicle.bus.latest(t.actuator_servos).control[1] == pytest.approx(0.5)
    assert s.vehicle.model.rates_frd[1] > 0.0 and true_euler_deg(s)[1] > pitch0 + 3.0
    cmd.update(elevator=0.0, throttle=0.0)
    s.run(0.3)
    assert s.vehicle.bus.latest(t.actuator_motors).control[0] == 0.0
    assert s.status.nav_state == NavState.OFFBOARD and s.status.armed
