"""PX4's mixer-module output logic (``src/lib/mixer_module``) as a pure class.

One :class:`OutputMixer` per output group (parameter prefix ``PWM_MAIN``, ``UAVCAN_EC``,
``UAVCAN_SV``): it turns normalised actuator_motors / actuator_servos into per-channel output
values in the group's units (PWM µs, DroneCAN raw command, DroneCAN servo units), following
PX4's order: function gating by arm state → motor thrust curve and non-reversible remap →
lockdown/kill (disarmed values) → termination (failsafe values) → output limit state machine
(INIT 50 ms, OFF, RAMP 500 ms, ON) → linear [-1, 1] → [MIN, MAX] with REV.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from fcu.output.params import NUM_CHANNELS

FUNC_DISABLED = 0
FUNC_CONSTANT_MIN = 1
FUNC_CONSTANT_MAX = 2
FUNC_MOTOR1 = 101
FUNC_MOTOR_MAX = 112
FUNC_SERVO1 = 201
FUNC_SERVO_MAX = 215
FUNC_ACTUATOR_SET1 = 301
FUNC_ACTUATOR_SET_MAX = 306
FUNC_PARACHUTE = 401

UAVCAN_ESC_DISARMED = 65535.0
"""PX4's UavcanEscController::DISARMED_OUTPUT_VALUE: the sentinel the ESC driver sends as 0."""

RAMP_TIME_US = 500_000
INIT_TIME_US = 50_000
_EPS = 1.1920929e-07  # FLT_EPSILON
_NAN = float("nan")

# Output limit states (PX4 OutputLimitState).
INIT, OFF, RAMP, ON = 0, 1, 2, 3


@dataclass(frozen=True, slots=True)
class GroupSpec:
    """Static description of an output group.

    Attributes:
        prefix: parameter prefix (``PWM_MAIN``).
        has_dis: the group has ``<prefix>_DISn`` parameters; otherwise ``disarmed`` is used.
        disarmed: disarmed value when there is no DIS parameter.
        ramp_up: the driver enables the 500 ms arming ramp (PWMOut yes; DroneCAN no).
        unit: unit of the values ("us" or "").
    """

    prefix: str
    has_dis: bool = True
    disarmed: float = 0.0
    ramp_up: bool = True
    unit: str = "us"


GROUPS: dict[str, GroupSpec] = {
    "PWM_MAIN": GroupSpec("PWM_MAIN", True, 0.0, True, "us"),
    "UAVCAN_EC": GroupSpec("UAVCAN_EC", False, UAVCAN_ESC_DISARMED, False, ""),
    "UAVCAN_SV": GroupSpec("UAVCAN_SV", True, 0.0, False, ""),
}


