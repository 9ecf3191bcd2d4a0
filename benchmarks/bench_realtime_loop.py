"""The real-time 400 Hz loop of ``fcu-emu sim``: rate error, lateness, CPU, setpoint → frame latency.

Runs the whole simulated vehicle (every module, PX4 SITL's two MAVLink links streaming to
127.0.0.1 ports nobody reads, a ``virtual://`` PWM output with its stall-watchdog thread as a
real output has) on a :class:`hil.clock.RealTimeClock`, driven by a companion in another
process on a third, API link (``--client inloop`` runs it as a module of the loop instead, as
before issue 11, and then its pymavlink parsing counts in the CPU figure; ``--links sitl``
puts the companion on SITL's onboard link, which then streams to it, as a MAVSDK client of
``fcu-emu sim`` has it: two links in all), and prints:

* tick rate achieved vs 400 Hz (rate error),
* lateness of each tick (wake time − absolute deadline): p50 / p99 / p99.9 / max, overruns,
* CPU of the process (``os.times``: user + system of every thread, the companion excluded) as a
  share of one core, the loop thread's own share, and the context switches the process had to
  take (involuntary = preempted: a loaded machine),
* setpoint → frame latency: from the companion's ``sendto`` (CLOCK_MONOTONIC, shared by both
  processes) to the output's write in the tick that handled the setpoint, p50 / p99 / max,
  split at the moment the receiver handled it (waiting for the tick / the rest of the tick).

``--setpoint position`` (default): hover at 3 m in Offboard on 20 Hz position setpoints (the CPU
reference; mc_pos_control uses a setpoint on its own 100 Hz ticks, so the frame of the handling
tick shows the receive path, not the position loop). ``--setpoint rates``: armed on the ground in
Offboard on 50 Hz body-rate setpoints whose thrust alternates 0.20 / 0.24 (below take-off;
COM_DISARM_PRFLT 0), which the 400 Hz chain rate control → allocator → output turns into the
frame of the same tick; the run checks that frame's mean motor value moved with the thrust.

    .venv/bin/python benchmarks/bench_realtime_loop.py [--seconds 20] [--spin-us 200] [--fifo]
    .venv/bin/python benchmarks/bench_realtime_loop.py --setpoint rates --seconds 20
    .venv/bin/python benchmarks/bench_realtime_loop.py --ab 3 --seconds 10 [--baseline DIR]
    .venv/bin/python benchmarks/bench_realtime_loop.py --alternate --seconds 60 [--segment 2] [--fifo]

``--fifo`` tries SCHED_FIFO priority 50 (needs root or CAP_SYS_NICE) and falls back with a note.
``--spin-us N`` fixes the clock's spin margin (default: adaptive); ``--before`` runs the loop as
it was before issue 11 (200 µs fixed margin, default 50 µs timer slack, in-loop client).
``--ab N`` runs N alternating before/after pairs as separate processes (so a busy machine
affects both alike) and prints each run and the medians; "before" is ``--before``, or, with
``--baseline DIR``, this script run on the code of another checkout (``git archive COMMIT | tar
-x -C DIR``), which must have the same benchmark options' modules (any tree since issue 11).
``FCU_EMU_TREE=DIR`` makes a single run import the code from DIR. ``--python EXE`` runs the
"before" side on another interpreter (same code unless ``--baseline`` too): the CPython build
matters here, e.g. Debian's ``/usr/bin/python3.11`` against a pyenv build without PGO/LTO.
``--alternate`` compares the
clock's spin policies (:data:`SPIN_POLICIES`) inside one process instead, switching every
``--segment`` s, which the machine's drift cannot bias.
"""

from __future__ import annotations

import argparse
import ctypes
import multiprocessing
import os
import resource
import socket
import statistics
import subprocess
import sys
import sysconfig
import threading
import time
from array import array
from pathlib import Path

TREE = os.environ.get("FCU_EMU_TREE") or str(Path(__file__).resolve().parents[1])
sys.path.insert(0, TREE)

from drivers.output.virtual import VirtualOutput  # noqa: E402
from fcu.mavlink import open_link  # noqa: E402
from fcu.mavlink.endpoint import EndpointConfig  # noqa: E402
from hil.clock import RealTimeClock  # noqa: E402
from hil.runner import SimulatedVehicle, VehicleConfig, build_parameters  # noqa: E402
from tests.scenario.harness import Client  # noqa: E402

