"""The contract every vehicle model passes, as pytest tests (needs pytest).

What it checks, for any :class:`hil.dynamics.base.VehicleModel`:

* it is one: the protocol's members, a known ``vehicle_type``, a ``hover_thrust`` in (0, 1]
  or None (a multicopter that flies must declare one);
* at rest on the ground with no, zero or NaN commands (motors and servos) it stays exactly put
  for 10 s: no sinking, no drift, level, and the accelerometer reads (0, 0, −g);
* a multicopter hovers at its ``hover_thrust`` (after the spool-up the vertical acceleration
  stays under 0.05 g and the vertical speed does not grow; no rotation), climbs at 1.1× and
  sinks at 0.9× of it (other vehicle types skip this);
* no NaN or inf in the state (nor in ``specific_force_frd``) for any command: NaN, ±inf,
  out of range, too few or too many entries, on the ground and in the air; dt = 0 is a no-op,
  a negative or NaN dt raises ValueError;
* a multicopter in free fall with motors off from 100 m: vertical speed ≤ g·t and close to it
  early on (drag only slows it), mechanical energy never grows, no sideways drift or rotation,
  the accelerometer reads ≈ 0; from 1 m it lands and stays at z = 0 (no sinking); other vehicle
  types skip this;
* a rover (``vehicle_type == "rover"``) is always on the ground: ``reset`` to any height puts it
  at z = 0; every motor at +1 (PX4's rover layouts: forward) accelerates it along +x body to a
  bounded top speed, level, without turning or drifting sideways; its
  ``turn_right_commands`` (a model attribute: ``(motors, servos)`` of a forward right turn in
  its own actuator layout) make it drive forward with the yaw increasing;
* deterministic: two fresh models given the same inputs end in bit-identical states;
* ``reset`` works: a used model after ``reset(p, yaw)`` is at rest at p, heading yaw, and then
  behaves bit for bit like a fresh model after the same reset.

A vehicle marked ``stationary`` (the bench) skips hovering and, instead of falling, must stay
at rest on its stand. A fixed-wing model gets the generic checks: resting with throttle 0,
finite state for any command, determinism and ``reset``.

How to run it on your model:

* Subclass :class:`VehicleModelContract` in your own tests and set ``vehicle`` to its
  registry name (or ``"my_pkg.models:Hexa"``), optionally ``param_values``; or override
  :meth:`VehicleModelContract.make_model` for a model not in the registry::

      from hil.vehicles.contract import VehicleModelContract

      class TestHexa(VehicleModelContract):
          vehicle = "hexa_example"

* ``pytest --pyargs hil.vehicles.contract`` runs :class:`TestRegisteredVehicles`: the contract
  on every installed vehicle (built-in and plugins alike).
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from itertools import pairwise

import pytest

from hil.dynamics.base import VEHICLE_TYPES, VehicleModel
from hil.vehicles.entry import MODEL_MEMBERS, VehicleEntry
from hil.vehicles.params import vehicle_parameters
from hil.vehicles.registry import find_vehicle, vehicle_names

G = 9.80665
G_RANGE = (9.78, 9.84)
"""m/s²: a model's gravity must be Earth's (Gazebo worlds use 9.8, PX4 SIH 9.80665)."""
DT_S = 0.0025
"""The simulator module's step (400 Hz)."""
NAN = math.nan
MOTOR_SLOTS = 12
SERVO_SLOTS = 8
ODD_VALUES = (NAN, math.inf, -math.inf, -1e9, -1.0, -0.5, 0.0, 0.25, 0.5, 1.0, 1.5, 1e9)
ROVER_TOP_SPEED_BOUND_MPS = 40.0
"""No rover's top speed at full command may exceed this."""


@dataclass(frozen=True, slots=True)
class ContractSubject:
    """What the tests run on: ``make()`` returns a fresh model at rest at the origin."""

    name: str
    make: Callable[[], VehicleModel]
    stationary: bool = False


def state_of(model: VehicleModel) -> tuple:
    """The model's whole observable state except ``time_s``."""
    return (model.position_ned, model.velocity_ned, model.accel_ned, model.q, model.rates_frd,
            model.on_ground, model.specific_force_frd())