@dataclass(frozen=True, slots=True)
class ChannelConfig:
    """Per-channel values of one group, in the group's units (from the parameters).

    Attributes:
        functions: output function per channel (0 disabled, 101.. Motor, 201.. Servo).
        disarmed / minimum / maximum: per channel; minimum <= maximum (swapped if set reversed).
        failsafe_param: ``<prefix>_FAILn``; -1 selects the function's default.
        reverse_mask: ``<prefix>_REV`` bit i reverses channel i's [min, max] interval.
    """

    prefix: str
    functions: tuple[int, ...]
    disarmed: tuple[float, ...]
    minimum: tuple[float, ...]
    maximum: tuple[float, ...]
    failsafe_param: tuple[float, ...]
    reverse_mask: int = 0
    ramp_up: bool = True

    @property
    def num_channels(self) -> int:
        return len(self.functions)

    def enabled(self, i: int) -> bool:
        return self.functions[i] != FUNC_DISABLED

    def highest_enabled(self) -> int:
        """Index of the highest channel with a function, -1 if none."""
        for i in range(len(self.functions) - 1, -1, -1):
            if self.functions[i] != FUNC_DISABLED:
                return i
        return -1

    def motor_count(self) -> int:
        return sum(1 for f in self.functions if FUNC_MOTOR1 <= f <= FUNC_MOTOR_MAX)

    @classmethod
    def from_params(cls, params, prefix: str, num_channels: int = NUM_CHANNELS) -> ChannelConfig:
        """Read ``<prefix>_FUNCn/DISn/MINn/MAXn/FAILn`` and ``<prefix>_REV`` from ``params``."""
        spec = GROUPS[prefix]
        funcs, dis, mins, maxs, fails = [], [], [], [], []
        for n in range(1, num_channels + 1):
            funcs.append(int(params[f"{prefix}_FUNC{n}"]))
            dis.append(float(params[f"{prefix}_DIS{n}"]) if spec.has_dis else spec.disarmed)
            lo, hi = float(params[f"{prefix}_MIN{n}"]), float(params[f"{prefix}_MAX{n}"])
            if lo > hi:
                lo, hi = hi, lo
            mins.append(lo)
            maxs.append(hi)
            fails.append(float(params[f"{prefix}_FAIL{n}"]))
        return cls(prefix, tuple(funcs), tuple(dis), tuple(mins), tuple(maxs), tuple(fails),
                   int(params[f"{prefix}_REV"]), spec.ramp_up)


def thrust_curve(control: float, factor: float) -> float:
    """Invert PX4's thrust model rel_thrust = f·x² + (1−f)·x for x (FunctionMotors), sign-mirrored."""
    if factor <= 0.0 or control == 0.0 or control != control:
        return control
    a, b = factor, 1.0 - factor
    c = abs(control)
    x = (-b + math.sqrt(b * b + 4.0 * a * c)) / (2.0 * a)
    return x if control > 0.0 else -x


@dataclass(slots=True)
class ArmState:
    """What the mixer needs from actuator_armed."""

    armed: bool = False
    prearmed: bool = False
    lockdown: bool = False
    kill: bool = False
    termination: bool = False


