"""OutputModule: topics in, drivers and actuator_outputs / esc_status out."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from drivers.output import open_output
from fcu.bus import Bus
from fcu.msg.actuators import ActuatorMotors, ActuatorServos
from fcu.msg.outputs import ActuatorArmed, EscReport, EscStatus
from fcu.msg.status import ArmingState, NavState, VehicleStatus
from fcu.msg.topics import (
    actuator_armed,
    actuator_motors,
    actuator_outputs,
    actuator_servos,
    esc_status,
    mavlink_log,
    vehicle_status,
)
from fcu.output import OutputModule
from fcu.output.params import PARAMS
from fcu.params.store import Parameters

NAN = float("nan")
ROOT = Path(__file__).resolve().parents[3]


def motors(t, *u, rev=0):
    return ActuatorMotors(t, reversible_flags=rev, control=tuple(u) + (NAN,) * (12 - len(u)))


@pytest.fixture
def setup():
    p = Parameters(PARAMS)
    for i in range(1, 5):
        p.set(f"PWM_MAIN_FUNC{i}", 100 + i)
    p.set("PWM_MAIN_FUNC5", 201)
    bus = Bus()
    v = open_output("virtual://v?watchdog=0")
    s = open_output("sim://")
    mod = OutputModule(bus, p, [v, s])
    yield bus, p, mod, v, s
    mod.close()


def tick(bus, mod, t, m, status=None, servos=None):
    bus.publish(actuator_motors, m)
    if status is not None:
        bus.publish(vehicle_status, status)
    if servos is not None:
        bus.publish(actuator_servos, servos)
    mod.update(t)


def test_vehicle_status_arming_drives_outputs_and_sim(setup):
    bus, p, mod, v, s = setup
    armed = VehicleStatus(0, arming_state=ArmingState.ARMED, nav_state=NavState.OFFBOARD)
    for k in range(300):
        tick(bus, mod, k * 2500, motors(k * 2500, 0.5, 0.0, -0.3, NAN), armed,
             ActuatorServos(k * 2500, control=(0.5,) + (NAN,) * 14))
    assert v.last_values["PWM_MAIN"][:5] == (1500.0, 1000.0, 1000.0, 1000.0, 1750.0)
    assert s.motors[:2] == (0.5, 0.0) and math.isnan(s.motors[2]) and math.isnan(s.motors[3])
    assert s.motor_thrust()[:4] == (0.5, 0.0, 0.0, 0.0)
    assert s.servos[0] == 0.5
    out = bus.latest(actuator_outputs)
    assert out.group == "PWM_MAIN" and out.noutputs == 8 and len(out.output) == 16
    assert out.output[:5] == (1500.0, 1000.0, 1000.0, 1000.0, 1750.0)


def test_termination_nav_state_gives_failsafe(setup):
    bus, p, mod, v, s = setup
    p.set("PWM_MAIN_FAIL1", 1200)
    armed = VehicleStatus(0, arming_state=ArmingState.ARMED)
    for k in range(300):
        tick(bus, mod, k * 2500, motors(k * 2500, 0.5, 0.5, 0.5, 0.5), armed)
    term = VehicleStatus(0, arming_state=ArmingState.ARMED, nav_state=NavState.TERMINATION)
    tick(bus, mod, 300 * 2500, motors(0, 0.5, 0.5, 0.5, 0.5), term)
    assert v.last_values["PWM_MAIN"][:5] == (1200.0, 1000.0, 1000.0, 1000.0, 1500.0)
    assert all(math.isnan(x) for x in s.motors[:4])


def test_actuator_armed_kill_takes_precedence(setup):
    bus, p, mod, v, s = setup
    for k in range(300):
        bus.publish(actuator_armed, ActuatorArmed(k, armed=True))
        tick(bus, mod, k * 2500, motors(k, 0.5, 0.5, 0.5, 0.5),
             VehicleStatus(0, arming_state=ArmingState.DISARMED))
    assert v.last_values["PWM_MAIN"][0] == 1500.0  # actuator_armed wins over vehicle_status
    bus.publish(actuator_armed, ActuatorArmed(0, armed=True, kill=True))
    tick(bus, mod, 301 * 2500, motors(0, 0.5, 0.5, 0.5, 0.5))
    assert v.last_values["PWM_MAIN"][:4] == (1000.0,) * 4
    assert all(math.isnan(x) for x in s.motors[:4])


def test_param_change_reconfigures_drivers(setup):
    bus, p, mod, v, s = setup
    p.set("PWM_MAIN_DIS1", 900)
    tick(bus, mod, 0, motors(0, 0.5))
    assert v.last_values["PWM_MAIN"][0] == 900.0
    assert v.configs["PWM_MAIN"].disarmed[0] == 900.0


def test_prearm_check_reports_real_outputs_without_arm(tmp_path):
    from tests.contract.fakes import FakeSMBus

    p = Parameters(PARAMS)
    p.set("PWM_MAIN_FUNC1", 101)
    d = open_output("pca9685+i2c://1/0x40", params=p, smbus=FakeSMBus())
    mod = OutputModule(Bus(), p, [d, open_output("sim://")])
    assert mod.prearm_check() == ["Output pca9685+i2c://1/0x40 not enabled for arming (add arm=1)"]
    mod.close()
    assert "closed" in mod.prearm_check()[-1]


def test_real_output_without_functions_is_reported(tmp_path):
    """A real output with no function mapped sends disarmed values only: said at start (as a
    STATUSTEXT-bound mavlink_log) and at arming, naming the parameters and a rig file."""
    from tests.contract.fakes import FakeSMBus

    p = Parameters(PARAMS)
    bus = Bus()
    d = open_output("pca9685+i2c://1/0x40?arm=1", params=p, smbus=FakeSMBus())
    mod = OutputModule(bus, p, [d, open_output("virtual://twin")])
    (text,) = mod.unmapped_warnings()
    assert "pca9685+i2c://1/0x40?arm=1: no output function mapped (PWM_MAIN_FUNCn all 0)" in text
    assert "--params-file config/rigs/pi_sysfs_pwm_2esc.params" in text
    assert (ROOT / "config/rigs/pi_sysfs_pwm_2esc.params").exists()
    logs = bus.subscribe(mavlink_log)
    tick(bus, mod, 0, motors(0, 0.5))
    assert logs.update().text == text
    assert mod.prearm_check() == [text]
    p.set("PWM_MAIN_FUNC1", 101)
    tick(bus, mod, 2500, motors(0, 0.5))
    assert mod.unmapped_warnings() == [] and mod.prearm_check() == []
    mod.close()


class _EscSource:
    groups = ()
    real = False
    allow_arm = True
    closed = False

    def __init__(self):
        self.polled = 0

    def configure(self, group, config):
        pass

    def write(self, cmd):
        pass

    def poll(self, now_us):
        self.polled += 1

    def esc_status(self, now_us):
        return EscStatus(now_us, esc_count=1, esc_online_flags=1, esc=(EscReport(now_us, esc_rpm=5),))

    def close(self):
        self.closed = True


def test_esc_status_published_at_10hz():
    bus = Bus()
    src = _EscSource()
    mod = OutputModule(bus, Parameters(PARAMS), [src])
    for k in range(400):
        mod.update(k * 2500)
    assert src.polled == 400
    assert bus.generation(esc_status) == 10
    assert bus.latest(esc_status).esc[0].esc_rpm == 5
