"""RotorPy as the external simulator, an independent peer: take off to 3 m, hover, land, disarm.

RotorPy 3.0.0 (PyPI ``rotorpy``) ships a PX4 SITL interface, ``rotorpy.vehicles.px4_multirotor.
PX4Multirotor``: it listens with pymavlink on ``tcpin:…:4560`` as Gazebo classic does, waits for
the autopilot's HEARTBEAT, and per step sends HIL_STATE_QUATERNION + HIL_SENSOR (accel/gyro only:
no GPS, mag or baro, so the emulator flies on ground truth) and, in lockstep, waits up to 10 ms
for HIL_ACTUATOR_CONTROLS, taking ``controls[0:4] × rotor_speed_max`` as rotor speeds. Its
``px4_sihsim_quadx_params`` preset matches PX4 airframe 10040 (1 kg, thrust 5·c² N per rotor, so
THR_MDL_FAC 1 and a relative hover thrust of 0.49). The simulator runs unmodified in its own
process, stepping 4 ms (PX4 SITL's 250 Hz IMU rate, so 1 or 2 emulator ticks of 2.5 ms per step);
this test is the companion computer (pymavlink over UDP) and compares RotorPy's own altitude
with the emulator's LOCAL_POSITION_NED.
"""

from __future__ import annotations

import math
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from tests.processes import popen

pytestmark = pytest.mark.e2e
ROOT = Path(__file__).resolve().parents[2]

ROTORPY_SIM = r"""
import sys
import numpy as np
from rotorpy.vehicles.px4_multirotor import PX4Multirotor
from rotorpy.vehicles.px4_sihsim_quadx_params import quad_params

port, t_end, dt = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
np.random.seed(0)
print("ROTORPY listening", flush=True)
# RK45 instead of PX4Multirotor's default Radau: the same model, 5x less CPU per step
vehicle = PX4Multirotor(quad_params, mavlink_url=f"tcpin:127.0.0.1:{port}", lockstep=True,
                        integrator_kwargs={"method": "RK45"})
state = {k: np.array(v, dtype=float) for k, v in vehicle.initial_state.items()}
idle = {"cmd_motor_speeds": np.zeros(4)}
k = 0
while vehicle.t < t_end:
    state = vehicle.step(state, idle, dt)
    k += 1
    if k % 40 == 0:
        x = state["x"]
        print(f"STATE {vehicle.t:.4f} {x[0]:.4f} {x[1]:.4f} {x[2]:.4f}", flush=True)
print("ROTORPY done", flush=True)
"""


def free_port(kind=socket.SOCK_STREAM) -> int:
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Gcs:
    """A pymavlink companion on a UDP socket; the emulator's link sends to it."""

    def __init__(self) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.05)
        self.port = self.sock.getsockname()[1]
        self.mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
        self.mav.robust_parsing = True
        self.peer: tuple[str, int] | None = None
        self.latest: dict[str, object] = {}
        self.texts: list[str] = []
        self.acks: list = []
        self.next_hb = 0.0

    def poll(self) -> None:
        now = time.monotonic()
        if self.peer is not None and now >= self.next_hb:
            self.next_hb = now + 0.5
            self.send(self.mav.heartbeat_encode(6, 8, 0, 0, 0, 4))
        while True:
            try:
                data, addr = self.sock.recvfrom(65535)
            except (TimeoutError, BlockingIOError):
                return
            self.peer = addr
            for m in self.mav.parse_buffer(data) or []:
                kind = m.get_type()
                self.latest[kind] = m
                if kind == "STATUSTEXT":
                    self.texts.append(m.text)
                elif kind == "COMMAND_ACK":
                    self.acks.append(m)

    def send(self, msg) -> None:
        assert self.peer is not None
        self.sock.sendto(msg.pack(self.mav), self.peer)

    def command(self, cmd: int, *params: float) -> None:
        p = list(params) + [math.nan] * (7 - len(params))
        self.send(self.mav.command_long_encode(1, 1, cmd, 0, *p))

    def wait(self, what: str, predicate, timeout: float, procs=(), outputs=()) -> None:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            self.poll()
            for p in procs:
                if p.poll() is not None:
                    tails = "\n".join("".join(lines[-15:]) for lines in outputs)
                    pytest.fail(f"a process exited ({p.returncode}) while waiting for {what}:\n{tails}")
            if predicate():
                return
        ext = self.latest.get("EXTENDED_SYS_STATE")
        pytest.fail(f"timed out waiting for {what}: up {self.up_m:.3f} m, armed {self.armed}, landed_state "
                    f"{getattr(ext, 'landed_state', None)}; last texts: {self.texts[-8:]}")

    @property
    def armed(self) -> bool:
        hb = self.latest.get("HEARTBEAT")
        return bool(hb is not None and hb.base_mode & 128)

    @property
    def up_m(self) -> float:
        lp = self.latest.get("LOCAL_POSITION_NED")
        return -lp.z if lp is not None else math.nan


