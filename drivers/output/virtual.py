"""``virtual://name``: an output that records what it was sent (the twin of every real output)."""

from __future__ import annotations

from collections import deque

from drivers.output.base import OutputCommand, OutputDriver, parse_bool_option, watchdog_option
from drivers.url import BadDriverOption, DriverURL


class VirtualOutput(OutputDriver):
    """Records every wire write: ``history`` holds ``(timestamp_us, values_by_group, stop_motors,
    watchdog)`` tuples (newest last, bounded), ``last_values`` the latest per group.

    URL: ``virtual://NAME?group=PWM_MAIN&arm=1&watchdog_ms=50&history=1000``

    - ``group``: comma-separated output groups (PWM_MAIN, UAVCAN_EC, UAVCAN_SV); default PWM_MAIN.
    - ``arm``: allow non-disarmed values (default 1; set 0 to test the arming refusal).
    - ``watchdog_ms``: 1..50, or ``watchdog=0`` to run without the watchdog thread.
    """

    scheme = "virtual"
    real = False

    def __init__(self, *, name: str = "virtual", groups=None, allow_arm: bool = True,
                 watchdog_s: float | None = 0.05, history: int = 1000) -> None:
        super().__init__(name=name, groups=groups, allow_arm=allow_arm, watchdog_s=watchdog_s)
        self.history: deque[tuple[int, dict[str, tuple[float, ...]], bool, bool]] = deque(maxlen=history)
        self.opened = False
        self.released = False

    @classmethod
    def from_url(cls, url: DriverURL, params=None, **_inject) -> VirtualOutput:
        opts = url.take({"group": str, "arm": parse_bool_option, "watchdog_ms": watchdog_option,
                         "watchdog": parse_bool_option, "history": int})
        groups = tuple(g.strip().upper() for g in str(opts.get("group", "PWM_MAIN")).split(","))
        for g in groups:
            if g not in ("PWM_MAIN", "UAVCAN_EC", "UAVCAN_SV"):
                raise BadDriverOption(f"{url.raw}: unknown group {g!r}; use PWM_MAIN, UAVCAN_EC, UAVCAN_SV")
        wd = opts.get("watchdog_ms", 0.05) if opts.get("watchdog", True) else None
        drv = cls(name=url.raw or url.host, groups=groups, allow_arm=bool(opts.get("arm", True)),
                  watchdog_s=wd, history=int(opts.get("history", 1000)))
        drv.start()
        return drv

    def _open(self) -> None:
        self.opened = True

    def _write(self, values, cmd: OutputCommand) -> None:
        self.history.append((cmd.timestamp_us, values, cmd.stop_motors, self.stalled))

    def _close(self) -> None:
        self.released = True
