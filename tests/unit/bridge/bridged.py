"""A vehicle whose world is a :class:`FakeSimulator`, for the bridge scenario tests."""

from __future__ import annotations

import select

from fcu.mavlink import open_link
from hil.bridge import SimulatorLink, SimulatorURL, simulator_world
from hil.clock import SimulatorClock
from hil.runner import SimulatedVehicle, VehicleConfig
from tests.scenario.harness import Client, join_statustexts
from tests.unit.bridge.fake_simulator import FakeSimulator

NAN = float("nan")
DT = 4000


class Bridged:
    """A vehicle whose world is a FakeSimulator, plus a MAVLink client on a UDP link."""

    def __init__(self, role: str = "tcp", timeout: float = 3.0, params: dict | None = None) -> None:
        # a generous timeout: a loaded CI machine must not make a slow step look like a loss
        if role == "tcp":
            self.sim = FakeSimulator.listen(dt_us=DT)
            url = f"tcp://127.0.0.1:{self.sim.port}"
        else:
            url = f"{role}://127.0.0.1:0"
        self.link = SimulatorLink(SimulatorURL.parse(f"{url}?timeout={timeout}"))
        if role == "tcpin":
            self.sim = FakeSimulator.connect(self.link.connection.local_address[1], dt_us=DT)
        elif role == "udp":
            self.sim = FakeSimulator.udp(self.link.connection.local_address[1], dt_us=DT)
        self.said: list[str] = []
        self.mlink = open_link("udp://127.0.0.1:0", "onboard")
        self.clock = SimulatorClock(self.link)
        self.vehicle = SimulatedVehicle(self.clock, VehicleConfig(params=params or {}), links=[self.mlink],
                                        world=simulator_world(self.link, self.said.append))
        self.client = Client(self.mlink.transport.local_address)
        self.client.send(self.client.mav.heartbeat_encode(6, 8, 0, 0, 0, 4))

    def command(self, command: int, *params: float) -> None:
        """From the simulator thread: send COMMAND_LONG and wait until the vehicle's socket has it."""
        p = list(params) + [NAN] * (7 - len(params))
        self.client.send(self.client.mav.command_long_encode(1, 1, command, 0, *p))
        select.select([self.mlink.transport], [], [], 2.0)

    def run(self, script, max_s: float = 120.0) -> None:
        self.sim.start(script)
        self.vehicle.run_for(max_s, until=self.sim.done.is_set)
        self.sim.join()
        self.client.poll()

    def statustexts(self) -> list[str]:
        return [t for _, t in join_statustexts(self.client.of_type("STATUSTEXT"))]

    def close(self) -> None:
        self.vehicle.close()
        self.client.close()
        self.sim.close()


def make_bridged():
    """Generator for a pytest fixture: yields ``make(*args, **kw) -> Bridged``, closes them all."""
    made: list[Bridged] = []

    def make(*args, **kw) -> Bridged:
        b = Bridged(*args, **kw)
        made.append(b)
        return b

    yield make
    for b in made:
        b.close()


def at_rest(sim: FakeSimulator, steps: int, gps_every: int = 25, on_step=None) -> None:
    """``steps`` simulator steps at rest: HIL_STATE_QUATERNION each step, HIL_GPS at 10 Hz."""
    for i in range(steps):
        t = sim.t_us + sim.dt_us
        extra = [sim.hil_state(t)]
        if gps_every and i % gps_every == 0:
            extra.append(sim.hil_gps(t))
        if on_step is not None:
            on_step(i)
        sim.step(*extra)


MAV_CMD_ARM = 400
MAV_CMD_TAKEOFF = 22
