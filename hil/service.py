"""``fcu-emu service install|uninstall``: a systemd unit for a test FCU left running on a Pi,
and the sd_notify side of it inside the running process.

The unit (``<root>/etc/systemd/system/<name>.service``):

* ``Type=notify``: the process says READY=1 once its links and outputs are open, pings the
  watchdog (``WatchdogSec``) from the control loop itself (:class:`SystemdNotifier`, a 4 Hz
  module: a stalled loop stops the pings and systemd restarts the service), STOPPING=1 on
  the way out;
* ``Restart=on-failure``; output goes to the journal (``journalctl -u fcu-emu``);
* ``BindsTo=``/``After=`` the CAN interfaces' device units
  (``sys-subsystem-net-devices-can0.device``) so the service stops when the interface goes
  away and starts after it appears;
* ``--rt-priority N``: ``CPUSchedulingPolicy=fifo`` / ``CPUSchedulingPriority=N``, memory
  locking allowed (``LimitMEMLOCK=infinity``), the process also asks itself
  (``--rt-priority`` is passed on) so the start banner shows what it got.

The notify protocol is a datagram with ``KEY=VALUE`` lines to the unix socket named by
``NOTIFY_SOCKET`` (a leading ``@`` is the abstract namespace); without that variable every
call is a no-op.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import socket
import sys
import time
from pathlib import Path
from urllib.parse import urlsplit

from hil.config_file import ConfigError, load_toml

UNIT_DIR = Path("etc/systemd/system")
DEFAULT_NAME = "fcu-emu"
_IFACE = re.compile(r"^[A-Za-z0-9_.-]{1,15}$")


class SystemdNotifier:
    """sd_notify over ``NOTIFY_SOCKET``; also a scheduler module that pings the watchdog.

    Args:
        environ: where to read NOTIFY_SOCKET / WATCHDOG_USEC (default ``os.environ``).
        wall: a monotonic clock in seconds (the watchdog is about wall time).
    """

    name = "systemd_notify"
    rate_hz = 4.0

    def __init__(self, environ=None, wall=time.monotonic) -> None:
        env = os.environ if environ is None else environ
        addr = env.get("NOTIFY_SOCKET", "")
        self.address: str | bytes | None = None
        if addr.startswith("@"):
            self.address = "\0" + addr[1:]
        elif addr.startswith("/"):
            self.address = addr
        try:
            usec = int(env.get("WATCHDOG_USEC", "0"))
        except ValueError:
            usec = 0
        pid = env.get("WATCHDOG_PID")
        if pid and pid.isdigit() and int(pid) != os.getpid():
            usec = 0
        self.watchdog_s = usec / 1e6
        self._wall = wall
        self._next_ping = 0.0
        self._sock: socket.socket | None = None
        self.sent: list[str] = []
        self.errors = 0

    @property
    def enabled(self) -> bool:
        return self.address is not None

    def notify(self, text: str) -> bool:
        """Send one notification (e.g. ``"READY=1"``); False if there is no socket or it failed."""
        if self.address is None:
            return False
        try:
            if self._sock is None:
                self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM | socket.SOCK_CLOEXEC)
            self._sock.sendto(text.encode(), self.address)
        except OSError:
            self.errors += 1
            return False
        self.sent.append(text)
        if len(self.sent) > 64:
            del self.sent[:32]
        return True

    def ready(self, status: str = "") -> bool:
        return self.notify("READY=1" + (f"\nSTATUS={status}" if status else ""))

    def stopping(self) -> bool:
        return self.notify("STOPPING=1")

    def update(self, now_us: int) -> None:
        """Ping the watchdog at twice its rate (wall clock), from the loop."""
        if self.watchdog_s <= 0 or self.address is None:
            return
        t = self._wall()
        if t >= self._next_ping:
            self._next_ping = t + self.watchdog_s / 2
            self.notify("WATCHDOG=1")

    def close(self) -> None:
        if self._sock is not None:
            self._sock.close()
            self._sock = None


def can_interfaces(config: dict) -> list[str]:
    """The SocketCAN interfaces a config file's ``output`` URLs use (``dronecan+socketcan://can0``)."""
    urls = config.get("output", [])
    urls = [urls] if isinstance(urls, str) else urls
    out: list[str] = []
    for url in urls:
        parts = urlsplit(str(url))
        if parts.scheme.endswith("+socketcan") and parts.netloc and parts.netloc not in out:
            out.append(parts.netloc)
    return out


def device_unit(iface: str) -> str:
    """systemd's device unit of a network interface."""
    return f"sys-subsystem-net-devices-{iface}.device"


def render_unit(exec_start: list[str], *, description: str, working_dir: Path, can: list[str],
                rt_priority: int | None = None, cpu: str | None = None, watchdog_s: int = 5,
                user: str | None = None) -> str:
    """The unit file's text."""
    after = ["network-online.target", *(device_unit(i) for i in can)]
    lines = ["[Unit]", f"Description={description}", "Documentation=https://docs.px4.io/",
             f"After={' '.join(after)}", "Wants=network-online.target"]
    if can:
        lines.append(f"BindsTo={' '.join(device_unit(i) for i in can)}")
    lines += ["StartLimitIntervalSec=60", "StartLimitBurst=10", "",
              "[Service]", "Type=notify", "NotifyAccess=main",
              f"ExecStart={shlex.join(exec_start)}",
              f"WorkingDirectory={working_dir}", "Restart=on-failure", "RestartSec=2",
              f"WatchdogSec={watchdog_s}", "KillSignal=SIGTERM", "TimeoutStopSec=10",
              "StandardOutput=journal", "StandardError=journal", "SyslogIdentifier=fcu-emu",
              "Environment=PYTHONUNBUFFERED=1"]
    if user:
        lines.append(f"User={user}")
    if rt_priority is not None:
        lines += ["CPUSchedulingPolicy=fifo", f"CPUSchedulingPriority={rt_priority}",
                  "LimitRTPRIO=99", "LimitMEMLOCK=infinity"]
        if user:
            lines.append("AmbientCapabilities=CAP_SYS_NICE CAP_IPC_LOCK")
    if cpu:
        lines.append(f"CPUAffinity={cpu.replace(',', ' ')}")
    lines += ["", "[Install]", "WantedBy=multi-user.target", ""]
    return "\n".join(lines)