WARM_UP_S = 2.0
"""Not measured: start-up, Offboard at 1 s, arming at 1.1 s (or half of a shorter run)."""
RATES_THRUST = (0.20, 0.24)
"""``--setpoint rates``: the thrust of even / odd setpoints (below what lifts the SIH quad)."""


class SetpointFeeder:
    """A 20 Hz companion: streams a hover setpoint into the vehicle's API link."""

    name = "bench_feeder"
    rate_hz = 20.0

    def __init__(self, client: Client) -> None:
        self.client = client
        mav = client.mav
        self.sp = mav.set_position_target_local_ned_encode(0, 1, 1, 1, 3576, 0, 0, -3, 0, 0, 0, 0, 0, 0, 0, 0)
        self.n = 0

    def update(self, now_us: int) -> None:
        mav = self.client.mav
        self.client.send(self.sp)
        if self.n == 20:
            self.client.send(mav.command_long_encode(1, 1, 176, 0, 1, 6, 0, 0, 0, 0, 0))
        if self.n == 22:
            self.client.send(mav.command_long_encode(1, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0))
        self.client.poll()
        self.n += 1


def companion(port: int, stop, mode: str, conn) -> None:
    """The companion in its own process (SCHED_OTHER). ``position``: 20 Hz hover setpoints;
    ``rates``: 50 Hz body-rate setpoints (thrust alternating :data:`RATES_THRUST`); each sent at
    a random phase of the 400 Hz tick; Offboard after 1 s, arm 0.1 s later. Setpoint k carries k
    in ``time_boot_ms``; its send time (monotonic ns) goes back over ``conn`` at the end. What
    the vehicle sends is drained unparsed."""
    import random

    from pymavlink.dialects.v20 import common as mavlink2

    if os.sched_getscheduler(0) != os.SCHED_OTHER:  # --fifo is for the vehicle, not its companion
        os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
    rng = random.Random(1)
    mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setblocking(False)
    target = ("127.0.0.1", port)
    sent = array("q")
    rate_hz = 50 if mode == "rates" else 20

    def send(msg) -> None:
        sock.sendto(msg.pack(mav), target)
        mav.seq = (mav.seq + 1) & 0xFF

    send(mav.heartbeat_encode(18, 8, 0, 0, 0, 4))
    n = 0
    t = time.monotonic()
    while not stop.is_set():
        if mode == "rates":
            msg = mav.set_attitude_target_encode(n, 1, 1, 0b10000000, [1.0, 0.0, 0.0, 0.0], 0, 0, 0,
                                                 RATES_THRUST[n & 1])
        else:
            msg = mav.set_position_target_local_ned_encode(n, 1, 1, 1, 3576, 0, 0, -3, 0, 0, 0, 0, 0, 0, 0, 0)
        data = msg.pack(mav)
        mav.seq = (mav.seq + 1) & 0xFF
        sent.append(time.monotonic_ns())
        sock.sendto(data, target)
        if n == rate_hz:
            send(mav.command_long_encode(1, 1, 176, 0, 1, 6, 0, 0, 0, 0, 0))
        if n == rate_hz + rate_hz // 10:
            send(mav.command_long_encode(1, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0))
        if n % rate_hz == 0:
            send(mav.heartbeat_encode(18, 8, 0, 0, 0, 4))
        while True:
            try:
                sock.recv(65535)
            except BlockingIOError:
                break
        n += 1
        t += 1.0 / rate_hz
        time.sleep(max(0.0, t + rng.random() * 0.0025 - time.monotonic()))  # any phase of the tick
    sock.close()
    conn.send_bytes(sent.tobytes())
    conn.close()


class StampedOutput(VirtualOutput):
    """A ``virtual://`` PWM output (stall watchdog included) that records, for every frame,
    the tick it was written in, when (monotonic ns) and the mean of motor channels 1-4."""

    def __init__(self, tick_of) -> None:
        super().__init__(name="bench-pwm", groups=("PWM_MAIN",), history=1)
        self.tick_of = tick_of
        self.loop_thread = threading.get_ident()
        self.ticks = array("q")
        self.ns = array("q")
        self.mean = array("d")

    def _write(self, values, cmd) -> None:
        tick = self.tick_of()
        if tick >= 0 and threading.get_ident() == self.loop_thread:  # not the watchdog's writes
            v = values["PWM_MAIN"]
            self.ticks.append(tick)
            self.ns.append(time.monotonic_ns())
            self.mean.append((v[0] + v[1] + v[2] + v[3]) / 4)


