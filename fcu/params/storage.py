"""Parameter persistence: PX4's BSON parameter file, written so a kill at any moment is harmless.

Format (PX4 ``param_export`` / ``tinybson``, as SITL's ``parameters.bson``): a little-endian
``int32`` document size, then one element per parameter ``[type][name\\0][value]`` — INT32 as BSON
int32 (``0x10``), FLOAT widened to BSON double (``0x01``) — then ``0x00``. Only values that differ
from a *baseline* are written (PX4 writes only non-defaults); the baseline is the declared
defaults, or the values right after airframe/startup files were applied (see
:func:`snapshot_baseline`), so a restart = baseline + file reproduces the saved state exactly.

Writing is atomic: the document goes to ``<file>.tmp`` in the same directory, is flushed and
fsync'ed, renamed over the file with ``os.replace`` and the directory is fsync'ed. A reader
therefore sees the complete old file or the complete new one, never a mix. One writer per
file is assumed (the temp name is fixed; a temp left by a killed writer is overwritten by the
next save and never read).

Loading parses the whole document before touching the store: a truncated or corrupted file
raises :class:`ParamStorageError` (nothing applied, the file left as it is); unknown names are
skipped and listed (PX4: "ignoring unrecognised parameter"), values of the wrong BSON type or
out of range are rejected with a reason, the rest applied.
"""

from __future__ import annotations

import logging
import os
import struct
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from fcu.params.schema import ParamType
from fcu.params.store import Parameters

log = logging.getLogger("fcu.params")

DEFAULT_FILE_NAME = "parameters.bson"
"""PX4 SITL's file name (``param select parameters.bson`` in rcS)."""

BSON_EOO = 0x00
BSON_DOUBLE = 0x01
BSON_INT32 = 0x10

_I32 = struct.Struct("<i")
_F64 = struct.Struct("<d")
_F32 = struct.Struct("<f")
_MAX_FILE_BYTES = 16 * 1024 * 1024


class ParamStorageError(ValueError):
    """A parameter file cannot be read: truncated, corrupted or not a PX4 BSON document."""


@dataclass(slots=True)
class LoadReport:
    """What :func:`load_params` did.

    Attributes:
        applied: names whose stored value was set.
        unknown: names in the file that this vehicle does not have (skipped).
        rejected: (name, reason) for values that were not applied (wrong type, out of range).
    """

    applied: list[str] = field(default_factory=list)
    unknown: list[str] = field(default_factory=list)
    rejected: list[tuple[str, str]] = field(default_factory=list)

    @property
    def warnings(self) -> list[str]:
        """One human-readable line per skipped or rejected entry."""
        out = [f"ignoring unrecognised parameter {n}" for n in self.unknown]
        out += [f"{n}: {why}" for n, why in self.rejected]
        return out


def f32(x: float) -> float:
    """``x`` rounded to the nearest float32 (how PX4 stores a FLOAT parameter); beyond the
    float32 range → ±inf."""
    try:
        return _F32.unpack(_F32.pack(x))[0]
    except OverflowError:
        return float("inf") if x > 0 else float("-inf")


def _same(ptype: ParamType, a: float | int, b: float | int) -> bool:
    if ptype is ParamType.INT32:
        return int(a) == int(b)
    return _F32.pack(f32(float(a))) == _F32.pack(f32(float(b)))


# --- BSON ------------------------------------------------------------------------------------

def encode_bson(values: Mapping[str, float | int], types: Mapping[str, ParamType]) -> bytes:
    """A PX4 parameter BSON document of ``values`` (written in the given order)."""
    body = bytearray()
    for name, value in values.items():
        key = name.encode("ascii")
        if b"\x00" in key:
            raise ValueError(f"parameter name {name!r} contains NUL")
        if types[name] is ParamType.INT32:
            body += bytes((BSON_INT32,)) + key + b"\x00" + _I32.pack(int(value))
        else:
            body += bytes((BSON_DOUBLE,)) + key + b"\x00" + _F64.pack(f32(float(value)))
    return _I32.pack(len(body) + 5) + bytes(body) + b"\x00"


