"""The external simulator as the run's world (:class:`hil.startup.World`).

Replaces the built-in dynamics and ground truth: sense modules = the bridge's
:class:`hil.bridge.module.SimulatorSense` and PX4 SITL's battery simulator; act module = the
bridge's :class:`hil.bridge.module.SimulatorAct`. The vehicle type comes from the airframe's
MAV_TYPE (there is no model to ask).
"""

from __future__ import annotations

from collections.abc import Callable

from hil.bridge.link import SimulatorLink
from hil.bridge.module import SimulatorAct, SimulatorSense, console
from hil.sensors.battery import BatterySimulatorModule
from hil.startup import StartContext, vehicle_type_from_params


class SimulatorWorld:
    """World of a run whose vehicle is simulated elsewhere.

    Args:
        ctx: the run's start context.
        link: the open simulator link (the world closes it).
        say: operator console for the bridge's messages.

    Attributes: those of :class:`hil.startup.World`, plus ``link``, ``sense`` and ``act``.
    """

    model = None

    def __init__(self, ctx: StartContext, link: SimulatorLink, say: Callable[[str], None] = console) -> None:
        rate = float(ctx.params["IMU_GYRO_RATEMAX"]) if "IMU_GYRO_RATEMAX" in ctx.params else 400.0
        self.link = link
        self.vehicle_type = vehicle_type_from_params(ctx.params)
        mode = "lockstep" if link.lockstep else "real time"
        self.name = f"external simulator {link.description} ({mode})"
        self.sense = SimulatorSense(ctx.bus, link, say, rate, ctx.params)
        self.act = SimulatorAct(ctx.bus, ctx.params, link, rate)
        self.battery = BatterySimulatorModule(ctx.bus, ctx.params)
        self.sense_modules = [self.sense, self.battery]
        self.act_modules = [self.act]

    def close(self) -> None:
        """Send a last disarmed reply and close the connection (idempotent)."""
        try:
            self.link.set_outputs((0.0,) * 16, False)
            self.link.send_replies()
        finally:
            self.link.close()


def simulator_world(link: SimulatorLink,
                    say: Callable[[str], None] = console) -> Callable[[StartContext], SimulatorWorld]:
    """A ``world`` factory for :class:`hil.runner.SimulatedVehicle`."""
    return lambda ctx: SimulatorWorld(ctx, link, say)
