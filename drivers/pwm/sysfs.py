"""``pwm+sysfs://pwmchipN?channels=0,1``: Linux PWM through ``/sys/class/pwm``.

Kernel ABI (Documentation/ABI/testing/sysfs-class-pwm): write the channel number to
``pwmchipN/export`` (``pwmchipN/pwmX/`` appears asynchronously), then ``period`` and
``duty_cycle`` in **ns** and ``enable`` 0/1. The kernel rejects a state with duty > period, so the
write order is: lower ``duty_cycle`` first if it exceeds the new period, then ``period``, then
``duty_cycle``, then ``enable``. Output channel i of the PWM_MAIN group drives ``channels[i]``.

URL options: ``channels=0,1`` (default 0,1), ``rate=`` Hz (default PWM_MAIN_TIM0 = 400),
``root=`` (default /sys/class/pwm; tests point it at a temp dir shaped like it), ``arm=1``,
``watchdog_ms=``, ``export_timeout=`` s (default 10; the export appears asynchronously).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence

from drivers.output.base import (
    OutputCommand,
    OutputDriver,
    parse_bool_option,
    parse_channels,
    watchdog_option,
)
from drivers.pwm.common import positive_rate, pwm_rate_hz
from drivers.url import BadDriverOption, DriverError, DriverURL


def write_sysfs(path: str, text: str) -> None:
    """Write an attribute as ``echo`` does (open with truncation, one write)."""
    fd = os.open(path, os.O_WRONLY | os.O_TRUNC)
    try:
        os.write(fd, text.encode())
    finally:
        os.close(fd)


def read_sysfs(path: str) -> str:
    with open(path) as f:
        return f.read().strip()


class SysfsPwmOutput(OutputDriver):
    """PWM_MAIN group on sysfs PWM channels.

    Args:
        chip: ``pwmchipN`` directory name.
        channels: hardware channel per output channel (output 1 → channels[0]).
        root: the ``/sys/class/pwm`` directory.
        rate_hz: PWM frequency; period = round(1e9 / rate) ns.
        writer: ``writer(path, text)``; tests inject one that enforces the kernel's duty ≤ period.
    """

    scheme = "pwm+sysfs"
    real = True

    def __init__(self, chip: str = "pwmchip0", channels: Sequence[int] = (0, 1), *,
                 root: str = "/sys/class/pwm", rate_hz: float = 400.0, allow_arm: bool = False,
                 watchdog_s: float = 0.05,
                 export_timeout_s: float = 10.0, writer: Callable[[str, str], None] = write_sysfs,
                 name: str = "") -> None:
        super().__init__(name=name or f"pwm+sysfs://{chip}", allow_arm=allow_arm, watchdog_s=watchdog_s)
        if len(channels) > 8:
            raise ValueError("at most 8 channels (PWM_MAIN_FUNC1..8)")
        self.chip_dir = os.path.join(root, chip)
        self.channels = tuple(channels)
        self.period_ns = round(1e9 / rate_hz)
        self.export_timeout_s = export_timeout_s
        self._writer = writer
        self._duty_ns: list[int | None] = [None] * len(self.channels)

    @classmethod
    def from_url(cls, url: DriverURL, params=None, writer=None, **_inject) -> SysfsPwmOutput:
        opts = url.take({"channels": parse_channels, "rate": positive_rate, "root": str,
                         "arm": parse_bool_option, "watchdog_ms": watchdog_option,
                         "export_timeout": float})
        chip = url.host or url.path.strip("/")
        if not chip.startswith("pwmchip") or not chip[7:].isdigit():
            raise BadDriverOption(f"{url.raw}: expected pwm+sysfs://pwmchipN")
        drv = cls(chip, opts.get("channels", (0, 1)), root=str(opts.get("root", "/sys/class/pwm")),
                  rate_hz=pwm_rate_hz(url, opts, params), allow_arm=bool(opts.get("arm", False)),
                  watchdog_s=float(opts.get("watchdog_ms", 0.05)),
                  export_timeout_s=float(opts.get("export_timeout", 10.0)), writer=writer or write_sysfs,
                  name=url.raw)
        try:
            drv.start()
        except OSError as exc:
            raise DriverError(f"{url.raw}: {exc}") from exc
        return drv

    def _attr(self, ch: int, name: str) -> str:
        return os.path.join(self.chip_dir, f"pwm{ch}", name)

    def _open(self) -> None:
        if not os.path.isdir(self.chip_dir):
            raise DriverError(f"{self.name}: {self.chip_dir} not found "
                              "(PWM overlay loaded? e.g. dtoverlay=pwm-2chan)")
        for ch in self.channels:
            if not os.path.isdir(os.path.join(self.chip_dir, f"pwm{ch}")):
                self._writer(os.path.join(self.chip_dir, "export"), str(ch))
            deadline = time.monotonic() + self.export_timeout_s
            while not all(os.access(self._attr(ch, a), os.W_OK) for a in ("period", "duty_cycle", "enable")):
                if time.monotonic() >= deadline:
                    raise TimeoutError(f"{self.name}: pwm{ch} did not appear after export")
                time.sleep(0.01)
            try:
                duty = int(read_sysfs(self._attr(ch, "duty_cycle")) or 0)
            except (OSError, ValueError):
                duty = 0
            if duty > self.period_ns:
                self._writer(self._attr(ch, "duty_cycle"), "0")
            self._writer(self._attr(ch, "period"), str(self.period_ns))
        for i, v in enumerate(self.disarmed_values("PWM_MAIN")[:len(self.channels)]):
            self._set_duty(i, v)
        for ch in self.channels:
            self._writer(self._attr(ch, "enable"), "1")

    def _set_duty(self, i: int, us: float) -> None:
        ns = round(us * 1000.0)
        if ns > self.period_ns:
            ns = self.period_ns
            self.stats.clamped += 1
        if ns != self._duty_ns[i]:
            self._writer(self._attr(self.channels[i], "duty_cycle"), str(ns))
            self._duty_ns[i] = ns

    def _write(self, values, cmd: OutputCommand) -> None:
        v = values["PWM_MAIN"]
        for i in range(len(self.channels)):
            self._set_duty(i, v[i])

    def _guardian_plan(self) -> list[dict]:
        """Each channel's duty_cycle at its disarmed pulse: the kernel keeps pulsing whatever was
        written last, so a controller killed with SIGKILL would leave motors spinning."""
        dis = self.disarmed_values("PWM_MAIN")
        return [{"write": self._attr(ch, "duty_cycle"), "text": str(min(round(dis[i] * 1e3), self.period_ns))}
                for i, ch in enumerate(self.channels)]

    def _close(self) -> None:
        """Outputs stay enabled at their disarmed duty (ESCs see a valid disarmed pulse), exported."""
