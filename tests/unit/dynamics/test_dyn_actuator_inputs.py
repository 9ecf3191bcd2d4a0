"""DynamicsModule hands the model PX4's actuator_motors and actuator_servos as they are, and
disarmed / kill / termination blank both."""

import math

from fcu.bus import Bus
from fcu.msg.actuators import ActuatorMotors, ActuatorServos
from fcu.msg.outputs import ActuatorArmed
from fcu.msg.topics import actuator_armed, actuator_motors, actuator_servos
from fcu.params import Parameters
from fcu.system_params import PARAMS as SYS_PARAMS
from hil.dynamics import DynamicsModule
from hil.dynamics.bench import BenchVehicle
from hil.dynamics.params import PARAMS as SIH_PARAMS

TICK = 2500


def rig():
    bus = Bus()
    model = BenchVehicle()
    return bus, model, DynamicsModule(bus, Parameters([*SIH_PARAMS, *SYS_PARAMS]), model)


def test_motors_and_servos_reach_the_model():
    bus, model, dyn = rig()
    motors = (0.5,) * 4 + (math.nan,) * 8
    servos = (0.25, -1.0) + (math.nan,) * 6
    bus.publish(actuator_motors, ActuatorMotors(0, control=motors))
    bus.publish(actuator_servos, ActuatorServos(0, control=servos))
    dyn.update(0)
    dyn.update(TICK)
    assert model.last_motors == motors
    assert model.last_servos[:2] == (0.25, -1.0) and all(math.isnan(v) for v in model.last_servos[2:])


def test_no_messages_mean_empty_commands():
    bus, model, dyn = rig()
    dyn.update(0)
    dyn.update(TICK)
    assert model.last_motors == () and model.last_servos == ()


def test_disarmed_kill_and_termination_blank_motors_and_servos():
    for flags in ({"armed": False}, {"armed": True, "kill": True}, {"armed": True, "termination": True}):
        bus, model, dyn = rig()
        bus.publish(actuator_motors, ActuatorMotors(0, control=(0.7,) * 4))
        bus.publish(actuator_servos, ActuatorServos(0, control=(0.3,) * 8))
        bus.publish(actuator_armed, ActuatorArmed(0, **flags))
        dyn.update(0)
        dyn.update(TICK)
        assert (model.last_motors, model.last_servos) == ((), ()), flags
    bus, model, dyn = rig()
    bus.publish(actuator_servos, ActuatorServos(0, control=(0.3,) * 8))
    bus.publish(actuator_armed, ActuatorArmed(0, armed=True))
    dyn.update(0)
    dyn.update(TICK)
    assert model.last_servos == (0.3,) * 8
