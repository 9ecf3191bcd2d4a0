"""The parameter store: values by name, PX4 index order, change generation."""

from __future__ import annotations

from collections.abc import Iterable

from fcu.params.schema import ParamDef, ParamType


class UnknownParameter(KeyError):
    """No parameter has that name."""


class Parameters:
    """Holds every declared parameter's value.

    Index order is PX4's: sorted by name. ``generation`` increases on every change, so a module
    refreshes its cached values with ``if params.generation != self._gen: ...`` (PX4's
    ``parameter_update``). Values are Python ints for INT32 and floats for FLOAT parameters.
    """

    def __init__(self, definitions: Iterable[ParamDef]) -> None:
        defs: dict[str, ParamDef] = {}
        for d in definitions:
            if d.name in defs and defs[d.name] != d:
                raise ValueError(f"parameter {d.name} declared twice with different definitions")
            defs[d.name] = d
        self._defs = dict(sorted(defs.items()))
        self._names = list(self._defs)
        self._index = {n: i for i, n in enumerate(self._names)}
        self._values: dict[str, float | int] = {n: d.default for n, d in self._defs.items()}
        self.generation = 0
        self.changed: list[str] = []
        """Names changed since the last ``take_changed()`` (for PARAM_VALUE broadcasts)."""

    def __contains__(self, name: str) -> bool:
        return name in self._defs

    def __len__(self) -> int:
        return len(self._names)

    def __getitem__(self, name: str) -> float | int:
        try:
            return self._values[name]
        except KeyError:
            raise UnknownParameter(name) from None

    def get(self, name: str) -> float | int:
        return self[name]

    def definition(self, name: str) -> ParamDef:
        try:
            return self._defs[name]
        except KeyError:
            raise UnknownParameter(name) from None

    def names(self) -> list[str]:
        """All names in index order."""
        return list(self._names)

    def index_of(self, name: str) -> int:
        try:
            return self._index[name]
        except KeyError:
            raise UnknownParameter(name) from None

    def name_at(self, index: int) -> str:
        if not 0 <= index < len(self._names):
            raise IndexError(index)
        return self._names[index]

    def set(self, name: str, value: float | int) -> float | int:
        """Set a value after type and range checks; returns the stored value.

        Raises UnknownParameter or ValueError; nothing changes then.
        """
        d = self.definition(name)
        v = d.validate(value)
        if self._values[name] != v or type(self._values[name]) is not type(v):
            self._values[name] = v
            self.generation += 1
            self.changed.append(name)
        return v

    def reset(self, name: str) -> None:
        self.set(name, self.definition(name).default)

    def set_default(self, name: str, value: float | int) -> None:
        """Set a value as an airframe's default (PX4 ``param set-default``)."""
        self.set(name, value)

    def take_changed(self) -> list[str]:
        out, self.changed = self.changed, []
        return out

    def type_of(self, name: str) -> ParamType:
        return self.definition(name).type

    def non_default(self) -> dict[str, float | int]:
        """Values that differ from their declared default."""
        return {n: v for n, v in self._values.items() if v != self._defs[n].default}
