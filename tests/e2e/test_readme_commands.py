"""Every command README.md shows is run, as written, and must not be rejected.

Collected from README.md (so a new command is tested the moment it is documented):

* every ``fcu-emu …`` line of a fenced code block (also after ``.venv/bin/`` or an ``&&`` chain),
* every inline code span that is a whole ``fcu-emu …`` command,
* every inline ``--mavlink '…'`` / ``--output '…'`` / ``--rc '…'`` example with a quoted URL
  (run as ``fcu-emu sim <that option>``),
* every ``benchmarks/*.py`` line (run with small sizes, see ``BENCH_QUICK``).

Synopsis lines with ``[optional]`` parts or ``[options]`` are not commands and are skipped.
Devices are replaced by what this machine has, and nothing else is changed: a serial or RC
device → one end of a pty pair; ``pwm+sysfs`` → a temp dir shaped like /sys/class/pwm
(``root=``); ``dronecan+socketcan://can0`` → python-can's virtual bus (no SocketCAN in this
kernel); file arguments of ``fcu-emu params`` → temp files; a ``--config FILE.toml`` → a copy
with the same substitutions and its state paths in the temp dir; ``fcu-emu service`` → its
``--root`` in the temp dir (it never writes /etc); the ``.ulg`` of ``fcu-emu plot`` → the log of a
short lockstep flight, its ``-o`` file → the temp dir. ``sim``/``bench`` runs get
``--duration`` and, unless the command sets its own links, a private ``--instance`` (claimed
with a lock file, as the ``px4_sitl`` fixture does; the benchmarks that start vehicles get one
too) so they cannot collide with other tests' ports; with ``--count`` their ``--log-dir`` (the
vehicles' ``instance_I`` run directories) is the temp dir, as is the ``-o`` of ``fcu-emu sweep``.
Hardware that cannot be faked (an I2C bus, a pigpio daemon) must fail on the hardware, with the
device named — never on the URL or an option.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from hil.testing.sitl import InstanceClaim, claim_instance
from tests.contract.fakes import make_sysfs_pwm
from tests.processes import popen

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"

# Instances for these runs (ports 14580+I, 14540+I, 18570+I), claimed with hil.testing's lock
# files so parallel workers and the px4_sitl fixture (100..199) never share one. A command that
# starts several vehicles (``sim --count N``: I..I+N-1; bench_modules: I and I + 1) gets a block.
README_FIRST_INSTANCE, README_LAST_INSTANCE = 200, 240


def instances_needed(argv: list[str]) -> int:
    """How many consecutive SITL instances the command's vehicles use."""
    if "--count" in argv:
        return int(argv[argv.index("--count") + 1])
    if argv[0].endswith("bench_lockstep.py"):  # one run (BENCH_QUICK) per airframe / estimator
        if "--airframes" in argv:
            return len(argv[argv.index("--airframes") + 1].split(","))
        return 2 if "--compare-sensors" in argv else 1
    return 2 if argv[0].endswith("bench_modules.py") else 1


def claim_block(count: int) -> list[InstanceClaim]:
    """``count`` consecutive instances in README_FIRST..LAST_INSTANCE, each claimed by its lock
    file (all or none; the first free block)."""
    for first in range(README_FIRST_INSTANCE, README_LAST_INSTANCE - count + 2):
        claims: list[InstanceClaim] = []
        for instance in range(first, first + count):
            try:
                claims.append(claim_instance(instance, instance))
            except RuntimeError:
                break
        if len(claims) == count:
            return claims
        for c in claims:
            c.release()
    raise RuntimeError(f"no {count} consecutive free instances in "
                       f"{README_FIRST_INSTANCE}..{README_LAST_INSTANCE}")

BENCH_QUICK: dict[str, list[str]] = {
    "bench_lockstep.py": ["--seconds", "0.5", "--runs", "1"],
    "bench_realtime_loop.py": ["--seconds", "1.5"],
    "bench_mavlink.py": ["--messages", "500", "--repeats", "1"],
    "bench_control.py": [],
    "bench_dynamics.py": ["--steps", "500", "--repeats", "1"],
    "bench_can.py": ["--seconds", "0.2"],
    "bench_rc.py": ["--frames", "500", "--repeats", "1"],
    "bench_hil.py": ["--seconds", "1", "--runs", "1"],
    "bench_logger.py": ["--seconds", "2", "--runs", "1"],
    "bench_dds.py": ["--seconds", "1"],
    "bench_modules.py": ["--seconds", "0.5"],
    "bench_wake.py": ["--seconds", "0.3"],
    "soak.py": ["--quick"],
    "bench_signing.py": ["--frames", "500", "--repeats", "1"],
    "bench_sweep.py": ["--jobs", "2", "--max-workers", "2", "--no-ray"],
}
"""Small sizes per benchmark script; a script the README lists must have an entry here."""