class HandledSetpoints:
    """Wraps the receiver's handler of the companion's setpoint message: records (k, tick,
    monotonic ns) for each one handled."""

    def __init__(self, receiver, msg_type: str, tick_of) -> None:
        self.inner = receiver._handlers[msg_type]
        self.tick_of = tick_of
        self.k = array("q")
        self.ticks = array("q")
        self.ns = array("q")
        receiver.add_handler(msg_type, self)

    def __call__(self, link, msg, now_us: int) -> None:
        self.inner(link, msg, now_us)
        self.k.append(msg.time_boot_ms)
        self.ticks.append(self.tick_of())
        self.ns.append(time.monotonic_ns())


def setpoint_latency(sent_ns: array, handled: HandledSetpoints, out: StampedOutput, mode: str,
                     skip_ns: int) -> dict[str, float]:
    """Per setpoint handled after ``skip_ns`` (monotonic): wire → handled, handled → frame and
    wire → frame in µs; for ``rates``, how many frames moved with the setpoint's thrust."""
    frame_of = {t: i for i, t in enumerate(out.ticks)}
    wire_frame, wire_rx, rx_frame = [], [], []
    carried = checked = 0
    for k, tick, rx_ns in zip(handled.k, handled.ticks, handled.ns, strict=True):
        i = frame_of.get(tick)
        if k >= len(sent_ns) or i is None or sent_ns[k] < skip_ns:
            continue
        t0 = sent_ns[k]
        wire_frame.append((out.ns[i] - t0) / 1e3)
        wire_rx.append((rx_ns - t0) / 1e3)
        rx_frame.append((out.ns[i] - rx_ns) / 1e3)
        if mode == "rates" and i > 0:
            checked += 1
            step = out.mean[i] - out.mean[i - 1]
            carried += (step > 0) == bool(k & 1) and step != 0
    if not wire_frame:
        return {}
    return {"n": len(wire_frame), "p50": pct(wire_frame, 50), "p99": pct(wire_frame, 99),
            "max": max(wire_frame), "rx_p50": pct(wire_rx, 50), "rx_p99": pct(wire_rx, 99),
            "tick_p50": pct(rx_frame, 50), "tick_p99": pct(rx_frame, 99),
            "carried": carried, "checked": checked}


