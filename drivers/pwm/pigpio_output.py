"""``pigpio://host[:port]?gpios=18,19``: :class:`~drivers.pwm.pigpio_core.PigpioPwm` on a real
``pigpio.pi`` connection. Importing this module needs the optional ``pigpio`` package, so the
registry reports MissingDependency when it is absent.

URL options: ``gpios=18,19``, ``rate=`` (default PWM_MAIN_TIM0), ``arm=1``, ``watchdog_ms=``.
"""

from __future__ import annotations

import pigpio  # optional dependency: ImportError here → MissingDependency in the registry

from drivers.output.base import parse_bool_option, parse_channels, watchdog_option
from drivers.pwm.common import positive_rate, pwm_rate_hz
from drivers.pwm.pigpio_core import PigpioPwm
from drivers.url import DriverError, DriverURL


class PigpioOutput(PigpioPwm):
    @classmethod
    def from_url(cls, url: DriverURL, params=None, pi=None, **_inject) -> PigpioOutput:
        opts = url.take({"gpios": parse_channels, "rate": positive_rate, "arm": parse_bool_option,
                         "watchdog_ms": watchdog_option})
        own = pi is None
        if pi is None:
            host, _, port = (url.host or "localhost").partition(":")
            pi = pigpio.pi(host, int(port or 8888))
            if not pi.connected:
                raise DriverError(f"{url.raw}: cannot connect to pigpiod at {host}:{port or 8888}")
        drv = cls(pi, opts.get("gpios", (18, 19)), rate_hz=pwm_rate_hz(url, opts, params),
                  allow_arm=bool(opts.get("arm", False)), watchdog_s=float(opts.get("watchdog_ms", 0.05)),
                  own_pi=own, name=url.raw)
        drv.start()
        return drv
