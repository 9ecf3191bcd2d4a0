"""``--simulator`` URLs.

Grammar: ``SCHEME://HOST[:PORT][?lockstep=1|0][&timeout=S]``; without a port, PX4's
4560 + instance (``px4-rc.simulator``).

* ``tcp://HOST:PORT`` — connect to a simulator that listens (PX4's role; Gazebo classic, RotorPy,
  AirSim, jMAVSim listen on 4560 + instance). Default host 127.0.0.1.
* ``tcpin://BIND:PORT`` — listen for a simulator that connects.
* ``udp://BIND:PORT`` — bind, answer the sender (PX4 ``simulator_mavlink start -u PORT``).

Options:

* ``lockstep`` (default 1): the simulator runs in lockstep (PX4 SITL's default build), so each
  HIL_SENSOR's ``time_usec`` is the emulator's clock and every HIL_SENSOR gets exactly one
  HIL_ACTUATOR_CONTROLS, with HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP set. 0: the emulator runs in
  real time and answers each HIL_SENSOR at the end of the tick it arrived in.
* ``timeout`` (default 1.0 s, wall clock): no HIL_SENSOR for this long after the simulator
  started sending = simulator lost (PX4/Gazebo classic poll for 1000 ms).
"""

from __future__ import annotations

from dataclasses import dataclass

from drivers.url import BadDriverOption, DriverURL

SCHEMES = ("tcp", "tcpin", "udp")
DEFAULT_PORT = 4560
"""PX4's simulator port for instance 0 (``px4-rc.simulator``: 4560 + instance)."""


def _flag(text: str) -> bool:
    if text in ("1", "true", "yes", "on"):
        return True
    if text in ("0", "false", "no", "off"):
        return False
    raise ValueError("not 0 or 1")


@dataclass(frozen=True, slots=True)
class SimulatorURL:
    """A parsed ``--simulator`` value.

    Attributes:
        scheme: ``tcp`` (connect), ``tcpin`` (listen) or ``udp`` (bind, answer the sender).
        address: ``host:port`` as given.
        lockstep: the simulator's time drives the emulator (see module doc).
        timeout_s: wall seconds without HIL_SENSOR before the simulator counts as lost.
        raw: the URL as given.
    """

    scheme: str
    address: str
    lockstep: bool = True
    timeout_s: float = 1.0
    raw: str = ""

    @classmethod
    def parse(cls, url: str, instance: int = 0) -> SimulatorURL:
        """``instance``: the SITL instance (``--instance``), added to the default port.

        Raises drivers.url.BadDriverOption (a ValueError) for anything malformed."""
        try:
            parsed = DriverURL.parse(url)
        except Exception as exc:  # DriverError: not scheme://...
            raise BadDriverOption(str(exc)) from None
        if parsed.scheme not in SCHEMES:
            raise BadDriverOption(f"{url}: simulator scheme must be one of {', '.join(SCHEMES)}")
        if parsed.path not in ("", "/"):
            raise BadDriverOption(f"{url}: a simulator URL has no path")
        opts = parsed.take({"lockstep": _flag, "timeout": float})
        timeout = float(opts.get("timeout", 1.0))
        if not 0.01 <= timeout <= 3600:
            raise BadDriverOption(f"{url}: timeout must be 0.01..3600 s")
        host = parsed.host or f":{DEFAULT_PORT + instance}"
        if ":" not in host.rsplit("]", 1)[-1]:
            host = f"{host}:{DEFAULT_PORT + instance}"
        return cls(parsed.scheme, host, bool(opts.get("lockstep", True)), timeout, url)