class ActuatorTestState:
    """PX4's ActuatorTest (``actuator_test.cpp``): overrides channels whose function is under
    test while disarmed; leaves test mode on RELEASE of every tested channel or on timeout."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.in_test_mode = False
        self._next_timeout_us = 0
        self._values: list[float] = [_NAN] * 16
        self._overridden: list[bool] = [False] * 16

    def update(self, now_us: int, tests: Sequence, functions: Sequence[int], reversible_flags: int,
               thr_mdl_fac: float) -> None:
        for t in tests:
            if t.timestamp_us == 0 or now_us - t.timestamp_us > 100_000:
                continue
            for i, f in enumerate(functions):
                if f != t.function:
                    continue
                do = t.action == 1
                if do and not self.in_test_mode:
                    self.reset()
                    self.in_test_mode = True
                self._overridden[i] = do
                if do:
                    if t.timeout_ms > 0:
                        self._next_timeout_us = now_us + t.timeout_ms * 1000
                    v = float(t.value)
                    if FUNC_MOTOR1 <= f <= FUNC_MOTOR_MAX:
                        v = thrust_curve(v, thr_mdl_fac)
                        if not (reversible_flags >> (f - FUNC_MOTOR1)) & 1:
                            v = _NAN if v < -_EPS else 2.0 * v - 1.0
                    self._values[i] = v
                else:
                    self._values[i] = _NAN
        if self.in_test_mode and not any(self._overridden):
            self.in_test_mode = False
        if self.in_test_mode and self._next_timeout_us and now_us > self._next_timeout_us:
            self.in_test_mode = False

    def override(self, outputs: list[float]) -> None:
        if self.in_test_mode:
            for i in range(len(outputs)):
                outputs[i] = self._values[i]


class OutputMixer:
    """Mixer-module output logic for one group.

    ``update`` returns per-channel output values (group units) and ``stop_motors``; it keeps the
    output-limit state machine, so call it once per output cycle with increasing ``now_us``.
    Function assignments change only while disarmed (as PX4 re-creates functions only then).
    """

    def __init__(self, config: ChannelConfig, thr_mdl_fac: float = 0.0) -> None:
        self.config = config
        self._pending: ChannelConfig | None = None
        self.thr_mdl_fac = thr_mdl_fac
        self.state = INIT
        self._time_armed_us: int | None = None
        self.stop_motors = True
        n = config.num_channels
        self.values: tuple[float, ...] = tuple(config.disarmed[:n])
        self._failsafe = self._resolve_failsafe(config)
        self._active = config.highest_enabled() >= 0
        self.test = ActuatorTestState()

    def set_config(self, config: ChannelConfig, armed: bool) -> None:
        """New parameter values; function changes wait until disarmed, limits apply now."""
        if armed and config.functions != self.config.functions:
            self._pending = config
            config = ChannelConfig(config.prefix, self.config.functions, config.disarmed, config.minimum,
                                   config.maximum, config.failsafe_param, config.reverse_mask, config.ramp_up)
        else:
            self._pending = None
        self.config = config
        self._failsafe = self._resolve_failsafe(config)
        self._active = config.highest_enabled() >= 0

    def _single(self, i: int, value: float, cfg: ChannelConfig | None = None) -> float:
        """PX4 output_limit_calc_single: NaN → disarmed; REV; [-1, 1] → [MIN, MAX], clamped."""
        cfg = cfg or self.config
        if value != value or value in (math.inf, -math.inf):
            return cfg.disarmed[i]
        if cfg.reverse_mask & (1 << i):
            value = -value
        lo, hi = cfg.minimum[i], cfg.maximum[i]
        out = value * (hi - lo) / 2.0 + (hi + lo) / 2.0
        return lo if out < lo else hi if out > hi else out

    def _resolve_failsafe(self, cfg: ChannelConfig) -> tuple[float, ...]:
        out = []
        for i, f in enumerate(cfg.functions):
            p = cfg.failsafe_param[i]
            if p >= 0:
                out.append(p)
            elif f == FUNC_CONSTANT_MIN:
                out.append(self._single(i, -1.0, cfg))
            elif f in (FUNC_CONSTANT_MAX, FUNC_PARACHUTE):
                out.append(self._single(i, 1.0, cfg))
            elif FUNC_SERVO1 <= f <= FUNC_SERVO_MAX:
                out.append(self._single(i, 0.0, cfg))
            else:
                out.append(cfg.disarmed[i])
        return tuple(out)

    def function_values(self, motors: Sequence[float] | None, reversible_flags: int,
                        servos: Sequence[float] | None, arm: ArmState,
                        actuator_set: Sequence[float] = ()) -> list[float]:
        """Normalised value per channel in [-1, 1] before limits (NaN = disarmed/stopped).

        ``actuator_set``: the six "Offboard Actuator Set" values (functions 301..306) from the
        last MAV_CMD_DO_SET_ACTUATOR with index 0 (NaN = not set)."""
        cfg = self.config
        out: list[float] = []
        armed, prearmed = arm.armed, arm.prearmed
        fac = self.thr_mdl_fac
        for f in cfg.functions:
            if f == FUNC_DISABLED:
                out.append(_NAN)
            elif FUNC_MOTOR1 <= f <= FUNC_MOTOR_MAX:
                k = f - FUNC_MOTOR1
                if not armed or motors is None or k >= len(motors):
                    out.append(_NAN)
                    continue
                c = thrust_curve(motors[k], fac)
                if not reversible_flags & (1 << k):
                    c = _NAN if c < -_EPS else 2.0 * c - 1.0
                out.append(c)
            elif not (armed or prearmed):
                out.append(_NAN)
            elif FUNC_SERVO1 <= f <= FUNC_SERVO_MAX:
                k = f - FUNC_SERVO1
                out.append(servos[k] if servos is not None and k < len(servos) else _NAN)
            elif f == FUNC_CONSTANT_MIN:
                out.append(-1.0)
            elif f == FUNC_CONSTANT_MAX:
                out.append(1.0)
            elif FUNC_ACTUATOR_SET1 <= f <= FUNC_ACTUATOR_SET_MAX:
                k = f - FUNC_ACTUATOR_SET1
                out.append(actuator_set[k] if k < len(actuator_set) else _NAN)
            else:
                out.append(_NAN)  # RC passthrough, gimbal: no source here
        return out

    def update(self, now_us: int, motors: Sequence[float] | None, reversible_flags: int,
               servos: Sequence[float] | None, arm: ArmState, tests: Sequence = (),
               actuator_set: Sequence[float] = ()) -> tuple[float, ...]:
        """One output cycle; returns the channel values (also kept in ``values``).

        ``tests``: actuator_test messages received since the last cycle; ``actuator_set``: see
        :meth:`function_values`."""
        if self._pending is not None and not arm.armed:
            self.set_config(self._pending, False)
        cfg = self.config
        throttle_armed = arm.armed and not arm.lockdown
        self.stop_motors = not throttle_armed
        if not self._active:  # every channel disabled: PX4 does not run the output update
            self.values = cfg.disarmed
            return self.values
        test = self.test
        if tests or test.in_test_mode:
            test.update(now_us, tests, cfg.functions, reversible_flags, self.thr_mdl_fac)
        outputs = self.function_values(motors, reversible_flags, servos, arm, actuator_set)
        if not arm.armed and not arm.kill:
            test.override(outputs)
        testing = test.in_test_mode
        self.stop_motors = not throttle_armed and not testing
        if arm.lockdown or arm.kill:
            values = cfg.disarmed
            self.stop_motors = True
        elif arm.termination:
            values = self._failsafe
        else:
            values = self._limit(now_us, throttle_armed or testing, arm.prearmed, outputs)
        self.values = tuple(values)
        return self.values

    def _limit(self, now_us: int, armed: bool, prearmed: bool, outputs: list[float]) -> list[float] | tuple:
        st = self.state
        if st == INIT:
            if armed:
                if self._time_armed_us is None:
                    self._time_armed_us = now_us
                if now_us - self._time_armed_us >= INIT_TIME_US:
                    self.state = OFF
        elif st == OFF:
            if armed:
                self.state = RAMP if self.config.ramp_up else ON
                self._time_armed_us = now_us
        elif st == RAMP:
            if not armed:
                self.state = OFF
            elif now_us - (self._time_armed_us or 0) >= RAMP_TIME_US:
                self.state = ON
        elif not armed:
            self.state = OFF
        local = ON if prearmed else self.state
        cfg = self.config
        if local in (OFF, INIT):
            return cfg.disarmed
        if local == ON:
            single = self._single
            return [single(i, v) for i, v in enumerate(outputs)]
        progress = min(10000, (now_us - (self._time_armed_us or 0)) * 10000 // RAMP_TIME_US)
        res = []
        for i, v in enumerate(outputs):
            if v != v or v in (math.inf, -math.inf):
                res.append(cfg.disarmed[i])
                continue
            lo, hi, dis = cfg.minimum[i], cfg.maximum[i], cfg.disarmed[i]
            if dis > 0:
                d = min(dis, lo)
                ramp_min = d + (lo - d) * progress / 10000
            else:
                ramp_min = lo
            if cfg.reverse_mask & (1 << i):
                v = -v
            out = v * (hi - ramp_min) / 2.0 + (hi + ramp_min) / 2.0
            res.append(ramp_min if out < ramp_min else hi if out > hi else out)
        return res


def default_config(prefix: str, num_channels: int = NUM_CHANNELS) -> ChannelConfig:
    """The group's configuration with every parameter at its PX4 default (all functions disabled)."""
    from fcu.output.params import PARAMS

    return ChannelConfig.from_params({d.name: d.default for d in PARAMS}, prefix, num_channels)