HARDWARE_ONLY = {
    "pca9685+i2c://": "/dev/i2c-",
    "pigpio://": "pigpio",
}
"""URL prefix → what the error must name when the hardware is absent."""

SUBCOMMANDS = ("sim", "bench", "params", "plot", "service", "sweep")
_FENCE = re.compile(r"```[a-z]*\n(.*?)```", re.S)
_INLINE = re.compile(r"`([^`\n]+)`")
_OPTION_EXAMPLE = re.compile(r"^--(mavlink|output|rc) '[^']+'$")


def readme_commands(text: str) -> list[list[str]]:
    """The commands of ``text`` (README markdown) as argv lists (program first)."""
    found: list[str] = []
    blocks = _FENCE.findall(text)
    for block in blocks:
        for line in block.splitlines():
            line = line.split(" #", 1)[0].strip()
            part = line.split("&&")[-1].strip()
            part = part.removeprefix(".venv/bin/python ").removeprefix(".venv/bin/")
            if part.startswith("fcu-emu ") or part.startswith("benchmarks/"):
                found.append(part)
    outside = _FENCE.sub("", text)
    for span in _INLINE.findall(outside):
        span = span.strip()
        if span.startswith("fcu-emu ") and len(span.split()) > 2:
            found.append(span)
        elif _OPTION_EXAMPLE.match(span):
            found.append(f"fcu-emu sim {span}")
    out: list[list[str]] = []
    for cmd in found:
        if "[" in cmd or re.search(r"\b[A-Z]{3,}\b", cmd.split("#")[0].replace("NAME=VALUE", "")):
            continue  # a synopsis: placeholders, not a command
        argv = shlex.split(cmd)
        if argv[0] == "fcu-emu" and (len(argv) < 2 or argv[1] not in SUBCOMMANDS):
            continue  # program output quoted in the README (the start banner), not a command
        if argv not in out:
            out.append(argv)
    return out


COMMANDS = readme_commands(README.read_text())


def test_the_readme_shows_commands_and_the_serial_ones_are_among_them():
    flat = [" ".join(c) for c in COMMANDS]
    assert any(c.startswith("fcu-emu sim") for c in flat), flat
    assert any("serial:///dev/ttyAMA0?baud=921600" in c for c in flat), flat
    assert any("serial:///dev/ttyUSB0?baud=57600&mode=radio" in c for c in flat), flat


class Devices:
    """Stand-ins for the devices a command names, alive for one test."""

    def __init__(self, tmp: Path) -> None:
        self.tmp = tmp
        self._fds: list[int] = []
        self.sysfs = tmp / "sys"
        make_sysfs_pwm(self.sysfs, precreate=4)
        make_sysfs_pwm(self.sysfs, chip="pwmchip2", precreate=4)

    def pty(self) -> str:
        master, slave = os.openpty()
        self._fds += [master, slave]
        return os.ttyname(slave)

    def substitute(self, argv: list[str]) -> list[str]:
        out = []
        for arg in argv:
            arg = re.sub(r"(serial|sbus|crsf)://(/dev/[A-Za-z0-9_/.-]+)",
                         lambda m: f"{m.group(1)}://{self.pty()}", arg)
            arg = arg.replace("dronecan+socketcan://", "dronecan+virtual://")
            if arg.startswith("pwm+sysfs://") and "root=" not in arg:
                arg += ("&" if "?" in arg else "?") + f"root={self.sysfs}"
            out.append(arg)
        return out

    def config_copy(self, path: Path) -> Path:
        """A copy of a --config TOML with devices substituted, paths made absolute against the
        original's directory and the run's state (parameters, missions, logs) in the temp dir."""
        import tomllib

        src = (ROOT / path) if not path.is_absolute() else path
        table = tomllib.loads(src.read_text())
        state = {"param-file", "param_file", "mission-file", "mission_file", "log-dir", "log_dir"}
        lines = []
        for key, value in table.items():
            if key == "param" and isinstance(value, dict):
                continue  # a table: written last
            if key in state:
                value = str(self.tmp / "state" / Path(str(value)).name)
            elif key in ("params-file", "params_file"):
                items = value if isinstance(value, list) else [value]
                value = [str((src.parent / v).resolve()) for v in items]
            elif isinstance(value, list):
                value = self.substitute([str(v) for v in value])
            elif isinstance(value, str):
                value = self.substitute([value])[0]
            lines.append(f"{key} = {_toml(value)}")
        if isinstance(table.get("param"), dict):
            lines.append("[param]")
            lines += [f"{k} = {_toml(v)}" for k, v in table["param"].items()]
        out = self.tmp / src.name
        out.write_text("\n".join(lines) + "\n")
        return out

    def close(self) -> None:
        for fd in self._fds:
            os.close(fd)


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return '"' + str(value).replace("\\", "\\\\").replace('"', '\\"') + '"'