def gravity_of(model: VehicleModel) -> float:
    """The model's gravity, m/s², from its accelerometer at rest on the ground."""
    model.step((), DT_S)
    return -model.specific_force_frd()[2]


def finite(values: Sequence[float]) -> bool:
    return all(math.isfinite(v) for v in values)


def run(model: VehicleModel, seconds: float, motors: Sequence[float] = (), servos: Sequence[float] = (),
        check: Callable[[VehicleModel, int], None] | None = None) -> None:
    for k in range(round(seconds / DT_S)):
        model.step(motors, DT_S, servos)
        if check is not None:
            check(model, k)


def random_commands(rng: random.Random, odd: bool) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """One step's (motors, servos): in range, or (odd) any float of :data:`ODD_VALUES` and any
    length."""
    if not odd:
        return (tuple(rng.random() for _ in range(MOTOR_SLOTS)),
                tuple(rng.uniform(-1.0, 1.0) for _ in range(SERVO_SLOTS)))
    n_m = rng.choice((0, 1, 4, MOTOR_SLOTS, 16))
    n_s = rng.choice((0, 1, SERVO_SLOTS, 12))
    pick = lambda: rng.choice(ODD_VALUES) if rng.random() < 0.7 else rng.uniform(-2.0, 2.0)  # noqa: E731
    return tuple(pick() for _ in range(n_m)), tuple(pick() for _ in range(n_s))


