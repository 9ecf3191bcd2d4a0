"""QGroundControl ``.params`` files (QGC ``ParameterManager`` write/readParametersFromStream).

A file is a few ``#`` header lines, then one line per parameter with 5 **tab**-separated
columns: vehicle (system) id, component id, name, value, MAV_PARAM_TYPE (6 = INT32,
9 = REAL32). Floats are written at full precision, 18 decimals of the float32 value (exact
on reading back for every float32 ≥ about 1e-9 in magnitude; smaller ones, as in QGC, are lost).

Reading follows QGC: ``#`` lines and lines without exactly 5 columns are skipped; a line from
another system id rejects the whole load with QGC's message; names the vehicle (component)
does not have and type mismatches are skipped and listed as errors; the rest is applied. Values
that fail the parameter's range check are listed too (QGC would refuse them in its editor).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from fcu.params.schema import ParamType
from fcu.params.storage import f32
from fcu.params.store import Parameters

MAV_PARAM_TYPE_INT32 = 6
MAV_PARAM_TYPE_REAL32 = 9

SYSID_MISMATCH = ("The parameters in the stream have been saved from System Id {file}, "
                  "but the current vehicle has the System Id {vehicle}.")
"""QGC's text when the file's system id is not the vehicle's."""


class QgcParamsError(ValueError):
    """The whole file was rejected (system id mismatch); nothing was applied."""


def mav_type_of(ptype: ParamType) -> int:
    return MAV_PARAM_TYPE_INT32 if ptype is ParamType.INT32 else MAV_PARAM_TYPE_REAL32


def format_value(ptype: ParamType, value: float | int) -> str:
    """QGC's full-precision text: integers plain, floats as the float32 value with 18 decimals."""
    if ptype is ParamType.INT32:
        return str(int(value))
    return f"{f32(float(value)):.18f}"


def export_qgc(params: Parameters, sysid: int | None = None, compid: int | None = None,
               names: Iterable[str] | None = None, vehicle: str = "Multi-Rotor",
               version: str = "1.15.0", git_revision: str = "fcu-emu") -> str:
    """The ``.params`` text of ``params`` (every parameter in index order, or ``names``).

    ``sysid``/``compid`` default to MAV_SYS_ID/MAV_COMP_ID.
    """
    sysid = int(params["MAV_SYS_ID"]) if sysid is None else sysid
    compid = int(params["MAV_COMP_ID"]) if compid is None else compid
    lines = [
        f"# Onboard parameters for Vehicle {sysid}",
        "#",
        "# Stack: PX4 Pro",
        f"# Vehicle: {vehicle}",
        f"# Version: {version}",
        f"# Git Revision: {git_revision}",
        "#",
        "# Vehicle-Id Component-Id Name Value Type",
    ]
    for name in (params.names() if names is None else names):
        ptype = params.type_of(name)
        lines.append(f"{sysid}\t{compid}\t{name}\t{format_value(ptype, params[name])}\t{mav_type_of(ptype)}")
    return "\n".join(lines) + "\n"


@dataclass(frozen=True, slots=True)
class QgcLine:
    """One data line: ids, name, value text, MAV_PARAM_TYPE, 1-based line number."""

    sysid: int
    compid: int
    name: str
    value: str
    mav_type: int
    line: int


def parse_qgc(text: str) -> list[QgcLine]:
    """The data lines of a ``.params`` text (comments and non-5-column lines skipped).

    Id and type columns that are not integers read as 0, like Qt's ``toInt()``.
    """
    out: list[QgcLine] = []
    for n, raw in enumerate(text.splitlines(), 1):
        if raw.startswith("#"):
            continue
        cols = raw.split("\t")
        if len(cols) != 5:
            continue
        out.append(QgcLine(_to_int(cols[0]), _to_int(cols[1]), cols[2], cols[3], _to_int(cols[4]), n))
    return out


def _to_int(text: str) -> int:
    try:
        return int(text.strip())
    except ValueError:
        return 0


@dataclass(slots=True)
class QgcImportReport:
    """Result of :func:`import_qgc`: names applied; ``missing`` ("compid:NAME" the vehicle does
    not have), ``type_errors`` ("compid:NAME"), ``value_errors`` (text per bad value)."""

    applied: list[str] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)
    type_errors: list[str] = field(default_factory=list)
    value_errors: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not (self.missing or self.type_errors or self.value_errors)

    def summary(self) -> str:
        """QGC's wording for the skipped parameters ('' when everything was applied)."""
        parts = []
        if self.missing:
            parts.append("Parameters not loaded since they are not currently on the vehicle: "
                         + " ".join(self.missing))
        if self.type_errors:
            parts.append("Parameters not loaded due to type mismatch: " + " ".join(self.type_errors))
        if self.value_errors:
            parts.append("Parameters not loaded due to invalid values: " + "; ".join(self.value_errors))
        return "\n".join(parts)


def import_qgc(params: Parameters, text: str, sysid: int | None = None,
               compid: int | None = None) -> QgcImportReport:
    """Apply a ``.params`` text to ``params``.

    Raises :class:`QgcParamsError` with QGC's message (nothing applied) if any data line's
    system id differs from ``sysid`` (default MAV_SYS_ID). Lines for another component than
    ``compid`` (default MAV_COMP_ID) count as missing, as the vehicle has no such parameter.
    """
    sysid = int(params["MAV_SYS_ID"]) if sysid is None else sysid
    compid = int(params["MAV_COMP_ID"]) if compid is None else compid
    lines = parse_qgc(text)
    for ln in lines:
        if ln.sysid != sysid:
            raise QgcParamsError(SYSID_MISMATCH.format(file=ln.sysid, vehicle=sysid))
    report = QgcImportReport()
    for ln in lines:
        tag = f"{ln.compid}:{ln.name}"
        if ln.compid != compid or ln.name not in params:
            report.missing.append(tag)
            continue
        ptype = params.type_of(ln.name)
        if ln.mav_type != mav_type_of(ptype):
            report.type_errors.append(tag)
            continue
        try:
            value: float | int = int(ln.value) if ptype is ParamType.INT32 else f32(float(ln.value))
        except ValueError:
            report.value_errors.append(f"{tag} {ln.value!r} is not a number")
            continue
        try:
            params.set(ln.name, value)
        except ValueError as exc:
            report.value_errors.append(f"{tag} {exc}")
            continue
        report.applied.append(ln.name)
    return report
