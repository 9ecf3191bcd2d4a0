"""Driver URLs and the errors every driver registry raises.

A driver URL is ``scheme://location?option=value&...`` (``serial:///dev/ttyAMA0?baud=921600``,
``dronecan+socketcan://can0``). Each kind of driver (MAVLink transport, actuator output, RC input)
keeps a literal table ``scheme -> "module:Class"``; nothing named in a user string is imported
unless the table lists it.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from urllib.parse import parse_qsl, urlsplit


class DriverError(Exception):
    """Base of driver selection errors."""


class UnknownScheme(DriverError):
    """The URL's scheme is not in the registry."""

    def __init__(self, kind: str, scheme: str, known: list[str]) -> None:
        super().__init__(f"unknown {kind} scheme {scheme!r}; known: {', '.join(sorted(known))}")
        self.scheme = scheme


class MissingDependency(DriverError):
    """The driver exists but its optional dependency failed to import."""

    def __init__(self, scheme: str, target: str, reason: BaseException) -> None:
        super().__init__(f"driver {scheme!r} ({target}) failed to import: {reason}")
        self.scheme = scheme


class BadDriverOption(DriverError, ValueError):
    """An option in the URL is unknown or has a bad value."""


@dataclass(frozen=True, slots=True)
class DriverURL:
    """A parsed driver URL.

    Attributes:
        scheme: lower-case scheme, ``+`` parts kept (``dronecan+socketcan``).
        host: network location (``can0``, ``127.0.0.1:14550``, ``''`` for paths).
        path: the path (``/dev/ttyAMA0``).
        options: query options, last one wins.
        raw: the URL as given.
    """

    scheme: str
    host: str
    path: str
    options: dict[str, str] = field(default_factory=dict)
    raw: str = ""

    @classmethod
    def parse(cls, url: str) -> DriverURL:
        if "://" not in url:
            raise DriverError(f"{url!r} is not a driver URL (scheme://...)")
        parts = urlsplit(url)
        return cls(parts.scheme.lower(), parts.netloc, parts.path, dict(parse_qsl(parts.query)), url)

    def take(self, allowed: dict[str, type]) -> dict[str, object]:
        """Options converted to the types in ``allowed``; an unknown option is an error."""
        out: dict[str, object] = {}
        for key, text in self.options.items():
            if key not in allowed:
                raise BadDriverOption(f"{self.raw}: unknown option {key!r}; allowed: {', '.join(allowed)}")
            try:
                out[key] = allowed[key](text)
            except ValueError as exc:
                raise BadDriverOption(f"{self.raw}: option {key}={text!r}: {exc}") from None
        return out


def load_driver_class(kind: str, table: dict[str, str], scheme: str) -> type:
    """Import the class registered for ``scheme`` in ``table`` (``"module:Class"``)."""
    target = table.get(scheme)
    if target is None:
        raise UnknownScheme(kind, scheme, list(table))
    module_name, _, class_name = target.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise MissingDependency(scheme, target, exc) from exc
    return getattr(module, class_name)