class VehicleModelContract:
    """Subclass, set ``vehicle`` (registry name or ``module:Class``) or override
    :meth:`make_model`; pytest then runs every ``test_*`` below on that model.

    Attributes:
        vehicle: registry name or ``module.path:Class`` of the model under test.
        param_values: parameter values set on the store the model is built from.
        stationary: None = the registry entry's ``stationary``; True/False to override.
    """

    vehicle: str | None = None
    param_values: Mapping[str, float | int] = {}
    stationary: bool | None = None

    def entry(self) -> VehicleEntry | None:
        return find_vehicle(self.vehicle) if self.vehicle else None

    def make_model(self) -> VehicleModel:
        """A fresh model at rest at the origin (default: from the registry entry, built from
        a parameter store with its defaults and ``param_values``)."""
        entry = self.entry()
        if entry is None:
            pytest.fail(f"{type(self).__name__}: set vehicle = 'name' or override make_model()")
        return entry.create(vehicle_parameters(entry, self.param_values))

    @pytest.fixture
    def subject(self) -> ContractSubject:
        entry = self.entry()
        stationary = self.stationary if self.stationary is not None else bool(entry and entry.stationary)
        return ContractSubject(self.vehicle or type(self).__name__, self.make_model, stationary)

    # --- the model is a VehicleModel ------------------------------------------------------
    def test_is_a_vehicle_model(self, subject: ContractSubject) -> None:
        model = subject.make()
        missing = [m for m in MODEL_MEMBERS if not hasattr(model, m)]
        assert not missing, f"{subject.name} lacks {missing}"
        assert isinstance(model, VehicleModel)
        assert model.vehicle_type in VEHICLE_TYPES
        h = model.hover_thrust
        assert h is None or 0.0 < h <= 1.0, f"hover_thrust {h!r} is not in (0, 1]"
        if model.vehicle_type == "multicopter" and not subject.stationary:
            assert h is not None, "a multicopter that flies must declare its hover_thrust"
        assert finite(model.position_ned + model.velocity_ned + model.accel_ned + model.q + model.rates_frd)
        assert model.on_ground and model.position_ned[2] == 0.0

    # --- ground ---------------------------------------------------------------------------
    @pytest.mark.parametrize("motors, servos", [
        ((), ()),
        ((0.0,) * MOTOR_SLOTS, (0.0,) * SERVO_SLOTS),
        ((NAN,) * MOTOR_SLOTS, (NAN,) * SERVO_SLOTS),
    ], ids=["empty", "zero", "nan"])
    def test_rests_on_the_ground(self, subject: ContractSubject, motors, servos) -> None:
        model = subject.make()
        model.reset((3.0, -2.0, 0.0), 0.7)
        start = state_of(model)
        run(model, 10.0, motors, servos)
        pos, vel, acc, q, rates, on_ground, sf = state_of(model)
        assert on_ground
        assert max(abs(a - b) for a, b in zip(pos, start[0], strict=True)) < 1e-9, f"moved to {pos}"
        assert max(map(abs, vel)) < 1e-9 and max(map(abs, rates)) < 1e-9
        assert max(map(abs, acc)) < 1e-9
        assert max(abs(a - b) for a, b in zip(q, start[3], strict=True)) < 1e-9, "attitude changed"
        assert max(abs(sf[0]), abs(sf[1])) < 1e-6 and G_RANGE[0] <= -sf[2] <= G_RANGE[1], (
            f"an accelerometer at rest reads (0, 0, -g), not {sf}")

    # --- hover ----------------------------------------------------------------------------
    def test_hovers_at_its_hover_thrust(self, subject: ContractSubject) -> None:
        model = subject.make()
        h = model.hover_thrust
        if subject.stationary or h is None or model.vehicle_type != "multicopter":
            pytest.skip(f"{subject.name} does not hover (hover_thrust None or stationary)")
        model.reset((0.0, 0.0, -20.0))
        run(model, 3.0, (h,) * MOTOR_SLOTS)
        vz0 = model.velocity_ned[2]
        accel_z: list[float] = []
        run(model, 2.0, (h,) * MOTOR_SLOTS, check=lambda m, k: accel_z.append(m.accel_ned[2]))
        assert not model.on_ground
        vz1 = model.velocity_ned[2]
        worst = max(accel_z, key=abs)
        assert abs(worst) < 0.05 * G, f"at hover_thrust {h:.4f} the vertical acceleration is {worst:.3f} m/s²"
        assert abs(vz1) <= abs(vz0) + 0.05, f"at hover_thrust {h:.4f}: vz {vz0:.3f} -> {vz1:.3f} m/s"
        assert max(map(abs, model.rates_frd)) < 0.01, f"rotates at hover: {model.rates_frd}"
        assert abs(model.position_ned[2] + 20.0) < 3.0
        for factor, climbs in ((1.1, True), (0.9, False)):
            if factor * h > 1.0:
                continue
            m = subject.make()
            m.reset((0.0, 0.0, -20.0))
            run(m, 2.0, (factor * h,) * MOTOR_SLOTS)
            vz = m.velocity_ned[2]
            assert (vz < -0.1) if climbs else (vz > 0.1), f"at {factor:g} x hover_thrust vz = {vz:.3f} m/s"

    # --- robustness -----------------------------------------------------------------------
    @pytest.mark.parametrize("height_m", [0.0, 50.0])
    def test_state_stays_finite_for_any_command(self, subject: ContractSubject, height_m: float) -> None:
        model = subject.make()
        model.reset((0.0, 0.0, -height_m))
        rng = random.Random(7)

        def step(k: int) -> None:
            motors, servos = random_commands(rng, odd=True)
            model.step(motors, DT_S, servos)
            values = (*model.position_ned, *model.velocity_ned, *model.accel_ned, *model.q,
                      *model.rates_frd, *model.specific_force_frd())
            assert finite(values), f"non-finite state after step {k} with {motors} / {servos}"
            assert abs(math.fsum(c * c for c in model.q) - 1.0) < 1e-6

        for k in range(800):
            step(k)
        for value in ODD_VALUES:
            model.step((value,) * MOTOR_SLOTS, DT_S, (value,) * SERVO_SLOTS)
            assert finite((*model.position_ned, *model.velocity_ned, *model.q, *model.rates_frd))

    def test_dt_zero_is_a_no_op_and_bad_dt_raises(self, subject: ContractSubject) -> None:
        model = subject.make()
        before = (state_of(model), model.time_s)
        model.step((0.5,) * MOTOR_SLOTS, 0.0)
        assert (state_of(model), model.time_s) == before
        for bad in (-DT_S, NAN):
            with pytest.raises(ValueError):
                model.step((), bad)

    # --- free fall ------------------------------------------------------------------------
    def test_free_fall_gains_no_energy(self, subject: ContractSubject) -> None:
        model = subject.make()
        if model.vehicle_type != "multicopter" and not subject.stationary:
            pytest.skip(f"{subject.name} is a {model.vehicle_type}: the fall checks are for multicopters")
        model.reset((0.0, 0.0, -100.0))
        if subject.stationary:
            at_rest = state_of(model)
            run(model, 2.0, (NAN,) * MOTOR_SLOTS)
            assert state_of(model) == at_rest, "a stationary vehicle must not move"
            return
        assert not model.on_ground, "reset to 100 m must put the vehicle in the air"
        g = gravity_of(subject.make())
        e0 = -g * model.position_ned[2]
        energy = [e0]

        def check(m: VehicleModel, k: int) -> None:
            t = (k + 1) * DT_S
            vx, vy, vz = m.velocity_ned
            assert -1e-9 <= vz <= g * t * (1 + 1e-9) + 1e-9, f"t={t:.4f}: vz {vz} vs g*t {g * t}"
            e = 0.5 * (vx * vx + vy * vy + vz * vz) - g * m.position_ned[2]
            assert e <= energy[0] + 1e-9 * e0, f"t={t:.4f}: energy grew {energy[0]} -> {e}"
            energy[0] = e
            if k == 0:
                sf = m.specific_force_frd()
                assert math.sqrt(sum(c * c for c in sf)) < 0.1 * g, f"accelerometer in free fall reads {sf}"

        run(model, 0.5, (NAN,) * MOTOR_SLOTS, check=check)
        assert model.velocity_ned[2] > 0.5 * g * 0.5, "drag alone cannot halve the speed after 0.5 s"
        run(model, 1.5, (NAN,) * MOTOR_SLOTS, check=lambda m, k: check(m, k + 200))
        assert max(map(abs, model.position_ned[:2])) < 1e-6, "drifts sideways in still air"
        assert max(map(abs, model.rates_frd)) < 1e-6, "rotates in free fall"

        low = subject.make()
        low.reset((0.0, 0.0, -1.0))
        run(low, 2.0, (NAN,) * MOTOR_SLOTS)
        assert low.on_ground and low.position_ned[2] == 0.0 and low.velocity_ned[2] == 0.0
        run(low, 1.0, (NAN,) * MOTOR_SLOTS)
        assert low.position_ned[2] == 0.0, "sinks into the ground"

    # --- determinism and reset ------------------------------------------------------------
    def test_deterministic(self, subject: ContractSubject) -> None:
        finals = []
        for _ in range(2):
            model = subject.make()
            model.reset((0.0, 0.0, -30.0))
            rng = random.Random(3)
            for _ in range(800):
                motors, servos = random_commands(rng, odd=False)
                model.step(motors, DT_S, servos)
            finals.append((state_of(model), model.time_s))
        assert finals[0] == finals[1]

    def test_reset_gives_a_fresh_vehicle(self, subject: ContractSubject) -> None:
        used = subject.make()
        used.reset((0.0, 0.0, -30.0))
        rng = random.Random(5)
        for _ in range(400):
            motors, servos = random_commands(rng, odd=False)
            used.step(motors, DT_S, servos)
        fresh = subject.make()
        for m in (used, fresh):
            m.reset((1.0, 2.0, -10.0), 0.5)
        assert state_of(used) == state_of(fresh)
        x, y, z = used.position_ned
        grounded = subject.stationary or used.vehicle_type == "rover"
        assert (x, y) == (1.0, 2.0) and z == (0.0 if grounded else -10.0)
        if grounded:
            assert used.on_ground
        assert used.velocity_ned == (0.0, 0.0, 0.0) and used.rates_frd == (0.0, 0.0, 0.0)
        assert used.q == pytest.approx((math.cos(0.25), 0.0, 0.0, math.sin(0.25)), abs=1e-12)
        rng = random.Random(6)
        for _ in range(400):
            motors, servos = random_commands(rng, odd=False)
            used.step(motors, DT_S, servos)
            fresh.step(motors, DT_S, servos)
        assert state_of(used) == state_of(fresh)


    # --- rovers ----------------------------------------------------------------------------
    def _rover(self, subject: ContractSubject) -> VehicleModel:
        model = subject.make()
        if model.vehicle_type != "rover" or subject.stationary:
            pytest.skip(f"{subject.name} is not a rover")
        return model

    def test_rover_drives_forward_to_a_bounded_top_speed(self, subject: ContractSubject) -> None:
        model = self._rover(subject)
        model.reset((0.0, 0.0, 0.0), 0.5)
        full = ((1.0,) * MOTOR_SLOTS, (0.0,) * SERVO_SLOTS)
        speeds: list[float] = []

        def check(m: VehicleModel, k: int) -> None:
            assert m.on_ground and m.position_ned[2] == 0.0 and m.velocity_ned[2] == 0.0
            assert max(abs(a - b) for a, b in zip(m.q, (math.cos(0.25), 0.0, 0.0, math.sin(0.25)),
                                                    strict=True)) < 1e-9, f"turns or tilts: {m.q}"
            if k % 400 == 399:
                speeds.append(forward_speed(m, 0.5))

        run(model, 20.0, *full, check=check)
        assert speeds[0] > 0.1, f"full forward command: {speeds[0]:.3f} m/s after 1 s"
        assert all(b >= a - 1e-9 for a, b in pairwise(speeds)), f"speed not rising to its top: {speeds}"
        top = speeds[-1]
        assert top < ROVER_TOP_SPEED_BOUND_MPS, f"top speed {top:.2f} m/s"
        assert top - speeds[-5] < 0.01 * top, f"no top speed reached: {speeds[-5]:.3f} -> {top:.3f} m/s"
        vn, ve, _ = model.velocity_ned
        assert abs(-vn * math.sin(0.5) + ve * math.cos(0.5)) < 1e-6 * top, "drifts sideways"
        x, y, _ = model.position_ned
        assert x * math.cos(0.5) + y * math.sin(0.5) > 5.0 * top, "did not drive along its heading"
        sf = model.specific_force_frd()
        assert abs(sf[0]) < 0.01 and G_RANGE[0] <= -sf[2] <= G_RANGE[1], f"accelerometer at top speed {sf}"

    def test_rover_turn_right_commands_turn_right(self, subject: ContractSubject) -> None:
        model = self._rover(subject)
        commands = getattr(model, "turn_right_commands", None)
        assert commands is not None, (f"{subject.name}: a rover declares turn_right_commands = (motors, "
                                      f"servos), a forward right turn in its actuator layout")
        motors, servos = commands
        model.reset((0.0, 0.0, 0.0), 0.0)
        yaws = [0.0]
        run(model, 3.0, motors, servos, check=lambda m, k: yaws.append(yaw_of(m.q)))
        turns = [math.remainder(b - a, math.tau) for a, b in pairwise(yaws)]
        assert model.rates_frd[2] > 0.05, f"yaw rate {model.rates_frd[2]:.3f} rad/s: does not turn right"
        assert min(turns) >= -1e-9 and sum(turns) > 0.1, f"turned {sum(turns):.3f} rad, not right"
        assert forward_speed(model, yaw_of(model.q)) > 0.05, "a right turn drives forward"
        assert model.on_ground and model.position_ned[2] == 0.0


def yaw_of(q: Sequence[float]) -> float:
    """Heading (rad) of a body FRD → NED quaternion."""
    w, x, y, z = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def forward_speed(model: VehicleModel, yaw: float) -> float:
    """m/s along the horizontal direction ``yaw``."""
    vn, ve, _ = model.velocity_ned
    return vn * math.cos(yaw) + ve * math.sin(yaw)


class TestRegisteredVehicles(VehicleModelContract):
    """The contract on every vehicle registered under ``fcu_emu.vehicles`` (built-in and
    installed plugins): ``pytest --pyargs hil.vehicles.contract``."""

    @pytest.fixture(params=vehicle_names())
    def subject(self, request) -> ContractSubject:
        entry = find_vehicle(request.param)
        return ContractSubject(entry.name, lambda: entry.create(vehicle_parameters(entry)), entry.stationary)
