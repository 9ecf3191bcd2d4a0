"""The contract suite fails on broken models (each fault below is caught by its test)."""

import math
import random

import pytest

from hil.dynamics.multicopter import Multicopter
from hil.vehicles.contract import ContractSubject, VehicleModelContract

C = VehicleModelContract()


def subject(cls) -> ContractSubject:
    return ContractSubject(cls.__name__, cls)


class Sinking(Multicopter):
    def step(self, motors, dt_s, servos=()):
        super().step(motors, dt_s, servos)
        x, y, z = self.position_ned
        self.position_ned = (x, y, z + 1e-6)


class WrongHover(Multicopter):
    hover_thrust = 0.3


class NanOnInf(Multicopter):
    def step(self, motors, dt_s, servos=()):
        super().step(motors, dt_s, servos)
        if any(m == math.inf for m in motors):
            self.velocity_ned = (math.nan, 0.0, 0.0)


class Pushed(Multicopter):
    """Falls faster than gravity: gains energy."""

    def __init__(self):
        super().__init__()
        self.set_disturbance(force_ned=(0.0, 0.0, 3.0))


class Noisy(Multicopter):
    def step(self, motors, dt_s, servos=()):
        super().step(motors, dt_s, servos)
        if not self.on_ground:
            vx, vy, vz = self.velocity_ned
            self.velocity_ned = (vx + random.gauss(0.0, 1e-6), vy, vz)


class StickyReset(Multicopter):
    def reset(self, position_ned=(0.0, 0.0, 0.0), yaw=0.0):
        v = self.velocity_ned
        super().reset(position_ned, yaw)
        self.velocity_ned = v


def test_the_real_model_passes_them_all():
    s = subject(Multicopter)
    C.test_is_a_vehicle_model(s)
    C.test_rests_on_the_ground(s, (), ())
    C.test_hovers_at_its_hover_thrust(s)
    C.test_state_stays_finite_for_any_command(s, 50.0)
    C.test_free_fall_gains_no_energy(s)
    C.test_deterministic(s)
    C.test_reset_gives_a_fresh_vehicle(s)


@pytest.mark.parametrize("cls, test", [
    (Sinking, lambda s: C.test_rests_on_the_ground(s, (), ())),
    (WrongHover, C.test_hovers_at_its_hover_thrust),
    (NanOnInf, lambda s: C.test_state_stays_finite_for_any_command(s, 50.0)),
    (Pushed, C.test_free_fall_gains_no_energy),
    (Noisy, C.test_deterministic),
    (StickyReset, C.test_reset_gives_a_fresh_vehicle),
], ids=["sinks", "wrong-hover", "nan", "energy", "nondeterministic", "reset"])
def test_fault_is_caught(cls, test):
    with pytest.raises(AssertionError):
        test(subject(cls))


def test_a_subclass_without_a_vehicle_fails_clearly():
    class TestNothing(VehicleModelContract):
        pass

    with pytest.raises(pytest.fail.Exception, match="set vehicle"):
        TestNothing().make_model()
