"""SimulatorClock on a scripted time source (no sockets), and the --simulator option checks."""

from __future__ import annotations

import pytest

from fcu.scheduler import Scheduler
from hil.bridge.cli import simulator_conflict
from hil.cli import build_parser
from hil.clock import SimulatorClock


class ScriptedSource:
    """Hands out sample times from a list; None entries are timeouts (the wall clock jumps)."""

    def __init__(self, samples: list[int | None], wall: list[float]) -> None:
        self.samples = list(samples)
        self.wall = wall
        self.timeout_s = 0.5
        self.started = False
        self.replies: list[int] = []
        self.lost: list[str | None] = []
        self.now_seen: list[int] = []

    def next_sensor(self, now_us: int, timeout_s: float) -> int | None:
        self.now_seen.append(now_us)
        if not self.samples:
            self.wall[0] += timeout_s
            return None
        t = self.samples.pop(0)
        if t is None:
            self.wall[0] += timeout_s
            return None
        self.started = True
        return max(t, now_us)

    def send_replies(self) -> int:
        self.replies.append(len(self.now_seen))
        return 1

    def mark_lost(self, why: str | None = None) -> None:
        self.lost.append(why)


class Counter:
    name = "counter"
    rate_hz = 400.0

    def __init__(self) -> None:
        self.times: list[int] = []

    def update(self, now_us: int) -> None:
        self.times.append(now_us)


def test_each_sample_runs_the_ticks_due_then_replies() -> None:
    wall = [0.0]
    src = ScriptedSource([0, 4000, 8000, 12000], wall)
    clock = SimulatorClock(src, wall=lambda: wall[0])
    sched = Scheduler(clock, 400.0)
    c = Counter()
    sched.add(c)
    sched.run_for(10_000)
    # ticks every 2.5 ms from the first sample (time 0); a tick runs once its deadline is reached
    assert c.times == [0, 2500, 5000, 7500]
    assert clock.now_us() == 8000 and not clock.fallback
    assert src.lost == []


def test_first_tick_waits_for_the_first_sample_then_falls_back_to_the_wall_clock() -> None:
    wall = [100.0]
    src = ScriptedSource([None], wall)
    clock = SimulatorClock(src, wall=lambda: wall[0])
    assert clock.now_us() == 0
    clock.sleep_until_us(0)  # first tick: waits (timeout), then runs on the wall clock
    assert clock.fallback and src.lost == []  # never started: not "lost"
    wall[0] += 0.25
    assert clock.now_us() == 250_000


def test_loss_falls_back_and_a_sample_resumes_lockstep() -> None:
    wall = [0.0]
    src = ScriptedSource([0, 4000, None], wall)
    clock = SimulatorClock(src, wall=lambda: wall[0])
    clock.sleep_until_us(0)
    clock.sleep_until_us(2500)
    assert clock.now_us() == 4000
    src.samples = [None]  # the simulator goes silent
    clock.sleep_until_us(5000)  # timeout: lost, then the wall clock carries time to 5000
    assert src.lost == [None] and clock.fallback
    assert clock.now_us() >= 5000
    here = clock.now_us()
    src.samples = [here, here + 4000]  # a reconnected simulator (mapped to the current time)
    clock.sleep_until_us(here + 1)
    assert not clock.fallback and clock.now_us() == here + 4000
    assert src.lost == [None]


def parse(*argv: str):
    return build_parser().parse_args(["sim", *argv])


def test_simulator_option_conflicts() -> None:
    assert simulator_conflict(parse("--simulator", "tcp://127.0.0.1:4560")) is None
    assert "--vehicle" in simulator_conflict(parse("--simulator", "tcp://h:1", "--vehicle", "x"))
    assert "--no-sim" in simulator_conflict(parse("--simulator", "tcp://h:1", "--no-sim"))
    assert "lockstep" in simulator_conflict(parse("--simulator", "tcp://h:1", "--lockstep"))
    assert simulator_conflict(parse("--simulator", "tcp://h:1?lockstep=0", "--speed", "2")) is None
    assert "real outputs" in simulator_conflict(
        parse("--simulator", "tcp://h:1", "--output", "dronecan+socketcan://can0"))
    with pytest.raises(ValueError):
        simulator_conflict(parse("--simulator", "serial:///dev/ttyS0"))