def rotorpy_up(lines: list[str]) -> tuple[float, float]:
    """(t, up) of the last STATE line RotorPy printed."""
    for line in reversed(lines):
        if line.startswith("STATE "):
            _, t, _x, _y, z = line.split()
            return float(t), float(z)
    return math.nan, math.nan


def test_rotorpy_takeoff_hover_land() -> None:
    sim_port = free_port()
    gcs = Gcs()
    rotorpy = popen([sys.executable, "-u", "-c", ROTORPY_SIM, str(sim_port), "120", "0.004"], cwd=ROOT,
                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    rp_lines: list[str] = []
    threading.Thread(target=lambda: rp_lines.extend(iter(rotorpy.stdout.readline, "")), daemon=True).start()
    emu = None
    try:
        end = time.monotonic() + 60
        while not any("listening" in line for line in rp_lines):
            assert rotorpy.poll() is None and time.monotonic() < end, f"RotorPy did not start: {rp_lines}"
            time.sleep(0.05)
        time.sleep(0.3)  # pymavlink's tcpin binds inside the constructor
        emu = popen([sys.executable, "-m", "hil", "sim", "--airframe", "10040", "--no-sitl-links",
                     "--simulator", f"tcp://127.0.0.1:{sim_port}",
                     "--mavlink", f"udp://127.0.0.1:0?remote=127.0.0.1:{gcs.port}",
                     "--param", "THR_MDL_FAC=1", "--param", "MPC_THR_HOVER=0.49",
                     "--param", "MIS_TAKEOFF_ALT=3", "--param", "COM_DISARM_LAND=-1"],
                    cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        emu_lines: list[str] = []
        threading.Thread(target=lambda: emu_lines.extend(iter(emu.stdout.readline, "")), daemon=True).start()
        procs, outs = (rotorpy, emu), (emu_lines, rp_lines)
        t_start = time.monotonic()
        gcs.wait("the emulator's telemetry", lambda: "LOCAL_POSITION_NED" in gcs.latest, 60, procs, outs)
        deadline = time.monotonic() + 60
        while not gcs.armed:  # arming is refused until the estimate has settled
            assert time.monotonic() < deadline, f"could not arm: {gcs.texts[-8:]}"
            gcs.command(400, 1.0)
            t_cmd = time.monotonic()
            while time.monotonic() - t_cmd < 0.5 and not gcs.armed:
                gcs.poll()
        assert any("Estimation: ground truth (HIL_STATE_QUATERNION" in line for line in emu_lines), emu_lines
        gcs.command(22, math.nan, 0, 0, math.nan, math.nan, math.nan, math.nan)
        gcs.wait("3 m", lambda: gcs.up_m > 2.85, 120, procs, outs)
        # hover: RotorPy's own altitude and the emulator's agree, and it holds 3 m
        hover: list[tuple[float, float]] = []
        t_hover = time.monotonic()
        while time.monotonic() - t_hover < 6.0:
            gcs.poll()
            hover.append((gcs.up_m, rotorpy_up(rp_lines)[1]))
            time.sleep(0.05)
        settled = hover[len(hover) // 2:]
        emu_up = [e for e, _ in settled]
        assert all(2.6 < e < 3.4 for e in emu_up), emu_up
        assert max(abs(e - r) for e, r in settled) < 0.2, settled  # both sides' altitude agree
        t_rp, up_rp = rotorpy_up(rp_lines)
        print(f"hover: emulator {min(emu_up):.3f}..{max(emu_up):.3f} m, RotorPy {up_rp:.3f} m "
              f"at t={t_rp:.2f} s, {time.monotonic() - t_start:.1f} s wall since start")
        gcs.command(21)  # MAV_CMD_NAV_LAND
        gcs.wait("landing", lambda: gcs.up_m < 0.15 and
                 getattr(gcs.latest.get("EXTENDED_SYS_STATE"), "landed_state", 0) == 1, 120, procs, outs)
        assert abs(rotorpy_up(rp_lines)[1]) < 0.15
        gcs.command(400, 0.0)
        gcs.wait("disarm", lambda: not gcs.armed, 20, procs, outs)
        print("".join(emu_lines[-20:]))
    finally:
        for p in (emu, rotorpy):
            if p is not None and p.poll() is None:
                p.terminate()
                try:
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    p.kill()
