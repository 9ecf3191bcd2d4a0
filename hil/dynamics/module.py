"""The simulator module: steps a vehicle model with the autopilot's actuator commands."""

from __future__ import annotations

from fcu.bus import Bus
from fcu.msg.topics import actuator_armed, actuator_motors, actuator_servos
from fcu.params import Parameters
from hil.dynamics.base import VehicleModel
from hil.dynamics.multicopter import multicopter_from_params

MAX_CATCH_UP_US = 1_000_000
"""Longest gap (µs) simulated after a stall; a longer one is cut to this."""
JITTER_FRACTION = 0.25
"""A gap up to ``max_step_us`` × (1 + this) is one step: a real-time tick a little later than
the one before (its wake-up jitter) is not split in two (that doubled the model's cost on about
half of the 400 Hz ticks); a lockstep tick is exactly one period anyway."""


class DynamicsModule:
    """Runs the vehicle model in the scheduler (PX4's ``simulator`` / SIH role).

    Each update reads the latest ``actuator_motors`` and ``actuator_servos`` (their ``control``
    tuples go to ``model.step`` as they are; no message yet = empty = stopped / centred) and
    integrates the model over the time since the previous update: in one step up to
    ``max_step_us`` plus :data:`JITTER_FRACTION` of it, else in equal sub-steps of at most
    ``max_step_us``. Like PX4's simulator outputs, motors and servos are disarmed (empty)
    whenever the latest ``actuator_armed`` says not armed, kill or termination (lockdown is
    ignored, as pwm_out_sim does in HIL); without any actuator_armed message the commands are
    used as they are. It publishes nothing: ground truth and sensors read the model.

    Args:
        bus: the topic bus.
        params: parameter store; when its generation changes and the model has
            ``apply_params(params)``, that is called (a ValueError is kept in ``config_error``
            and the model keeps its old constants).
        model: the vehicle; default ``multicopter_from_params(params)``.
        max_step_us: longest integration step, µs.
    """

    name = "simulator"
    rate_hz = 400.0

    def __init__(self, bus: Bus, params: Parameters, model: VehicleModel | None = None,
                 max_step_us: int = 2500) -> None:
        if max_step_us <= 0:
            raise ValueError("max_step_us must be > 0")
        self.params = params
        self.model: VehicleModel = model if model is not None else multicopter_from_params(params)
        self.max_step_us = max_step_us
        self._one_step_us = int(max_step_us * (1.0 + JITTER_FRACTION))
        self._motors = bus.channel(actuator_motors)
        self._servos = bus.channel(actuator_servos)
        self._armed = bus.channel(actuator_armed)
        self._last_us: int | None = None
        self._param_gen = params.generation
        self.config_error: str | None = None
        """Why the last parameter change could not be applied (the old constants stay)."""
        self.motor_stop_mask = 0
        """Motors (bit i = motor i + 1) that produce nothing: MAV_CMD_INJECT_FAILURE motor off."""

    def update(self, now_us: int) -> None:
        if self.params.generation != self._param_gen:
            self._param_gen = self.params.generation
            apply = getattr(self.model, "apply_params", None)
            if apply is not None:
                try:
                    apply(self.params)
                    self.config_error = None
                except ValueError as e:
                    self.config_error = str(e)
        last = self._last_us
        self._last_us = now_us
        if last is None or now_us <= last:
            return
        dt_us = now_us - last
        if dt_us > MAX_CATCH_UP_US:
            dt_us = MAX_CATCH_UP_US
        arm = self._armed.latest
        if arm is not None and (not arm.armed or arm.kill or arm.termination):
            motors = servos = ()
        else:
            msg = self._motors.latest
            motors = msg.control if msg is not None else ()
            if self.motor_stop_mask and motors:
                mask = self.motor_stop_mask
                motors = tuple(0.0 if mask >> i & 1 else m for i, m in enumerate(motors))
            msg = self._servos.latest
            servos = msg.control if msg is not None else ()
        step = self.model.step
        if dt_us <= self._one_step_us:
            step(motors, dt_us * 1e-6, servos)
            return
        n = -(-dt_us // self.max_step_us)
        dt_s = dt_us * 1e-6 / n
        for _ in range(n):
            step(motors, dt_s, servos)
