"""Shared option parsing of the PWM drivers."""

from __future__ import annotations

from drivers.url import BadDriverOption, DriverURL


def pwm_rate_hz(url: DriverURL, opts: dict, params) -> float:
    """PWM frequency: URL ``rate=`` else PWM_MAIN_TIM0 (PX4 default 400 Hz); OneShot/DShot
    (PWM_MAIN_TIM0 <= 0) cannot be produced by these drivers."""
    rate = opts.get("rate")
    if rate is None:
        rate = float(params["PWM_MAIN_TIM0"]) if params is not None else 400.0
    if rate <= 0:
        raise BadDriverOption(f"{url.raw}: PWM_MAIN_TIM0={rate:g} selects OneShot/DShot, which this driver "
                              "cannot produce; set a PWM rate (50..400 Hz) or rate=")
    return float(rate)


def positive_rate(text: str) -> float:
    v = float(text)
    if not 0 < v <= 2000:
        raise ValueError("must be in (0, 2000] Hz")
    return v