def add_service_subcommand(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = subparsers.add_parser("service", help="install/uninstall a systemd unit (a Pi left running)",
                              description="Write or remove a systemd unit that runs 'fcu-emu bench|sim "
                              "--config FILE' at boot, restarts it on failure, and watches it.")
    sub = p.add_subparsers(dest="service_command", required=True)
    ins = sub.add_parser("install", help="write the unit file")
    ins.add_argument("--config", type=Path, required=True, metavar="FILE.toml",
                     help="the configuration the service runs with (every sim/bench option as a key)")
    ins.add_argument("--mode", choices=("bench", "sim"), default="bench",
                     help="run 'fcu-emu bench' (default) or 'fcu-emu sim'")
    for sp in (ins,):
        sp.add_argument("--name", default=DEFAULT_NAME, help="unit name (default fcu-emu)")
        sp.add_argument("--root", type=Path, default=Path("/"), metavar="DIR",
                        help="file system root to install into (default /; a temp dir for a dry run)")
    ins.add_argument("--rt-priority", type=int, default=None, metavar="N",
                     help="SCHED_FIFO priority 1..99 (CPUSchedulingPolicy=fifo)")
    ins.add_argument("--cpu", default=None, metavar="N", help="CPU(s) to pin to (CPUAffinity)")
    ins.add_argument("--can", action="append", default=None, metavar="IFACE",
                     help="CAN interface the service needs (BindsTo=); default: from the config's outputs")
    ins.add_argument("--watchdog-sec", type=int, default=5, metavar="S", help="WatchdogSec (default 5)")
    ins.add_argument("--user", default=None, help="run as this user (default root)")
    un = sub.add_parser("uninstall", help="remove the unit file")
    un.add_argument("--name", default=DEFAULT_NAME, help="unit name (default fcu-emu)")
    un.add_argument("--root", type=Path, default=Path("/"), metavar="DIR",
                    help="file system root the unit was installed into (default /)")
    p.set_defaults(func=run_service)
    return p


def _say(text: str, err: bool = False) -> None:
    print(text, file=sys.stderr if err else sys.stdout, flush=True)


def unit_path(root: Path, name: str) -> Path:
    return root / UNIT_DIR / f"{name}.service"


def run_service(args: argparse.Namespace) -> int:
    if not re.fullmatch(r"[A-Za-z0-9_.@-]+", args.name):
        _say(f"fcu-emu service: bad unit name {args.name!r}", err=True)
        return 2
    path = unit_path(args.root, args.name)
    if args.service_command == "uninstall":
        if not path.exists():
            _say(f"fcu-emu service: {path} is not installed")
            return 0
        path.unlink()
        _say(f"removed {path}")
        if args.root == Path("/"):
            _say(f"now: sudo systemctl disable --now {args.name} && sudo systemctl daemon-reload")
        return 0
    config = args.config.expanduser().resolve()
    try:
        table = load_toml(config)
    except ConfigError as exc:
        _say(f"fcu-emu service: {exc}", err=True)
        return 2
    can = args.can if args.can is not None else can_interfaces(table)
    bad = [i for i in can if not _IFACE.match(i)]
    if bad:
        _say(f"fcu-emu service: bad interface name {bad[0]!r}", err=True)
        return 2
    if args.rt_priority is not None and not 1 <= args.rt_priority <= 99:
        _say("fcu-emu service: --rt-priority must be 1..99", err=True)
        return 2
    if args.watchdog_sec < 1:
        _say("fcu-emu service: --watchdog-sec must be >= 1", err=True)
        return 2
    exec_start = [sys.executable, "-m", "hil", args.mode, "--config", str(config)]
    if args.rt_priority is not None:
        exec_start += ["--rt-priority", str(args.rt_priority)]
    if args.cpu:
        exec_start += ["--cpu", str(args.cpu)]
    text = render_unit(exec_start, description=f"fcu-emu PX4 emulator ({args.mode}, {config.name})",
                       working_dir=config.parent, can=can, rt_priority=args.rt_priority, cpu=args.cpu,
                       watchdog_s=args.watchdog_sec, user=args.user)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    except OSError as exc:
        _say(f"fcu-emu service: cannot write {path}: {exc.strerror or exc}"
             + (" (run with sudo, or --root DIR)" if isinstance(exc, PermissionError) else ""), err=True)
        return 2
    _say(f"wrote {path}")
    for iface in can:
        _say(f"  needs CAN interface {iface} ({device_unit(iface)}); bring it up at boot, e.g. "
             f"'ip link set {iface} up type can bitrate 1000000'")
    if args.root == Path("/"):
        _say(f"now: sudo systemctl daemon-reload && sudo systemctl enable --now {args.name}; "
             f"logs: journalctl -u {args.name} -f")
    return 0
