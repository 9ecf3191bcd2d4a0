"""``fcu-emu sim --dds [OPTIONS]`` / ``--zenoh [OPTIONS]``: the command-line side of the ROS 2
interface (used by :mod:`hil.cli`).

``--dds`` takes ``domain=N&namespace=NS`` (both optional): the DDS domain (default the
UXRCE_DDS_DOM_ID parameter, which ``domain=`` also sets) and the topic namespace (default as
PX4 SITL: ``$PX4_UXRCE_DDS_NS``, else ``px4_<instance>`` for ``--instance`` > 0, else none).
``--zenoh`` takes ``domain=N&namespace=NS&listen=ENDPOINT&connect=ENDPOINT`` (default: a peer
listening on ``tcp/127.0.0.1:7447``, no multicast scouting). Neither imports its library until
it is used: without the ``ros2`` extra, the options fail with a clear message and the rest of
fcu-emu is unaffected.
"""

from __future__ import annotations

import argparse
import os
from typing import Any
from urllib.parse import parse_qsl

from fcu.dds.bridge import UxrceDdsBridge
from fcu.dds.topics import default_namespace

DDS_HELP = ("serve PX4's uXRCE-DDS topics (/fmu/in/*, /fmu/out/*) on DDS (Cyclone DDS) as the "
            "Micro XRCE-DDS agent does, for ROS 2 nodes: optional domain=N&namespace=NS; discovery "
            "stays on this machine unless CYCLONEDDS_URI is set (needs fcu-emu[ros2])")
ZENOH_HELP = ("serve the same topics over Zenoh with rmw_zenoh's keys (as PX4's zenoh module): optional "
              "domain=N&namespace=NS&listen=tcp/127.0.0.1:7447&connect=ENDPOINT (needs fcu-emu[ros2])")

_MISSING = "{opt} needs the optional ROS 2 dependencies: pip install 'fcu-emu[ros2]' ({exc})"


def add_ros2_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--dds", nargs="?", const="", default=None, metavar="OPTIONS", help=DDS_HELP)
    p.add_argument("--zenoh", nargs="?", const="", default=None, metavar="OPTIONS", help=ZENOH_HELP)


def _options(text: str, allowed: tuple[str, ...], opt: str) -> dict[str, str]:
    items = dict(parse_qsl(text.lstrip("?"), keep_blank_values=True))
    unknown = sorted(set(items) - set(allowed))
    if unknown:
        raise ValueError(f"{opt}: unknown option(s) {', '.join(unknown)} (known: {', '.join(allowed)})")
    return items


class Ros2Interface:
    """The ROS 2 transports of a run as one scheduler module (``uxrce_dds_client``).

    Built before the vehicle (it goes into ``extra_modules``: after the world's act modules,
    before mavlink_tx, so /fmu/out carries this tick's state and /fmu/in samples are on the bus
    for the next tick), then :meth:`bind` to the vehicle once it exists.
    """

    name = "uxrce_dds_client"
    rate_hz = 400.0

    def __init__(self, transports: list[Any]) -> None:
        self.transports = transports
        self.bridges: list[UxrceDdsBridge] = []

    @property
    def modules(self) -> list[Any]:
        return [self] if self.transports else []

    def bind(self, vehicle: Any) -> None:
        commander = getattr(vehicle, "commander", None)
        core = getattr(commander, "core", None)
        flags = (lambda: core.checks.flags) if core is not None else None
        self.bridges = [UxrceDdsBridge(vehicle.bus, vehicle.params, tr, failsafe_flags=flags)
                        for tr in self.transports]

    def update(self, now_us: int) -> None:
        for bridge in self.bridges:
            bridge.update(now_us)

    def summary(self) -> list[str]:
        """One line per transport: samples in and out and what was counted as bad input."""
        out = []
        for b in self.bridges:
            st, ts = b.stats, b.transport.stats
            out.append(f"{b.transport.description.split(',')[0]}: {st.received} samples in "
                       f"({st.malformed} malformed, {st.nan_samples} with NaN, {st.zero_timestamps} "
                       f"stamped 0, {st.future_timestamps} in the future, {ts.dropped} dropped), "
                       f"{ts.written} out; {ts.wrong_type_writers} writers of another type")
        return out

    def close(self) -> None:
        for tr in self.transports:
            tr.close()


def open_ros2(args: argparse.Namespace, params: Any) -> Ros2Interface:
    """Open what ``--dds`` / ``--zenoh`` ask for (an empty interface when neither is given).
    Raises ValueError for bad options, RuntimeError without the ros2 extra, OSError."""
    transports: list[Any] = []
    instance = int(getattr(args, "instance", 0) or 0)
    try:
        dds = getattr(args, "dds", None)
        if dds is not None:
            o = _options(dds, ("domain", "namespace"), "--dds")
            if "domain" in o:
                params.set("UXRCE_DDS_DOM_ID", int(o["domain"]))
            ns = o["namespace"] if "namespace" in o else default_namespace(
                instance, os.environ.get("PX4_UXRCE_DDS_NS"))
            try:
                from drivers.dds.cyclone import CycloneTransport
            except ImportError as exc:
                raise RuntimeError(_MISSING.format(opt="--dds", exc=exc)) from None
            transports.append(CycloneTransport(int(params["UXRCE_DDS_DOM_ID"]), ns))
        zen = getattr(args, "zenoh", None)
        if zen is not None:
            o = _options(zen, ("domain", "namespace", "listen", "connect"), "--zenoh")
            ns = o["namespace"] if "namespace" in o else default_namespace(
                instance, os.environ.get("PX4_UXRCE_DDS_NS"))
            try:
                from drivers.dds.zenoh import ZenohTransport
            except ImportError as exc:
                raise RuntimeError(_MISSING.format(opt="--zenoh", exc=exc)) from None
            default_listen = [] if o.get("connect") else ["tcp/127.0.0.1:7447"]
            listen = [o["listen"]] if o.get("listen") else default_listen
            connect = [o["connect"]] if o.get("connect") else []
            transports.append(ZenohTransport(int(o.get("domain", 0)), ns, listen=listen, connect=connect))
    except BaseException:
        for tr in transports:
            tr.close()
        raise
    return Ros2Interface(transports)
