"""``pca9685+i2c://BUS/ADDRESS``: 16-channel 12-bit PWM on a PCA9685 over smbus2.

Registers (as in PX4's pca9685 driver): MODE1 0x00 (RESTART 0x80, AI 0x20, SLEEP 0x10), MODE2 0x01
(OUTDRV 0x04), LED0_ON_L 0x06 + 4·n, PRE_SCALE 0xFE. Frequency: prescale = round(osc /
(4096·f)) − 1, legal 3..255 (≈1526..24 Hz at 25 MHz), written only while asleep; 500 µs after wake,
then RESTART. Pulse: off count = round(µs · f_actual · 4096 / 1e6); 0 µs = full off.
At 400 Hz: prescale 14, f = 406.9 Hz, 0.6 µs per count.

URL options: ``channels=0,1,2,3`` (default 0..7; output i → PCA channel channels[i]), ``rate=``
(default PWM_MAIN_TIM0 = 400), ``osc=`` oscillator Hz (default 25e6; trims chip error),
``arm=1``, ``watchdog_ms=``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

from drivers.output.base import (
    OutputCommand,
    OutputDriver,
    parse_bool_option,
    parse_channels,
    watchdog_option,
)
from drivers.pwm.common import positive_rate, pwm_rate_hz
from drivers.url import BadDriverOption, DriverError, DriverURL, MissingDependency

MODE1, MODE2, LED0_ON_L, PRE_SCALE = 0x00, 0x01, 0x06, 0xFE
MODE1_RESTART, MODE1_AI, MODE1_SLEEP = 0x80, 0x20, 0x10
MODE2_OUTDRV = 0x04
FULL_OFF_H = 0x10


def prescale_for(rate_hz: float, osc_hz: float = 25e6) -> int:
    """PRE_SCALE value for ``rate_hz``; ValueError outside the chip's 3..255."""
    p = round(osc_hz / (4096.0 * rate_hz)) - 1
    if not 3 <= p <= 255:
        raise ValueError(f"{rate_hz:g} Hz needs prescale {p}, outside the PCA9685's 3..255 "
                         f"({osc_hz / (4096 * 256):.0f}..{osc_hz / (4096 * 4):.0f} Hz)")
    return p


class Pca9685Output(OutputDriver):
    """PWM_MAIN group on a PCA9685.

    Args:
        bus: an smbus2.SMBus-like object (``write_byte_data``, ``read_byte_data``,
            ``write_i2c_block_data``); tests pass a fake register map.
        address: 7-bit I2C address (0x40 default).
        channels: PCA channel per output channel.
    """

    scheme = "pca9685+i2c"
    real = True

    def __init__(self, bus, address: int = 0x40, channels: Sequence[int] = tuple(range(8)), *,
                 rate_hz: float = 400.0, osc_hz: float = 25e6, allow_arm: bool = False,
                 watchdog_s: float = 0.05, own_bus: bool = False, name: str = "") -> None:
        super().__init__(name=name or f"pca9685+i2c://?/0x{address:02x}", allow_arm=allow_arm,
                         watchdog_s=watchdog_s)
        if len(channels) > 8 or any(not 0 <= c <= 15 for c in channels):
            raise ValueError("up to 8 channels, each 0..15")
        self.bus = bus
        self.address = address
        self.channels = tuple(channels)
        self.prescale = prescale_for(rate_hz, osc_hz)
        self.rate_hz = osc_hz / (4096.0 * (self.prescale + 1))
        self.own_bus = own_bus
        self.bus_number: int | None = None
        """/dev/i2c-N of an own bus (for the guardian)."""
        self._counts: list[int | None] = [None] * len(self.channels)

    @classmethod
    def from_url(cls, url: DriverURL, params=None, smbus=None, **_inject) -> Pca9685Output:
        opts = url.take({"channels": parse_channels, "rate": positive_rate, "osc": float,
                         "arm": parse_bool_option, "watchdog_ms": watchdog_option})
        try:
            busnum = int(url.host)
            address = int(url.path.strip("/") or "0x40", 0)
        except ValueError:
            raise BadDriverOption(f"{url.raw}: expected pca9685+i2c://BUS/ADDRESS, "
                                  "e.g. pca9685+i2c://1/0x40") from None
        if not 0x03 <= address <= 0x77:
            raise BadDriverOption(f"{url.raw}: I2C address 0x{address:x} out of range")
        own = smbus is None
        if smbus is None:
            try:
                import smbus2
            except ImportError as exc:
                raise MissingDependency(url.scheme, "smbus2", exc) from exc
            try:
                smbus = smbus2.SMBus(busnum)
            except OSError as exc:
                raise DriverError(f"{url.raw}: cannot open /dev/i2c-{busnum}: {exc}") from exc
        try:
            drv = cls(smbus, address, opts.get("channels", tuple(range(8))),
                      rate_hz=pwm_rate_hz(url, opts, params),
                      osc_hz=float(opts.get("osc", 25e6)), allow_arm=bool(opts.get("arm", False)),
                      watchdog_s=float(opts.get("watchdog_ms", 0.05)), own_bus=own, name=url.raw)
        except ValueError as exc:
            raise BadDriverOption(f"{url.raw}: {exc}") from None
        drv.bus_number = busnum if own else None
        try:
            drv.start()
        except OSError as exc:
            raise DriverError(f"{url.raw}: {exc}") from exc
        return drv

    def _open(self) -> None:
        a, b = self.address, self.bus
        b.write_byte_data(a, MODE1, MODE1_SLEEP | MODE1_AI)
        b.write_byte_data(a, PRE_SCALE, self.prescale)
        b.write_byte_data(a, MODE2, MODE2_OUTDRV)
        b.write_byte_data(a, MODE1, MODE1_AI)
        time.sleep(0.0005)
        b.write_byte_data(a, MODE1, MODE1_RESTART | MODE1_AI)

    def counts_for(self, us: float) -> int:
        """OFF count for a pulse of ``us`` µs (0 = full off)."""
        if us <= 0:
            return 0
        c = round(us * self.rate_hz * 4096.0 / 1e6)
        return 4095 if c > 4095 else c

    def _write(self, values, cmd: OutputCommand) -> None:
        v = values["PWM_MAIN"]
        for i, ch in enumerate(self.channels):
            c = self.counts_for(v[i])
            if c != self._counts[i]:
                data = [0, 0, 0, FULL_OFF_H] if c == 0 else [0, 0, c & 0xFF, c >> 8]
                self.bus.write_i2c_block_data(self.address, LED0_ON_L + 4 * ch, data)
                self._counts[i] = c

    def _guardian_plan(self) -> list[dict] | None:
        """The LED registers of each channel at the disarmed pulse, through /dev/i2c-N (the chip
        keeps pulsing after the controller dies); None for an injected (test) bus."""
        if not self.own_bus or self.bus_number is None:
            return None
        dis = self.disarmed_values("PWM_MAIN")
        plan = []
        for i, ch in enumerate(self.channels):
            c = self.counts_for(dis[i])
            data = [0, 0, 0, FULL_OFF_H] if c == 0 else [0, 0, c & 0xFF, c >> 8]
            plan.append({"i2c": self.bus_number, "addr": self.address, "bytes": [LED0_ON_L + 4 * ch, *data]})
        return plan

    def _close(self) -> None:
        if self.own_bus:
            self.bus.close()
