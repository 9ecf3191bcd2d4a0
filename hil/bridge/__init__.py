"""External simulator over PX4's simulator MAVLink protocol (HIL/SITL with Gazebo classic,
jMAVSim, RotorPy, AirSim or your own), replacing the built-in world.

Modules (each small, each documented):

* :mod:`hil.bridge.url` — ``--simulator tcp://HOST:4560`` (connect, PX4's role),
  ``tcpin://BIND:4560`` (listen), ``udp://BIND:PORT``; options ``lockstep``, ``timeout``.
* :mod:`hil.bridge.transport` — the non-blocking connections behind those URLs.
* :mod:`hil.bridge.protocol` — messages → topics with every frame and unit, and the
  HIL_ACTUATOR_CONTROLS channel mapping (PX4's ``SimulatorMavlink.cpp`` / ``PWMSim.cpp``).
* :mod:`hil.bridge.link` — handshake, framing, the simulator's time on the emulator's clock,
  one reply per HIL_SENSOR.
* :mod:`hil.bridge.module` — the sense/act scheduler modules, loss handling, estimation source.
* :mod:`hil.bridge.world` — the :class:`hil.startup.World` a run uses instead of the dynamics.

The lockstep clock is :class:`hil.clock.SimulatorClock`. Frames: body vectors FRD, world
vectors local NED around the first position the simulator reports; SI units on every topic.
"""

from hil.bridge.link import LinkStats, SimulatorLink
from hil.bridge.url import SimulatorURL
from hil.bridge.world import SimulatorWorld, simulator_world

__all__ = ["LinkStats", "SimulatorLink", "SimulatorURL", "SimulatorWorld", "simulator_world"]
