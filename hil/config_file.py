"""``--config FILE.toml``: every option of ``fcu-emu sim|bench`` as a key of a TOML file.

Keys are the long option names, with ``-`` or ``_`` (``no-sitl-links = true``,
``esc_log = "esc.csv"``); values are what the option takes, typed as TOML allows:

* flags: ``true``/``false``; numbers as numbers; paths and URLs as strings (a relative path
  is relative to the file's directory, so a unit file can point at it from anywhere);
* repeatable options (``mavlink``, ``output``, ``rc``, ``params-file``, ``param``): a list,
  or one string; ``param`` may also be a table (``[param]`` / ``param = {MAV_SYS_ID = 2}``);
* ``home``: ``"lat,lon,alt"`` or ``[lat, lon, alt]``.

An option given on the command line replaces the file's value (a repeatable option replaces
the whole list). An unknown key, a value of the wrong type or an option the command does not
have is an error naming the key (:class:`ConfigError`), never a traceback.
"""

from __future__ import annotations

import argparse
import difflib
import tomllib
from pathlib import Path
from typing import Any

PATH_KEYS = frozenset({"esc_log", "param_file", "mission_file", "log_dir", "params_file"})
"""Options whose values are paths (resolved relative to the config file)."""


class ConfigError(ValueError):
    """The configuration file cannot be used (message names the file and the key)."""


def load_toml(path: Path) -> dict[str, Any]:
    """The file's table; ConfigError if unreadable or not TOML."""
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None


def _actions(parser: argparse.ArgumentParser) -> dict[str, argparse.Action]:
    return {a.dest: a for a in parser._actions if a.option_strings and a.dest not in ("help", "config")}


def _convert_one(path: Path, key: str, action: argparse.Action, value: Any) -> Any:
    if isinstance(value, (dict, list)) and key not in ("home", "param"):
        raise ConfigError(f"{path}: {key}: expected a single value, not {type(value).__name__}")
    if key == "home" and isinstance(value, list):
        value = ",".join(str(v) for v in value)
    if isinstance(value, bool) and action.type not in (None, bool):
        raise ConfigError(f"{path}: {key}: expected {_kind(action)}, not a boolean")
    conv = action.type
    text = str(value)
    if key.replace("-", "_") in PATH_KEYS:
        p = Path(text).expanduser()
        return p if p.is_absolute() else (path.parent / p)
    if conv is None:
        return value
    try:
        out = conv(text)
    except (argparse.ArgumentTypeError, ValueError, TypeError) as exc:
        raise ConfigError(f"{path}: {key}: {exc}") from None
    if action.choices is not None and out not in action.choices:
        raise ConfigError(f"{path}: {key}: {out!r} is not one of {', '.join(map(str, action.choices))}")
    return out


def _kind(action: argparse.Action) -> str:
    t = action.type
    return {int: "an integer", float: "a number"}.get(t, "a string")  # type: ignore[arg-type]


def _convert(path: Path, key: str, action: argparse.Action, value: Any) -> Any:
    if isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction)):
        if not isinstance(value, bool):
            raise ConfigError(f"{path}: {key}: expected true or false, not {value!r}")
        return value if isinstance(action, argparse._StoreTrueAction) else not value
    if isinstance(action, argparse._AppendAction):
        if key == "param" and isinstance(value, dict):
            value = [f"{k}={v}" for k, v in value.items()]
        items = value if isinstance(value, list) else [value]
        return [_convert_one(path, key, action, v) for v in items]
    return _convert_one(path, key, action, value)


def apply_config(parser: argparse.ArgumentParser, args: argparse.Namespace,
                 argv: list[str]) -> argparse.Namespace:
    """Fill ``args`` (parsed by ``parser``, the subcommand's parser) from ``args.config``: each
    key whose option was not given on the command line. Raises ConfigError."""
    path = Path(args.config).expanduser()
    table = load_toml(path)
    actions = _actions(parser)
    given = _given_dests(parser, argv)
    for group in parser._mutually_exclusive_groups:
        dests = {a.dest for a in group._group_actions}
        in_file = [k for k in table if k.replace("-", "_") in dests]
        if len(in_file) > 1:
            raise ConfigError(f"{path}: {' and '.join(in_file)} cannot be combined")
        if dests & given:
            given |= dests
    for raw_key, value in table.items():
        key = raw_key.replace("-", "_")
        action = actions.get(key)
        if action is None:
            names = [d.replace("_", "-") for d in actions]
            close = difflib.get_close_matches(raw_key.replace("_", "-"), names, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            cmd = parser.prog.split()[-1]
            raise ConfigError(f"{path}: unknown option {raw_key!r} for 'fcu-emu {cmd}'{hint}")
        if key in given:
            continue
        setattr(args, key, _convert(path, raw_key, action, value))
    return args


def _given_dests(parser: argparse.ArgumentParser, argv: list[str]) -> set[str]:
    """Destinations of the options that appear in ``argv`` (long, abbreviated or ``--x=v``)."""
    by_flag: dict[str, str] = {}
    for a in parser._actions:
        for flag in a.option_strings:
            by_flag[flag] = a.dest
    out = set()
    for arg in argv:
        if not arg.startswith("-"):
            continue
        flag = arg.split("=", 1)[0]
        if flag in by_flag:
            out.add(by_flag[flag])
            continue
        matches = {d for f, d in by_flag.items() if f.startswith(flag) and flag.startswith("--")}
        if len(matches) == 1:
            out |= matches
    return out


def subparser(parser: argparse.ArgumentParser, name: str) -> argparse.ArgumentParser:
    """The parser of subcommand ``name`` of ``parser``."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction) and name in action.choices:
            return action.choices[name]
    raise KeyError(name)
