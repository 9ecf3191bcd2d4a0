"""RC receiver registry: URL scheme -> driver class (a literal table; nothing else is imported).

``open_rc_input("sbus:///dev/ttyAMA1")`` returns a ready :class:`drivers.rc.base.RcInput`.
Errors: :class:`drivers.url.UnknownScheme` (scheme not listed), :class:`MissingDependency`
(pyserial missing), :class:`BadDriverOption` (unknown/bad option), ``RcPortError`` (port cannot
be opened).
"""

from __future__ import annotations

from drivers.rc.base import RcInput
from drivers.url import DriverURL, load_driver_class

RC_DRIVERS: dict[str, str] = {
    "sbus": "drivers.rc.serial_rx:SbusSerialInput",
    "crsf": "drivers.rc.serial_rx:CrsfSerialInput",
    "virtual+sbus": "drivers.rc.virtual:VirtualSbusInput",
    "virtual+crsf": "drivers.rc.virtual:VirtualCrsfInput",
}


def rc_driver_class(scheme: str) -> type[RcInput]:
    return load_driver_class("rc input", RC_DRIVERS, scheme)


def open_rc_input(url: str) -> RcInput:
    """Parse ``url`` and construct its receiver."""
    parsed = DriverURL.parse(url)
    return rc_driver_class(parsed.scheme).from_url(parsed)  # type: ignore[attr-defined]
