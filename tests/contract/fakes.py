"""Stand-ins for hardware: a sysfs PWM tree in a temp dir, an SMBus register map, a pigpio pi."""

from __future__ import annotations

import errno
import os
from pathlib import Path


def make_sysfs_pwm(root: Path, chip: str = "pwmchip0", npwm: int = 4, precreate: int = 4) -> Path:
    """A directory shaped like /sys/class/pwm with ``pwmchipN/pwm0..`` pre-created (a real kernel
    creates them on export; a plain directory cannot)."""
    chip_dir = root / chip
    chip_dir.mkdir(parents=True)
    (chip_dir / "npwm").write_text(f"{npwm}\n")
    (chip_dir / "export").write_text("")
    (chip_dir / "unexport").write_text("")
    for ch in range(precreate):
        d = chip_dir / f"pwm{ch}"
        d.mkdir()
        for name, val in (("period", "0"), ("duty_cycle", "0"), ("enable", "0"), ("polarity", "normal")):
            (d / name).write_text(val + "\n")
    return chip_dir


class KernelRuleWriter:
    """Sysfs writer that enforces the kernel's rules (EINVAL for duty > period, enable not 0/1)
    and logs every write."""

    def __init__(self) -> None:
        self.log: list[tuple[str, str]] = []
        self.violations = 0

    def __call__(self, path: str, text: str) -> None:
        name = os.path.basename(path)
        d = os.path.dirname(path)
        if name in ("duty_cycle", "period"):
            period = int(text) if name == "period" else int(Path(d, "period").read_text() or 0)
            duty = int(text) if name == "duty_cycle" else int(Path(d, "duty_cycle").read_text() or 0)
            if duty > period or (name == "duty_cycle" and period == 0 and duty != 0):
                self.violations += 1
                raise OSError(errno.EINVAL, "Invalid argument", path)
        if name == "enable" and text not in ("0", "1"):
            raise OSError(errno.EINVAL, "Invalid argument", path)
        self.log.append((path, text))
        with open(path, "w") as f:
            f.write(text)


class FakeSMBus:
    """smbus2.SMBus look-alike: a register map per address; block writes limited to 32 bytes."""

    def __init__(self) -> None:
        self.regs: dict[int, dict[int, int]] = {}
        self.log: list[tuple[str, int, int, object]] = []
        self.closed = False

    def write_byte_data(self, addr: int, reg: int, value: int) -> None:
        assert 0 <= value <= 255
        self.regs.setdefault(addr, {})[reg] = value
        self.log.append(("byte", addr, reg, value))

    def read_byte_data(self, addr: int, reg: int) -> int:
        return self.regs.setdefault(addr, {}).get(reg, 0)

    def write_i2c_block_data(self, addr: int, reg: int, data: list[int]) -> None:
        assert len(data) <= 32, "smbus2 rejects blocks over 32 bytes"
        m = self.regs.setdefault(addr, {})
        for i, b in enumerate(data):
            assert 0 <= b <= 255
            m[reg + i] = b
        self.log.append(("block", addr, reg, list(data)))

    def close(self) -> None:
        self.closed = True


PIGPIO_FREQS = (8000, 4000, 2000, 1600, 1000, 800, 500, 400, 320, 250, 200, 160, 100, 80, 50, 40, 20, 10)


class FakePi:
    """pigpio.pi look-alike with the 5 µs sample-rate frequency table and range limits."""

    def __init__(self) -> None:
        self.freq: dict[int, int] = {}
        self.range: dict[int, int] = {}
        self.duty: dict[int, int] = {}
        self.stopped = False
        self.connected = True

    def set_PWM_frequency(self, gpio: int, f: int) -> int:  # noqa: N802 - pigpio's name
        best = min(PIGPIO_FREQS, key=lambda x: abs(x - f))
        self.freq[gpio] = best
        return best

    def get_PWM_frequency(self, gpio: int) -> int:  # noqa: N802
        return self.freq.get(gpio, 800)

    def set_PWM_range(self, gpio: int, r: int) -> int:  # noqa: N802
        if not 25 <= r <= 40000:
            raise ValueError("GPIO_BAD_DUTYRANGE")
        self.range[gpio] = r
        return r

    def set_PWM_dutycycle(self, gpio: int, d: int) -> None:  # noqa: N802
        if not 0 <= d <= self.range.get(gpio, 255):
            raise ValueError("GPIO_BAD_DUTYCYCLE")
        self.duty[gpio] = d

    def stop(self) -> None:
        self.stopped = True