_FLIGHT_LOG: list[Path] = []
_FLIGHT_LOG_DIR = tempfile.TemporaryDirectory(prefix="readme-log-")  # removed when pytest exits


def flight_log() -> Path:
    """The log of a short lockstep flight (made once), for the README's ``fcu-emu plot`` lines."""
    if not _FLIGHT_LOG:
        from tests.scenario.logflight import fly_and_log

        _FLIGHT_LOG.append(fly_and_log(Path(_FLIGHT_LOG_DIR.name))[1])
    return _FLIGHT_LOG[0]


def _replace_option(args: list[str], option: str, value: str) -> list[str]:
    """``args`` with ``option``'s value replaced by ``value`` (added when absent)."""
    if option in args:
        i = args.index(option) + 1
        return [*args[:i], value, *args[i + 1:]]
    return [*args, option, value]


# benchmarks that start vehicles on SITL instance ports take a private --instance too
BENCH_WITH_INSTANCE = {"soak.py", "bench_modules.py", "bench_realtime_loop.py", "bench_lockstep.py",
                       "bench_wake.py"}


def prepare(argv: list[str], devices: Devices, instance: int) -> list[str]:
    """The command line to run: devices substituted, quick sizes, ``instance`` (a claimed,
    process-safe SITL instance) for anything that opens SITL-style ports."""
    if argv[0].startswith("benchmarks/"):
        script = Path(argv[0]).name
        assert script in BENCH_QUICK, f"add quick arguments for {script} to BENCH_QUICK"
        private = script in BENCH_WITH_INSTANCE and "--instance" not in argv
        extra = ["--instance", str(instance)] if private else []
        return [sys.executable, str(ROOT / argv[0]), *argv[1:], *BENCH_QUICK[script], *extra]
    args = devices.substitute(argv[1:])
    if "--config" in args and args[0] in ("sim", "bench"):
        i = args.index("--config") + 1
        args[i] = str(devices.config_copy(Path(args[i])))
    if args[0] == "service":
        if "--root" in args:
            args[args.index("--root") + 1] = str(devices.tmp / "root")
        else:
            args += ["--root", str(devices.tmp / "root")]
    if args[0] in ("sim", "bench"):
        if "--duration" not in args:
            args += ["--duration", "0.3"]
        if "--no-sitl-links" not in args and "--instance" not in args:
            args += ["--instance", str(instance)]
        if "--count" in args:  # the vehicles' run directories (instance_I) go to the temp dir
            args = _replace_option(args, "--log-dir", str(devices.tmp / "runs"))
    elif args[0] == "sweep":  # its table and plot go to the temp dir
        args = _replace_option(args, "-o", str(devices.tmp / "results"))
    elif args[0] == "plot":
        args = [str(flight_log()) if a.endswith(".ulg") else
                str(devices.tmp / Path(a).name) if a.endswith((".png", ".html")) else a for a in args]
    elif args[0] == "params":
        files = {"OUT.params": devices.tmp / "out.params", "IN.params": devices.tmp / "in.params"}
        args = [str(files.get(a, a)) for a in args]
    return [sys.executable, "-m", "hil", *args]


@pytest.mark.parametrize("argv", COMMANDS, ids=[" ".join(c)[:90] for c in COMMANDS])
def test_readme_command_runs(tmp_path, argv):
    devices = Devices(tmp_path)
    claims = claim_block(instances_needed(argv))
    try:
        cmd = prepare(argv, devices, claims[0].instance)
        proc = popen(cmd, cwd=ROOT, env=dict(os.environ, PYTHONUNBUFFERED="1"), stdout=subprocess.PIPE,
                     stderr=subprocess.STDOUT, text=True)
        out, _ = proc.communicate(timeout=240)
    finally:
        devices.close()
        for claim in claims:
            claim.release()
    hardware = next((need for prefix, need in HARDWARE_ONLY.items() if any(prefix in a for a in argv)), None)
    if hardware is not None and proc.returncode != 0:
        assert hardware in out, f"{cmd} failed, and not on the missing hardware:\n{out}"
        for wrong in ("not a driver URL", "unknown option", "usage:"):
            assert wrong not in out, out
        return
    assert proc.returncode == 0, f"{' '.join(cmd)} exited {proc.returncode}:\n{out}"
    assert "Traceback" not in out, out
