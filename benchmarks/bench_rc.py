"""RC input throughput: frames/s parsed (SBUS, CRSF) and µs per tick of the RC modules.

Run: ``.venv/bin/python benchmarks/bench_rc.py [--frames N] [--repeats R]``

Rows:
* ``SbusParser.feed`` / ``CrsfParser.feed``: frames/s for a stream of valid frames fed in
  64-byte chunks, and with ~30 % random garbage between frames (resynchronisation cost).
* module rows: µs per call of RcInputModule (virtual twin, incl. encoding), RcUpdateModule and
  ManualControlModule on the lockstep scheduler (400 Hz ticks, modules at their own rates), with
  the sticks changing every 20 ms; and the sum per 400 Hz tick.
"""

from __future__ import annotations

import argparse
import random
import statistics
import time

from drivers.rc import crsf, sbus
from drivers.rc.base import RcInputModule
from drivers.rc.virtual import VirtualCrsfInput, VirtualSbusInput
from fcu.bus import Bus
from fcu.params import Parameters, param_float, param_int
from fcu.rc.modules import ManualControlModule, RcUpdateModule
from fcu.rc.params import PARAMS
from fcu.scheduler import Scheduler
from hil.clock import LockstepClock


def _stream(frames: list[bytes], garbage: bool, seed: int = 1) -> bytes:
    rng = random.Random(seed)
    out = bytearray()
    for f in frames:
        if garbage:
            out += bytes(rng.randrange(256) for _ in range(len(f) // 3))
        out += f
    return bytes(out)


def _parse_rate(parser_cls, data: bytes, n_frames: int, repeats: int) -> tuple[float, int]:
    rates = []
    got = 0
    for _ in range(repeats):
        p = parser_cls()
        t0 = time.perf_counter()
        got = 0
        for i in range(0, len(data), 64):
            got += len(p.feed(data[i:i + 64]))
        rates.append(n_frames / (time.perf_counter() - t0))
    return statistics.median(rates), got


def _module_cost(receiver, ticks: int) -> dict[str, float]:
    p = Parameters(PARAMS + (param_int("COM_RC_IN_MODE", 3, 0, 8), param_float("COM_RC_LOSS_T", 0.5),
                             param_float("COM_RC_STICK_OV", 30.0)))
    for k, v in {"RC_CHAN_CNT": 8, "RC_MAP_ROLL": 1, "RC_MAP_PITCH": 2, "RC_MAP_THROTTLE": 3,
                 "RC_MAP_YAW": 4}.items():
        p.set(k, v)
    bus = Bus()
    sched = Scheduler(LockstepClock(), tick_hz=400.0)
    mods = [RcInputModule(bus, receiver), RcUpdateModule(bus, p), ManualControlModule(bus, p)]
    cost = {m.name: 0.0 for m in mods}
    calls = {m.name: 0 for m in mods}
    for m in mods:
        def timed(now_us: int, _m=m, _update=m.update) -> None:
            t0 = time.perf_counter()
            _update(now_us)
            cost[_m.name] += time.perf_counter() - t0
            calls[_m.name] += 1
        m.update = timed  # type: ignore[method-assign]
        sched.add(m)
    rng = random.Random(2)
    for k in range(ticks):
        if k % 8 == 0:
            receiver.set_channels([1500 + rng.randrange(-200, 200) for _ in range(4)])
        sched.run_tick()
    out = {f"{m.name} ({m.rate_hz:.0f} Hz)": cost[m.name] / max(calls[m.name], 1) * 1e6 for m in mods}
    out["all three, per 400 Hz tick"] = sum(cost.values()) / ticks * 1e6
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    rng = random.Random(0)
    sb = [sbus.encode_frame([rng.randrange(172, 1812) for _ in range(16)]) for _ in range(args.frames)]
    cr = [crsf.encode_channels([rng.randrange(172, 1812) for _ in range(16)]) for _ in range(args.frames)]
    print(f"{'row':44s} {'frames/s':>12s} {'decoded':>8s}")
    rows = (("SbusParser.feed", sbus.SbusParser, sb), ("CrsfParser.feed", crsf.CrsfParser, cr))
    for name, cls, frames in rows:
        for garbage in (False, True):
            rate, got = _parse_rate(cls, _stream(frames, garbage), len(frames), args.repeats)
            label = f"{name}{' + 30% garbage' if garbage else ''}"
            print(f"{label:44s} {rate:12,.0f} {got:8d}")
    print(f"\n{'module (lockstep, 4000 ticks)':44s} {'us/call':>12s}")
    for label, rx in (("SBUS twin", VirtualSbusInput()), ("CRSF twin", VirtualCrsfInput())):
        for name, us in _module_cost(rx, 4000).items():
            print(f"{label + ': ' + name:44s} {us:12.1f}")


if __name__ == "__main__":
    main()