def pct(values: list[int], p: float) -> float:
    s = sorted(values)
    return s[min(len(s) - 1, int(p / 100 * len(s)))]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--spin-us", type=int, default=None)
    ap.add_argument("--fifo", action="store_true")
    ap.add_argument("--instance", type=int, default=30)
    ap.add_argument("--client", choices=("process", "inloop"), default="process")
    ap.add_argument("--setpoint", choices=("position", "rates"), default="position")
    ap.add_argument("--links", choices=("sitl+api", "sitl"), default="sitl+api",
                    help="sitl: the companion talks to SITL's onboard link (as MAVSDK with fcu-emu "
                         "sim), no third link")
    ap.add_argument("--before", action="store_true", help="the loop as before issue 11")
    ap.add_argument("--ab", type=int, default=0, metavar="N", help="N before/after pairs")
    ap.add_argument("--python", type=Path, default=None, metavar="EXE",
                    help="--ab: the 'before' side runs this interpreter (a CPython of the same minor "
                         "version: it imports this one's site-packages), e.g. the distribution's python3")
    ap.add_argument("--alternate", action="store_true",
                    help="the clock's spin policies in turn on one running loop (see alternate())")
    ap.add_argument("--segment", type=float, default=2.0, help="--alternate: seconds per policy and round")
    ap.add_argument("--baseline", type=Path, default=None, metavar="DIR",
                    help="--ab: the 'before' side is this script on the code in DIR")
    args = ap.parse_args()
    if args.seconds <= 1.0:
        ap.error("--seconds must be more than 1 (the first 2 s, or half of the run, are warm-up)")
    if args.ab:
        return ab(args)
    if args.before:
        args.spin_us, args.client = 200, "inloop"
    if args.client == "inloop" and args.setpoint != "position":
        ap.error("--client inloop flies the position hover only")
    if args.fifo:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(50))
            print("SCHED_FIFO 50")
        except PermissionError as exc:
            print(f"SCHED_FIFO not permitted ({exc}); running SCHED_OTHER")

    sitl = EndpointConfig.sitl(args.instance).open()
    if args.links == "sitl":
        api = sitl[1]
        links = sitl
    else:
        api = open_link("udp://127.0.0.1:0", "onboard")
        links = [api, *sitl]
    clock = RealTimeClock(spin_us=args.spin_us)
    if args.before:
        ctypes.CDLL(None).prctl(29, ctypes.c_ulong(50_000), 0, 0, 0)  # the kernel's default slack
    client = proc = stop = recv_end = None
    if args.client == "inloop":
        client = Client(api.transport.local_address)
        extra = [SetpointFeeder(client)]
    else:
        ctx = multiprocessing.get_context("fork")
        stop = ctx.Event()
        recv_end, send_end = ctx.Pipe(duplex=False)
        proc = ctx.Process(target=companion, args=(api.transport.local_address[1], stop, args.setpoint,
                                                   send_end), daemon=True)
        proc.start()
        send_end.close()
        extra = []
    params = {f"PWM_MAIN_FUNC{i}": 100 + i for i in range(1, 5)}
    if args.setpoint == "rates":
        params["COM_DISARM_PRFLT"] = 0.0
    config = VehicleConfig(params=params)
    built = build_parameters(config)
    stats_ref = []
    out = StampedOutput(lambda: stats_ref[0].ticks if stats_ref else -1)
    out.start()
    vehicle = SimulatedVehicle(clock, config, links=links, extra_modules=extra, outputs=[out], params=built)
    stats = vehicle.scheduler.stats
    stats_ref.append(stats)
    msg_type = "SET_ATTITUDE_TARGET" if args.setpoint == "rates" else "SET_POSITION_TARGET_LOCAL_NED"
    handled = HandledSetpoints(vehicle.mavlink.receiver, msg_type, lambda: stats.ticks)
    vehicle.scheduler.record_lateness = True
    warm = min(WARM_UP_S, args.seconds / 2)
    vehicle.run_for(warm)  # start-up, Offboard, arming: not measured
    if args.alternate:
        alternate(vehicle, clock, args)
        vehicle.close()
        if proc is not None:
            stop.set()
            proc.join(5)
        return
    skip_ns = time.monotonic_ns()
    ticks0, over0, lat0 = stats.ticks, stats.overruns, len(stats.lateness_us)
    wall0, t0, thread0 = time.monotonic(), os.times(), time.thread_time()
    ru0 = resource.getrusage(resource.RUSAGE_SELF)
    vehicle.run_for(args.seconds - warm)
    wall, t1, thread = time.monotonic() - wall0, os.times(), time.thread_time() - thread0
    ru1 = resource.getrusage(resource.RUSAGE_SELF)
    user, system = t1.user - t0.user, t1.system - t0.system
    cpu = user + system
    late = stats.lateness_us[lat0:]
    ticks, overruns = stats.ticks - ticks0, stats.overruns - over0
    rate = ticks / wall
    z = vehicle.local_position.z
    armed = vehicle.status.armed
    vehicle.close()
    sent = array("q")
    if client is not None:
        client.close()
    if proc is not None:
        stop.set()
        if recv_end.poll(10):
            sent.frombytes(recv_end.recv_bytes())
        proc.join(5)
    lat = setpoint_latency(sent, handled, out, args.setpoint, skip_ns) if sent else {}
    margin = (f"{args.spin_us} us" if args.spin_us is not None
              else f"adaptive (ended at {clock.spin_ns // 1000} us)")
    label = "before issue 11" if args.before else f"client {args.client}"
    label += (", links: SITL's two, the companion on the onboard one" if args.links == "sitl"
              else ", links: SITL's two + the companion's API link")
    policy = os.sched_getscheduler(0)
    sched = "SCHED_FIFO" if policy == os.SCHED_FIFO else f"SCHED_OTHER nice {os.nice(0)}"
    print(f"real-time loop, full stack, {args.seconds:g} s ({args.seconds - warm:g} s measured), {sched}, "
          f"spin margin {margin}, {label}, {args.setpoint} setpoints; load average "
          f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs; code from {TREE}:")
    print(f"  tick rate {rate:.1f} Hz (target 400; error {100 * (rate - 400) / 400:+.2f} %)")
    print(f"  lateness p50 {statistics.median(late):.0f} us, p99 {pct(late, 99):.0f} us, "
          f"p99.9 {pct(late, 99.9):.0f} us, max {max(late)} us; overruns {overruns} of {ticks} ticks")
    print(f"  CPU {100 * cpu / wall:.1f} % of one core, {1e6 * cpu / ticks:.0f} us per tick run (user "
          f"{100 * user / wall:.1f} %, system "
          f"{100 * system / wall:.1f} %; loop thread {100 * thread / wall:.1f} %); context switches "
          f"{(ru1.ru_nvcsw - ru0.ru_nvcsw) / wall:.0f}/s voluntary, "
          f"{(ru1.ru_nivcsw - ru0.ru_nivcsw) / wall:.0f}/s preempted")
    if lat:
        carried = (f"; frame moved with the thrust in {lat['carried']}/{lat['checked']}"
                   if args.setpoint == "rates" else "")
        print(f"  setpoint -> frame p50 {lat['p50'] / 1e3:.2f} ms, p99 {lat['p99'] / 1e3:.2f} ms, max "
              f"{lat['max'] / 1e3:.2f} ms over {lat['n']} setpoints (wire -> handled p50 "
              f"{lat['rx_p50'] / 1e3:.2f} / p99 {lat['rx_p99'] / 1e3:.2f} ms, handled -> frame p50 "
              f"{lat['tick_p50'] / 1e3:.2f} / p99 {lat['tick_p99'] / 1e3:.2f} ms){carried}")
    print(f"  armed {armed}, z = {z:.2f} m")
    print(f"RESULT cpu={100 * cpu / wall:.2f} cpu_tick={1e6 * cpu / ticks:.1f} p99={pct(late, 99):.0f} "
          f"p50={statistics.median(late):.0f} "
          f"max={max(late)} overruns={overruns} ticks={ticks} "
          f"sp_p50={lat.get('p50', float('nan')):.0f} sp_p99={lat.get('p99', float('nan')):.0f}")


SPIN_POLICIES = {
    "adaptive": "the default: adaptive margin, no spinning when the p99 target is out of reach",
    "adaptive-nolimit": "adaptive margin spending its budget even then (the clock before this rule)",
    "off": "no spinning: sleep to the deadline",
    "fixed200": "a fixed 200 us margin (the clock before issue 11)",
}


def set_spin_policy(clock: RealTimeClock, name: str, limit_ns: int) -> None:
    """Switch the running clock to one of :data:`SPIN_POLICIES` (``limit_ns``: the adaptive
    policy's p99 limit)."""
    clock.adaptive = name.startswith("adaptive")
    clock.limit_ns = None if name == "adaptive-nolimit" else limit_ns
    clock._late.clear()
    clock._n = 0
    clock.spin_ns = {"off": 0, "fixed200": 200_000}.get(name, RealTimeClock.SPIN_MAX_US * 1000)


def alternate(vehicle, clock: RealTimeClock, args: argparse.Namespace) -> None:
    """``--alternate``: the spin policies in turn on the running loop, ``--segment`` s each (after
    0.5 s to settle the margin), the order rotating every round; per policy the medians of the
    segments' process CPU (``os.times``) and lateness. One process, minutes apart at most: the
    machine's drift (its co-load changes the loop's cost by a factor of two here) hits every
    policy alike."""
    names = list(SPIN_POLICIES)
    stats = vehicle.scheduler.stats
    rows: dict[str, list[tuple[float, int, int, int, float]]] = {n: [] for n in names}
    measured = args.seconds - min(WARM_UP_S, args.seconds / 2)
    rounds = max(1, int(measured / (len(names) * (args.segment + 0.5))))
    limit_ns = clock.limit_ns
    for r in range(rounds):
        for name in names[r % len(names):] + names[:r % len(names)]:
            set_spin_policy(clock, name, limit_ns)
            vehicle.run_for(0.5)
            lat0, over0 = len(stats.lateness_us), stats.overruns
            w0, t0 = time.monotonic(), os.times()
            vehicle.run_for(args.segment)
            wall, t1 = time.monotonic() - w0, os.times()
            late = stats.lateness_us[lat0:]
            cpu = 100 * (t1.user - t0.user + t1.system - t0.system) / wall
            rows[name].append((cpu, pct(late, 99), pct(late, 50), stats.overruns - over0,
                               clock.spin_ns / 1000))
    policy = os.sched_getscheduler(0)
    sched = "SCHED_FIFO" if policy == os.SCHED_FIFO else f"SCHED_OTHER nice {os.nice(0)}"
    print(f"spin policies alternating in one process, {rounds} rounds of {args.segment:g} s each, {sched}, "
          f"{args.setpoint} setpoints; load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs:")
    for name, vals in rows.items():
        cpus = [v[0] for v in vals]
        margins = ", ".join(f"{v[4]:.0f}" for v in vals)
        print(f"  {name:17s} CPU {statistics.median(cpus):5.2f} % of one core (min {min(cpus):.2f}, max "
              f"{max(cpus):.2f}); lateness p99 {statistics.median(v[1] for v in vals):.0f} us, p50 "
              f"{statistics.median(v[2] for v in vals):.0f} us; overruns {sum(v[3] for v in vals)}; "
              f"margin at the end of each segment {margins} us  ({SPIN_POLICIES[name]})")
        print(f"ALT {name} cpu={statistics.median(cpus):.2f} p99={statistics.median(v[1] for v in vals):.0f}")


def ab(args: argparse.Namespace) -> None:
    """Alternate before/after runs in fresh processes; print every run and the medians."""
    runs: dict[str, list[dict[str, float]]] = {"before": [], "after": []}
    keys = ("cpu", "cpu_tick", "p50", "p99", "max", "overruns", "sp_p50", "sp_p99")
    for i in range(args.ab):
        for name in ("before", "after") if i % 2 == 0 else ("after", "before"):
            cmd = [sys.executable, __file__, "--seconds", str(args.seconds), "--instance", str(args.instance),
                   "--setpoint", args.setpoint, "--links", args.links]
            env = dict(os.environ)
            env.pop("FCU_EMU_TREE", None)
            if name == "before":
                if args.python is not None:
                    cmd[0] = str(args.python)
                    site = sysconfig.get_paths()["purelib"]
                    env["PYTHONPATH"] = os.pathsep.join(filter(None, (site, env.get("PYTHONPATH"))))
                if args.baseline is not None:
                    env["FCU_EMU_TREE"] = str(args.baseline.resolve())
                elif args.python is None:
                    cmd.append("--before")
            if args.fifo:
                cmd.append("--fifo")
            done = subprocess.run(cmd, capture_output=True, text=True, timeout=args.seconds * 4 + 60, env=env)
            line = next((x for x in done.stdout.splitlines() if x.startswith("RESULT ")), "")
            if not line:
                print(f"  {name} run {i + 1} failed:\n{done.stdout}{done.stderr}", flush=True)
            vals = {k: float(v) for k, v in (kv.split("=") for kv in line.split()[1:])}
            runs[name].append(vals)
            nan = float("nan")
            print(f"  {name:6s} run {i + 1}: CPU {vals.get('cpu', nan):5.1f} % "
                  f"({vals.get('cpu_tick', nan):3.0f} us/tick)  lateness p50 "
                  f"{vals.get('p50', nan):4.0f} p99 {vals.get('p99', nan):5.0f} "
                  f"max {vals.get('max', nan):6.0f} us  "
                  f"overruns {vals.get('overruns', nan):.0f}/{vals.get('ticks', nan):.0f}  setpoint->frame "
                  f"p50 {vals.get('sp_p50', nan) / 1e3:.2f} p99 {vals.get('sp_p99', nan) / 1e3:.2f} ms  "
                  f"load {os.getloadavg()[0]:.2f}", flush=True)
    before = " ".join(str(x) for x in (args.python, args.baseline) if x is not None) or "--before"
    label = {"before": f"before ({before})", "after": f"after ({sys.executable})"}
    for name, vals in runs.items():
        good = [v for v in vals if "cpu" in v]
        if good:
            med = {k: statistics.median(v.get(k, float("nan")) for v in good) for k in keys}
            print(f"{label[name]} median of {len(good)} runs of {args.seconds:g} s: CPU {med['cpu']:.1f} % "
                  f"of one core ({med['cpu_tick']:.0f} us per tick run), lateness p50 {med['p50']:.0f} / p99 "
                  f"{med['p99']:.0f} / max "
                  f"{med['max']:.0f} us, "
                  f"overruns {med['overruns']:.0f}, setpoint->frame p50 {med['sp_p50'] / 1e3:.2f} / p99 "
                  f"{med['sp_p99'] / 1e3:.2f} ms")


if __name__ == "__main__":
    main()
