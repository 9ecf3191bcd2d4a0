"""PWM through the pigpio daemon (Raspberry Pi ≤ 4 only; pigpio refuses to run on a Pi 5).

pigpio's software PWM frequencies are fixed by the sample rate (5 µs default: … 500, 400, 320,
250, 200, 160, 100, 80, 50 … Hz); the range is set to the period in µs (25..40000) so the duty
cycle is the pulse width in µs (5 µs real resolution at 400 Hz). The ``pi`` object is injected
(a ``pigpio.pi`` or a test fake with the same method names).
"""

from __future__ import annotations

from collections.abc import Sequence

from drivers.output.base import OutputCommand, OutputDriver


class PigpioPwm(OutputDriver):
    """PWM_MAIN group on pigpio GPIOs: output i → ``gpios[i]``."""

    scheme = "pigpio"
    real = True

    def __init__(self, pi, gpios: Sequence[int] = (18, 19), *, rate_hz: float = 400.0,
                 allow_arm: bool = False, watchdog_s: float = 0.05, own_pi: bool = False,
                 name: str = "pigpio") -> None:
        super().__init__(name=name, allow_arm=allow_arm, watchdog_s=watchdog_s)
        if len(gpios) > 8:
            raise ValueError("at most 8 GPIOs (PWM_MAIN_FUNC1..8)")
        self.pi = pi
        self.gpios = tuple(gpios)
        self.requested_rate_hz = rate_hz
        self.rate_hz = rate_hz
        self.own_pi = own_pi
        self._us: list[int | None] = [None] * len(self.gpios)

    def _open(self) -> None:
        for g in self.gpios:
            self.pi.set_PWM_frequency(g, round(self.requested_rate_hz))
            self.rate_hz = float(self.pi.get_PWM_frequency(g))
            rng = round(1e6 / self.rate_hz)
            if not 25 <= rng <= 40000:
                raise ValueError(f"pigpio range {rng} for {self.rate_hz} Hz outside 25..40000")
            self.pi.set_PWM_range(g, rng)
        self._range = round(1e6 / self.rate_hz)

    def _write(self, values, cmd: OutputCommand) -> None:
        v = values["PWM_MAIN"]
        for i, g in enumerate(self.gpios):
            us = round(v[i])
            us = 0 if us < 0 else self._range if us > self._range else us
            if us != self._us[i]:
                self.pi.set_PWM_dutycycle(g, us)
                self._us[i] = us

    def _close(self) -> None:
        if self.own_pi:
            self.pi.stop()
