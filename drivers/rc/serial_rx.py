"""Serial RC receivers on pyserial: ``sbus:///dev/ttyAMA1``, ``crsf:///dev/ttyAMA2?baud=420000``.

SBUS opens the port at 100000 baud, 8 data bits, even parity, 2 stop bits. The signal is
inverted on the wire; Linux UARTs (a Pi's PL011 included) cannot invert RX, so an external
inverter is required and the ``inverted`` option is accepted and ignored (documented, not
emulated). On a pty the kernel silently clears PARENB (8E2 reads back 8N2) and there is no wire
timing; the parser therefore frames by start/end bytes, not by gaps.

CRSF opens at 420000 baud 8N1 (``baud`` option to override, as ELRS receivers may run faster).
Reads are non-blocking (``timeout=0``). A port that fails is closed, counted in ``read_errors``
and reopened at most once per second; ``poll`` never raises.
"""

from __future__ import annotations

from drivers.rc.base import RcInput
from drivers.rc.protocols import CrsfProtocol, SbusProtocol
from drivers.url import BadDriverOption, DriverError, DriverURL

_REOPEN_INTERVAL_US = 1_000_000


def _bool_option(text: str) -> bool:
    t = text.strip().lower()
    if t in ("1", "true", "yes", "on"):
        return True
    if t in ("0", "false", "no", "off"):
        return False
    raise ValueError("expected 0/1/true/false")


class RcPortError(DriverError):
    """The serial port could not be opened."""


class SerialRcInput(RcInput):
    """pyserial transport for a receiver protocol (see module docstring).

    Args:
        port: device path (``/dev/ttyAMA1``, a pty slave, ...).
        baudrate, parity, stopbits: pyserial settings.
    """

    def __init__(self, port: str, baudrate: int, parity: str, stopbits: float) -> None:
        super().__init__()
        import serial  # optional dependency: a missing pyserial is MissingDependency via the registry

        self._serial_mod = serial
        self.port = port
        self._settings = dict(baudrate=baudrate, parity=parity, stopbits=stopbits, bytesize=8, timeout=0)
        self._ser = None
        self._next_reopen_us = 0
        try:
            self._ser = serial.Serial(port, **self._settings)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise RcPortError(f"cannot open RC port {port!r}: {exc}") from exc

    def _read(self, now_us: int) -> bytes:
        ser = self._ser
        if ser is None:
            self._reopen(now_us)
            return b""
        try:
            return ser.read(4096)
        except self._serial_mod.SerialException as exc:
            raise OSError(str(exc)) from exc

    def _reopen(self, now_us: int) -> None:
        if self._ser is not None:
            try:
                self._ser.close()
            except Exception:  # noqa: BLE001 - closing a dead port must not raise
                pass
            self._ser = None
            self._next_reopen_us = now_us + _REOPEN_INTERVAL_US
            return
        if now_us < self._next_reopen_us:
            return
        self._next_reopen_us = now_us + _REOPEN_INTERVAL_US
        try:
            self._ser = self._serial_mod.Serial(self.port, **self._settings)
        except (self._serial_mod.SerialException, OSError, ValueError):
            self.read_errors += 1

    def close(self) -> None:
        if self._ser is not None:
            self._ser.close()
            self._ser = None


class SbusSerialInput(SbusProtocol, SerialRcInput):
    """SBUS receiver on a UART: ``sbus:///dev/ttyAMA1[?inverted=1]`` (100000 8E2).

    Args:
        port: device path.
        inverted: accepted for documentation only; inversion must be done in hardware.
    """

    SCHEME = "sbus"

    def __init__(self, port: str, inverted: bool = True) -> None:
        import serial

        SerialRcInput.__init__(self, port, 100_000, serial.PARITY_EVEN, serial.STOPBITS_TWO)
        self.inverted = inverted
        self._init_protocol()

    @classmethod
    def from_url(cls, url: DriverURL) -> SbusSerialInput:
        opts = url.take({"inverted": _bool_option})
        if not url.path:
            raise BadDriverOption(f"{url.raw}: a device path is required (sbus:///dev/ttyAMA1)")
        return cls(url.path, **opts)  # type: ignore[arg-type]


class CrsfSerialInput(CrsfProtocol, SerialRcInput):
    """CRSF/ExpressLRS receiver on a UART: ``crsf:///dev/ttyAMA2?baud=420000`` (8N1).

    Args:
        port: device path.
        baud: baud rate (default 420000).
    """

    SCHEME = "crsf"

    def __init__(self, port: str, baud: int = 420_000) -> None:
        import serial

        if baud <= 0:
            raise BadDriverOption(f"baud must be positive, not {baud}")
        SerialRcInput.__init__(self, port, baud, serial.PARITY_NONE, serial.STOPBITS_ONE)
        self._init_protocol()

    @classmethod
    def from_url(cls, url: DriverURL) -> CrsfSerialInput:
        opts = url.take({"baud": int})
        if not url.path:
            raise BadDriverOption(f"{url.raw}: a device path is required (crsf:///dev/ttyAMA2)")
        return cls(url.path, **opts)  # type: ignore[arg-type]