def decode_bson(data: bytes) -> dict[str, tuple[int, float | int]]:
    """name -> (BSON type, value) of a PX4 parameter document.

    Element types int32, double, int64 and bool are decoded (tinybson reads them; only the first
    two are parameter values, see :func:`apply_stored`); any other type, a size that disagrees
    with the data, a missing terminator or a broken name raises :class:`ParamStorageError`.
    """
    n = len(data)
    if n < 5:
        raise ParamStorageError(f"file too short for a BSON document ({n} bytes)")
    size = _I32.unpack_from(data, 0)[0]
    if size != n:
        raise ParamStorageError(f"document size {size} does not match the file size {n} (truncated?)")
    if data[-1] != BSON_EOO:
        raise ParamStorageError("document does not end with the BSON terminator")
    out: dict[str, tuple[int, float | int]] = {}
    pos = 4
    end = n - 1
    while pos < end:
        etype = data[pos]
        pos += 1
        nul = data.find(b"\x00", pos, end)
        if nul < 0:
            raise ParamStorageError(f"unterminated element name at byte {pos}")
        try:
            name = data[pos:nul].decode("ascii")
        except UnicodeDecodeError:
            raise ParamStorageError(f"element name at byte {pos} is not ASCII") from None
        if not name:
            raise ParamStorageError(f"empty element name at byte {pos}")
        pos = nul + 1
        if etype == BSON_INT32:
            width, value = 4, None
        elif etype in (BSON_DOUBLE, 0x12):
            width, value = 8, None
        elif etype == 0x08:
            width, value = 1, None
        else:
            raise ParamStorageError(f"{name}: unsupported BSON element type 0x{etype:02x}")
        if pos + width > end:
            raise ParamStorageError(f"{name}: value runs past the end of the document")
        if etype == BSON_INT32:
            value = _I32.unpack_from(data, pos)[0]
        elif etype == BSON_DOUBLE:
            value = _F64.unpack_from(data, pos)[0]
        elif etype == 0x12:
            value = struct.unpack_from("<q", data, pos)[0]
        else:
            value = data[pos]
        pos += width
        if name in out:
            raise ParamStorageError(f"{name}: appears twice")
        out[name] = (etype, value)
    if pos != end:
        raise ParamStorageError("document size and elements disagree")
    return out


# --- files -----------------------------------------------------------------------------------

def write_atomic(path: Path | str, data: bytes, fsync: bool = True) -> None:
    """Replace ``path`` with ``data`` atomically (temp file in the same directory, flush,
    fsync, ``os.replace``, fsync of the directory). Raises OSError; the old file is intact then."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    try:
        view = memoryview(data)
        while view:
            written = os.write(fd, view)
            view = view[written:]
        if fsync:
            os.fsync(fd)
    finally:
        os.close(fd)
    os.replace(tmp, path)
    if fsync:
        dfd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)


def snapshot_baseline(params: Parameters) -> dict[str, float | int]:
    """Every current value: call right after the airframe and startup files were applied and
    before a stored file is loaded; values equal to this baseline are not saved."""
    return {n: params[n] for n in params.names()}


def values_to_save(params: Parameters, baseline: Mapping[str, float | int] | None = None,
                   save_all: bool = False) -> dict[str, float | int]:
    """The values a save writes, in index order: those differing from ``baseline`` (declared
    defaults when None), or every value with ``save_all``."""
    out: dict[str, float | int] = {}
    for name in params.names():
        value = params[name]
        if not save_all:
            ref = baseline[name] if baseline is not None and name in baseline \
                else params.definition(name).default
            if _same(params.type_of(name), value, ref):
                continue
        out[name] = value
    return out


def save_params(params: Parameters, path: Path | str, baseline: Mapping[str, float | int] | None = None,
                save_all: bool = False, fsync: bool = True) -> int:
    """Write the parameter file atomically; returns the number of values written."""
    values = values_to_save(params, baseline, save_all)
    write_atomic(path, encode_bson(values, {n: params.type_of(n) for n in values}), fsync)
    return len(values)


def read_param_file(path: Path | str) -> dict[str, float | int]:
    """name -> value of a stored file without a store (e.g. to read SYS_AUTOSTART before the
    airframe is chosen). Raises :class:`ParamStorageError` or OSError."""
    path = Path(path)
    size = path.stat().st_size
    if size > _MAX_FILE_BYTES:
        raise ParamStorageError(f"{path}: {size} bytes is too large for a parameter file")
    try:
        return {n: v for n, (_, v) in decode_bson(path.read_bytes()).items()}
    except ParamStorageError as exc:
        raise ParamStorageError(f"{path}: {exc}") from None


def apply_stored(params: Parameters, entries: Mapping[str, tuple[int, float | int]]) -> LoadReport:
    """Apply decoded entries (name -> (BSON type, value)) to ``params`` with PX4's checks."""
    report = LoadReport()
    for name, (etype, value) in entries.items():
        if name not in params:
            report.unknown.append(name)
            continue
        ptype = params.type_of(name)
        if ptype is ParamType.INT32:
            if etype != BSON_INT32:
                report.rejected.append((name, f"stored as BSON type 0x{etype:02x}, parameter is INT32"))
                continue
        elif etype != BSON_DOUBLE:
            report.rejected.append((name, f"stored as BSON type 0x{etype:02x}, parameter is FLOAT"))
            continue
        else:
            value = f32(float(value))
        try:
            params.set(name, value)
        except ValueError as exc:
            report.rejected.append((name, str(exc)))
            continue
        report.applied.append(name)
    return report


