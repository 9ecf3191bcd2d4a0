"""``fcu-emu sim --simulator URL``: the command-line side of the bridge (used by :mod:`hil.cli`)."""

from __future__ import annotations

import argparse

from drivers.output.registry import is_real_output_url
from hil.bridge.link import SimulatorLink
from hil.bridge.url import SimulatorURL
from hil.clock import RealTimeClock, SimulatorClock

HELP = ("fly against an external simulator over PX4's simulator MAVLink protocol instead of the "
        "built-in dynamics: tcp://HOST[:PORT] (default port 4560 + --instance) connects to one "
        "that listens (Gazebo classic, RotorPy, AirSim), tcpin://0.0.0.0:4560 listens, "
        "udp://0.0.0.0:PORT binds; ?lockstep=0 for a simulator not in lockstep, ?timeout=S "
        "(default 1) before it counts as lost")


def add_simulator_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--simulator", default=None, metavar="URL", help=HELP)


def simulator_conflict(args: argparse.Namespace) -> str | None:
    """Why ``--simulator`` cannot run with the other options (None = it can)."""
    if getattr(args, "no_sim", False) or getattr(args, "vehicle", None):
        return "--simulator replaces the built-in dynamics: it cannot be combined with --no-sim or --vehicle"
    url = SimulatorURL.parse(args.simulator, args.instance)
    if url.lockstep and (args.lockstep or args.speed != 1.0):
        return ("--simulator in lockstep runs on the simulator's time: drop --lockstep/--speed "
                "(or add ?lockstep=0 to the URL for a real-time simulator)")
    real = [u for u in args.output if is_real_output_url(u)]
    if url.lockstep and real:
        return (f"real outputs run in real time only: a lockstep simulator would drive {', '.join(real)} "
                "at simulated time (add ?lockstep=0)")
    return None


def open_simulator(args: argparse.Namespace) -> tuple[SimulatorLink, SimulatorClock | RealTimeClock]:
    """The simulator link and the run's clock (:class:`SimulatorClock` in lockstep, else real
    time at ``--speed``). Raises BadDriverOption (ValueError) / OSError."""
    url = SimulatorURL.parse(args.simulator, args.instance)
    link = SimulatorLink(url)
    clock = SimulatorClock(link) if url.lockstep else RealTimeClock(speed=args.speed)
    return link, clock
