"""Output drivers by URL scheme: a literal table, nothing imported that is not listed here.

| URL | driver |
|---|---|
| ``dronecan+<python-can interface>://<channel>`` | :class:`drivers.can.dronecan_output.DroneCanOutput` |
| ``pwm+sysfs://pwmchipN?channels=0,1`` | :class:`drivers.pwm.sysfs.SysfsPwmOutput` |
| ``pca9685+i2c://BUS/ADDRESS`` (``pca9685+i2c://1/0x40``) | :class:`drivers.pwm.pca9685.Pca9685Output` |
| ``pigpio://host[:port]`` (optional ``pigpio`` package) | :class:`drivers.pwm.pigpio_output.PigpioOutput` |
| ``virtual://name`` | :class:`drivers.output.virtual.VirtualOutput` |
| ``sim://`` | :class:`drivers.output.sim.SimOutput` |

DroneCAN interfaces listed: socketcan, slcan, virtual, udp_multicast, serial, pcan, kvaser, gs_usb,
socketcand. Common options of real drivers: ``arm=1`` (required before they put anything but disarmed
values on the wire), ``watchdog_ms=1..50`` (stall timeout, default 50).
"""

from __future__ import annotations

from drivers.output.base import OutputDriver
from drivers.url import DriverError, DriverURL, load_driver_class

_DRONECAN = "drivers.can.dronecan_output:DroneCanOutput"

OUTPUT_DRIVERS: dict[str, str] = {
    "dronecan+socketcan": _DRONECAN,
    "dronecan+slcan": _DRONECAN,
    "dronecan+virtual": _DRONECAN,
    "dronecan+udp_multicast": _DRONECAN,
    "dronecan+serial": _DRONECAN,
    "dronecan+pcan": _DRONECAN,
    "dronecan+kvaser": _DRONECAN,
    "dronecan+gs_usb": _DRONECAN,
    "dronecan+socketcand": _DRONECAN,
    "pwm+sysfs": "drivers.pwm.sysfs:SysfsPwmOutput",
    "pca9685+i2c": "drivers.pwm.pca9685:Pca9685Output",
    "pigpio": "drivers.pwm.pigpio_output:PigpioOutput",
    "virtual": "drivers.output.virtual:VirtualOutput",
    "sim": "drivers.output.sim:SimOutput",
}


def open_output(url: str, params=None, **inject) -> OutputDriver:
    """Open the output driver for ``url``, started and at its disarmed values.

    Args:
        url: driver URL (see the module table).
        params: the parameter store (for reboot-required settings read at open:
            UAVCAN_NODE_ID, UAVCAN_BITRATE, PWM_MAIN_TIM0); None = PX4 defaults.
        inject: test doubles (``bus=`` a python-can Bus, ``smbus=`` an SMBus-like object,
            ``pi=`` a pigpio-like object, ``root=`` handled as URL option for sysfs).

    Raises:
        drivers.url.UnknownScheme, MissingDependency, BadDriverOption, DriverError.
    """
    parsed = DriverURL.parse(url)
    cls = load_driver_class("output", OUTPUT_DRIVERS, parsed.scheme)
    return cls.from_url(parsed, params=params, **inject)


def is_real_output_url(url: str) -> bool:
    """True if ``url`` names a driver that puts values on hardware (or a bus a device may be
    on); False for ``virtual://``/``sim://`` and for URLs that do not name a driver at all (their
    error comes from :func:`open_output`)."""
    try:
        parsed = DriverURL.parse(url)
        return bool(load_driver_class("output", OUTPUT_DRIVERS, parsed.scheme).real)
    except DriverError:
        return False