def load_params(params: Parameters, path: Path | str) -> LoadReport:
    """Apply a stored parameter file. Raises :class:`ParamStorageError` (nothing applied) for a
    truncated/corrupted file, OSError (e.g. FileNotFoundError) if it cannot be read."""
    path = Path(path)
    size = path.stat().st_size
    if size > _MAX_FILE_BYTES:
        raise ParamStorageError(f"{path}: {size} bytes is too large for a parameter file")
    try:
        entries = decode_bson(path.read_bytes())
    except ParamStorageError as exc:
        raise ParamStorageError(f"{path}: {exc}") from None
    report = apply_stored(params, entries)
    for line in report.warnings:
        log.warning("%s: %s", path, line)
    return report


# --- autosave --------------------------------------------------------------------------------

class ParamAutosave:
    """Module ``param_autosave`` (10 Hz): saves the parameter file shortly after changes.

    PX4 saves after every ``param set``, batching changes that come within 300 ms. Here a save
    happens once ``debounce_us`` of simulated time has passed since the first unsaved change
    (so a burst of PARAM_SETs is one write). A failed write is logged and retried after
    ``retry_us``; the previous file stays intact.

    Args:
        params: the store.
        path: the parameter file (e.g. ``parameters.bson``).
        baseline: values not worth saving (see :func:`snapshot_baseline`); default: a snapshot
            taken now, so construct this right after the airframe was applied and before
            :meth:`load`.
        debounce_us, retry_us: timings in µs of simulated time.
        fsync: fsync file and directory on every save (default True).
    """

    name = "param_autosave"
    rate_hz = 10.0

    def __init__(self, params: Parameters, path: Path | str,
                 baseline: Mapping[str, float | int] | None = None, debounce_us: int = 300_000,
                 retry_us: int = 1_000_000, fsync: bool = True) -> None:
        self.params = params
        self.path = Path(path)
        self.baseline = dict(baseline) if baseline is not None else snapshot_baseline(params)
        self.debounce_us = debounce_us
        self.retry_us = retry_us
        self.fsync = fsync
        self.saved_generation = params.generation
        self._pending_since_us: int | None = None
        self._retry_at_us = 0
        self.saves = 0
        self.last_error: str | None = None

    def load(self) -> LoadReport:
        """Apply the file if it exists (empty report otherwise); what was loaded counts as saved.
        Raises :class:`ParamStorageError` for a corrupted file."""
        if not self.path.exists():
            return LoadReport()
        report = load_params(self.params, self.path)
        self.saved_generation = self.params.generation
        return report

    def save_now(self) -> bool:
        """Write the file now; False (and ``last_error`` set) if writing failed."""
        gen = self.params.generation
        try:
            save_params(self.params, self.path, self.baseline, fsync=self.fsync)
        except OSError as exc:
            self.last_error = f"parameter save to {self.path} failed: {exc}"
            log.error("%s", self.last_error)
            return False
        self.saved_generation = gen
        self._pending_since_us = None
        self.last_error = None
        self.saves += 1
        return True

    @property
    def dirty(self) -> bool:
        return self.params.generation != self.saved_generation

    def update(self, now_us: int) -> None:
        if not self.dirty:
            self._pending_since_us = None
            return
        if self._pending_since_us is None:
            self._pending_since_us = now_us
        if now_us - self._pending_since_us >= self.debounce_us and now_us >= self._retry_at_us:
            if not self.save_now():
                self._retry_at_us = now_us + self.retry_us

    def reset(self, keep_prefixes: tuple[str, ...] = ()) -> None:
        """Every parameter back to its baseline (PX4 ``param reset``: airframe defaults), except
        names starting with ``keep_prefixes``; the next save writes the (now small) file."""
        for name in self.params.names():
            if name.startswith(keep_prefixes) or name not in self.baseline:
                continue
            try:
                self.params.set(name, self.baseline[name])
            except ValueError:
                self.params.reset(name)

    def preflight_storage(self, action: int, armed: bool) -> int:
        """MAV_CMD_PREFLIGHT_STORAGE (245) as PX4's commander answers it; returns MAV_RESULT.

        Armed → TEMPORARILY_REJECTED (1). param1: 0 load the file, 1 save now, 2 / 4 reset all
        (PX4: all config / all), 3 reset all but calibration (CAL_*, TC_*); ACCEPTED (0) for these
        (PX4 acknowledges before its worker thread runs them), UNSUPPORTED (3) otherwise.
        A load or save that fails is logged (PX4 reports it in a text, after the ACK).
        """
        if armed:
            return 1
        if action == 0:
            try:
                self.load()
            except (ParamStorageError, OSError) as exc:
                log.error("parameter load failed: %s", exc)
        elif action == 1:
            self.save_now()
        elif action in (2, 4):
            self.reset()
        elif action == 3:
            self.reset(("CAL_", "TC_"))
        else:
            return 3
        return 0

    def close(self) -> None:
        """Flush unsaved changes (called on shutdown)."""
        if self.dirty:
            self.save_now()
