"""Airframe and parameter files in PX4's startup-script form.

A file holds lines ``param set-default NAME VALUE`` (an airframe's defaults, as in PX4's
``ROMFS/.../airframes/*``) or ``param set NAME VALUE``; ``#`` starts a comment. An airframe may
also set a start-script variable with ``set NAME VALUE``: only ``PX4_SIM_MODEL`` (the simulator
model PX4's start scripts pick, here a name of :mod:`hil.vehicles`). Anything else is an error
with its line number, so a typo never passes silently.
"""

from __future__ import annotations

from pathlib import Path

from fcu.params.store import Parameters, UnknownParameter

CONFIG_DIR = Path(__file__).resolve().parents[2] / "config"
AIRFRAMES_DIR = CONFIG_DIR / "airframes"


class ParamFileError(ValueError):
    """A line of a parameter file could not be applied."""


STARTUP_VARIABLES: tuple[str, ...] = ("PX4_SIM_MODEL",)
"""The start-script variables a file may ``set``."""


def parse_file_lines(text: str, source: str = "<text>") -> tuple[list[tuple[str, str, int]], dict[str, str]]:
    """The ``param set[-default]`` lines as (name, value text, line number), and the
    ``set VARIABLE VALUE`` lines as {variable: value}. Raises ParamFileError on any other line,
    an unknown variable or a variable set twice."""
    params: list[tuple[str, str, int]] = []
    variables: dict[str, str] = {}
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        words = line.split()
        if words[0] == "set":
            if len(words) != 3:
                raise ParamFileError(f"{source}:{n}: expected 'set VARIABLE VALUE', got {raw.strip()!r}")
            if words[1] not in STARTUP_VARIABLES:
                raise ParamFileError(f"{source}:{n}: unknown start-script variable {words[1]} "
                                     f"(known: {', '.join(STARTUP_VARIABLES)})")
            if words[1] in variables:
                raise ParamFileError(f"{source}:{n}: {words[1]} is set twice")
            variables[words[1]] = words[2]
            continue
        if len(words) != 4 or words[0] != "param" or words[1] not in ("set-default", "set"):
            raise ParamFileError(
                f"{source}:{n}: expected 'param set-default NAME VALUE', got {raw.strip()!r}")
        params.append((words[2], words[3], n))
    return params, variables


def parse_param_lines(text: str, source: str = "<text>") -> list[tuple[str, str, int]]:
    """(name, value text, line number) for each ``param set[-default]`` line (``set`` variable
    lines are checked and skipped)."""
    return parse_file_lines(text, source)[0]


def airframe_sim_model(path: Path | str) -> str | None:
    """The ``set PX4_SIM_MODEL NAME`` of a file, None if it names no model."""
    path = Path(path)
    return parse_file_lines(path.read_text(), str(path))[1].get("PX4_SIM_MODEL")


def apply_param_file(params: Parameters, path: Path | str) -> list[str]:
    """Apply a parameter file; returns the names set. Raises ParamFileError on any bad line."""
    path = Path(path)
    names = []
    for name, text, n in parse_param_lines(path.read_text(), str(path)):
        try:
            is_float = any(c in text for c in ".eE") or "nan" in text.lower()
            value: float | int = float(text) if is_float else int(text)
            params.set_default(name, value)
        except UnknownParameter:
            raise ParamFileError(f"{path}:{n}: unknown parameter {name}") from None
        except ValueError as exc:
            raise ParamFileError(f"{path}:{n}: {exc}") from None
        names.append(name)
    return names


def airframe_path(sys_autostart: int) -> Path:
    """The airframe file for a PX4 SYS_AUTOSTART number (``config/airframes/<N>_*.params``)."""
    matches = sorted(AIRFRAMES_DIR.glob(f"{sys_autostart}_*.params"))
    if not matches:
        known = ", ".join(p.stem for p in sorted(AIRFRAMES_DIR.glob("*.params")))
        raise ParamFileError(f"no airframe {sys_autostart}; known: {known}")
    return matches[0]


def list_airframes() -> list[tuple[int, Path]]:
    """(SYS_AUTOSTART number, file) of every ``config/airframes/<N>_*.params``, by number."""
    out = []
    for p in AIRFRAMES_DIR.glob("*.params"):
        number = p.stem.split("_", 1)[0]
        if number.isdigit():
            out.append((int(number), p))
    return sorted(out)
