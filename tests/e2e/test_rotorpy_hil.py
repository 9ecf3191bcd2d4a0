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

The second test keeps RotorPy's physics (``Multirotor``) and IMU model but drives them from a
small simulator loop written here that sends everything PX4's protocol carries for a quad:
HIL_SENSOR with accel, gyro, mag (the Earth field at home rotated into FRD) and baro (ISA
pressure of the altitude), HIL_GPS at 10 Hz and HIL_STATE_QUATERNION; it waits for every reply
(no 10 ms give-up). The emulator then estimates from the sensor topics (IMU + mag attitude,
GPS + baro position), the path the built-in world's sensor models use.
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

from fcu.estimator.geomag import SITL_HOME_FIELD
from tests.processes import popen

pytestmark = pytest.mark.e2e
ROOT = Path(__file__).resolve().parents[2]
STALL_S = 120.0
"""Hang guard (wall s): the simulated time stopped (or never started) for this long. Every other
deadline of the flight is in simulated time: in lockstep a loaded machine slows the simulator
and the emulator together, and a deadline in wall time would fail a flight that is only slow."""
SIM_TIMEOUT_S = 30.0
"""The bridge's ``timeout`` (wall s without HIL_SENSOR before the simulator counts as lost): a
Python simulator stepping scipy's solver on a loaded machine can be silent for over a second
(the default) between two steps. Loss detection itself: tests/scenario/test_hil_bridge*.py."""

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


ROTORPY_SENSOR_SIM = r"""
import math, select, socket, sys
import numpy as np
from pymavlink.dialects.v20 import common as mavlink2
from scipy.spatial.transform import Rotation
from rotorpy.sensors.imu import Imu
from rotorpy.vehicles.multirotor import Multirotor
from rotorpy.vehicles.px4_sihsim_quadx_params import quad_params

port, t_end, dt = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
mag_ned = np.array([float(v) for v in sys.argv[4].split(",")])
LAT0, LON0, ALT0, R_E = 47.397742, 8.545594, 488.0, 6378137.0
ENU_TO_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
FRD_TO_FLU = np.diag([1.0, -1.0, -1.0])  # also FLU -> FRD
np.random.seed(0)
srv = socket.create_server(("127.0.0.1", port))
print("ROTORPY listening", flush=True)
conn, _ = srv.accept()
conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
mav = mavlink2.MAVLink(None, 1, 51)
mav.robust_parsing = True
pending = []

def receive(kind, timeout):
    end = __import__("time").monotonic() + timeout
    while True:
        for i, m in enumerate(pending):
            if m.get_type() == kind:
                return pending.pop(i)
        left = end - __import__("time").monotonic()
        if left <= 0 or not select.select([conn], [], [], left)[0]:
            raise SystemExit(f"no {kind} from the autopilot")
        data = conn.recv(65536)
        if not data:
            raise SystemExit("autopilot closed the connection")
        pending.extend(m for m in mav.parse_buffer(data) or [] if m.get_type() != "BAD_DATA")

receive("HEARTBEAT", 30)
state = {"x": np.zeros(3), "v": np.zeros(3), "q": np.array([0.0, 0.0, 0.0, 1.0]), "w": np.zeros(3),
         "wind": np.zeros(3), "rotor_speeds": np.zeros(4)}
vehicle = Multirotor(quad_params, initial_state=state, control_abstraction="cmd_motor_speeds", aero=True,
                     enable_ground=True, integrator_kwargs={"method": "RK45"})
imu = Imu()
control = {"cmd_motor_speeds": np.zeros(4)}
t, k = 0.0, 0
while t < t_end:
    statedot = vehicle.statedot(state, control, dt)
    r_ned_frd = ENU_TO_NED @ Rotation.from_quat(state["q"]).as_matrix() @ FRD_TO_FLU
    qx, qy, qz, qw = Rotation.from_matrix(r_ned_frd).as_quat()
    meas = imu.measurement(state, statedot, with_noise=True)
    acc, gyr = FRD_TO_FLU @ meas["accel"], FRD_TO_FLU @ meas["gyro"]
    mag = r_ned_frd.T @ mag_ned
    e, n, u = state["x"]
    ve, vn, vu = state["v"]
    alt = ALT0 + u
    lat = round((LAT0 + math.degrees(n / R_E)) * 1e7)
    lon = round((LON0 + math.degrees(e / (R_E * math.cos(math.radians(LAT0))))) * 1e7)
    t_us = round(t * 1e6)
    w_frd = FRD_TO_FLU @ state["w"]
    out = mav.hil_state_quaternion_encode(t_us, [qw, qx, qy, qz], *w_frd, lat, lon, round(alt * 1000),
                                          round(vn * 100), round(ve * 100), round(-vu * 100), 0, 0,
                                          0, 0, -1000).pack(mav)
    if k % 25 == 0:  # 10 Hz GPS
        cog = round(math.degrees(math.atan2(ve, vn)) % 360 * 100) if math.hypot(vn, ve) > 0.2 else 65535
        speed = round(math.hypot(vn, ve) * 100)
        out += mav.hil_gps_encode(t_us, 3, lat, lon, round(alt * 1000), 30, 40, speed, round(vn * 100),
                                  round(ve * 100), round(-vu * 100), cog, 12, 0, 0).pack(mav)
    pressure = 101325.0 * (1.0 - 2.25577e-5 * alt) ** 5.25588
    out += mav.hil_sensor_encode(t_us, *acc, *gyr, *mag, pressure / 100.0, 0.0, alt, 15.0 - 0.0065 * alt,
                                 0b1101111111111, 0).pack(mav)  # accel, gyro, mag, baro
    conn.sendall(out)
    reply = receive("HIL_ACTUATOR_CONTROLS", 10)  # lockstep: the answer to this step
    armed = reply.mode & 128
    speeds = np.array(reply.controls[:4]) * quad_params["rotor_speed_max"] if armed else np.zeros(4)
    control = {"cmd_motor_speeds": speeds}
    state = vehicle.step(state, control, dt)
    t += dt
    k += 1
    if k % 25 == 0:
        print(f"STATE {t:.4f} {state['x'][0]:.4f} {state['x'][1]:.4f} {state['x'][2]:.4f}", flush=True)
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
        # bounded: in lockstep the emulator streams as fast as the simulator steps, so "until a
        # 50 ms gap" could never end and the companion would stop sending its heartbeats
        end = now + 0.05
        while time.monotonic() < end:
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

    def wait(self, what: str, predicate, timeout_s: float, procs=(), outputs=()) -> None:
        """Poll until ``predicate()``; fail after ``timeout_s`` of the emulator's (simulated)
        time, or when that time has not moved for :data:`STALL_S` wall seconds."""
        start_s = math.nan
        seen_s, moved_at = math.nan, time.monotonic()
        while True:
            self.poll()
            for p in procs:
                if p.poll() is not None:
                    tails = "\n".join("".join(lines[-15:]) for lines in outputs)
                    pytest.fail(f"a process exited ({p.returncode}) while waiting for {what}:\n{tails}")
            if predicate():
                return
            now_s = self.sim_s
            if now_s != seen_s and not math.isnan(now_s):
                seen_s, moved_at = now_s, time.monotonic()
                if math.isnan(start_s):
                    start_s = now_s
            if now_s - start_s > timeout_s:
                why = f"{timeout_s:g} s of simulated time"
                break
            if time.monotonic() - moved_at > STALL_S:
                why = f"simulated time stopped at {seen_s:.3f} s for {STALL_S:g} s wall"
                break
        ext = self.latest.get("EXTENDED_SYS_STATE")
        pytest.fail(f"timed out waiting for {what} ({why}): up {self.up_m:.3f} m, armed {self.armed}, "
                    f"landed_state {getattr(ext, 'landed_state', None)}; last texts: {self.texts[-8:]}")

    @property
    def sim_s(self) -> float:
        """The emulator's time (LOCAL_POSITION_NED.time_boot_ms; in lockstep the simulator's), s."""
        lp = self.latest.get("LOCAL_POSITION_NED")
        return lp.time_boot_ms / 1000.0 if lp is not None else math.nan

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


def fly_takeoff_hover_land(sim_script: str, sim_args: list[str], estimation: str,
                           agree_m: float, log_dir: Path) -> None:
    """Start the simulator script (it prints "listening" before it accepts on its port), start
    fcu-emu against it, fly arm → takeoff 3 m → hover → land → disarm from a pymavlink
    companion, and check the estimation source line and that both sides' altitudes agree."""
    sim_port = free_port()
    gcs = Gcs()
    rotorpy = popen([sys.executable, "-u", "-c", sim_script, str(sim_port), *sim_args], cwd=ROOT,
                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    rp_lines: list[str] = []
    threading.Thread(target=lambda: rp_lines.extend(iter(rotorpy.stdout.readline, "")), daemon=True).start()
    emu = None
    try:
        end = time.monotonic() + STALL_S
        while not any("listening" in line for line in rp_lines):
            assert rotorpy.poll() is None and time.monotonic() < end, f"RotorPy did not start: {rp_lines}"
            time.sleep(0.05)
        time.sleep(0.3)  # pymavlink's tcpin binds inside the constructor
        emu = popen([sys.executable, "-m", "hil", "sim", "--airframe", "10040", "--no-sitl-links",
                     "--simulator", f"tcp://127.0.0.1:{sim_port}?timeout={SIM_TIMEOUT_S:g}",
                     "--log-dir", str(log_dir),
                     "--mavlink", f"udp://127.0.0.1:0?remote=127.0.0.1:{gcs.port}",
                     "--param", "THR_MDL_FAC=1", "--param", "MPC_THR_HOVER=0.49",
                     "--param", "MIS_TAKEOFF_ALT=3", "--param", "COM_DISARM_LAND=-1"],
                    cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        emu_lines: list[str] = []
        threading.Thread(target=lambda: emu_lines.extend(iter(emu.stdout.readline, "")), daemon=True).start()
        procs, outs = (rotorpy, emu), (emu_lines, rp_lines)
        t_start = time.monotonic()
        gcs.wait("the emulator's telemetry", lambda: "LOCAL_POSITION_NED" in gcs.latest, 60, procs, outs)
        t_arm = gcs.sim_s
        while not gcs.armed:  # arming is refused until the estimate has settled
            assert gcs.sim_s - t_arm < 60, f"could not arm in 60 s of simulated time: {gcs.texts[-8:]}"
            gcs.command(400, 1.0)
            t_cmd = gcs.sim_s
            gcs.wait("an answer to arming", lambda c=t_cmd: gcs.armed or gcs.sim_s - c >= 0.5, 5, procs, outs)
        assert any(estimation in line for line in emu_lines), emu_lines
        gcs.command(22, math.nan, 0, 0, math.nan, math.nan, math.nan, math.nan)
        gcs.wait("3 m", lambda: gcs.up_m > 2.8, 60, procs, outs)
        # hover (6 s of simulated time): RotorPy's own altitude and the emulator's agree, it holds 3 m
        hover: list[tuple[float, float]] = []
        t_hover = gcs.sim_s

        def sample() -> bool:
            hover.append((gcs.up_m, rotorpy_up(rp_lines)[1]))
            time.sleep(0.05)
            return gcs.sim_s - t_hover >= 6.0
        gcs.wait("6 s of hover", sample, 10, procs, outs)
        settled = hover[len(hover) // 2:]
        emu_up = [e for e, _ in settled]
        assert all(2.5 < e < 3.5 for e in emu_up), emu_up
        assert max(abs(e - r) for e, r in settled) < agree_m, settled  # both sides' altitude agree
        t_rp, up_rp = rotorpy_up(rp_lines)
        print(f"hover: emulator {min(emu_up):.3f}..{max(emu_up):.3f} m, RotorPy {up_rp:.3f} m "
              f"at t={t_rp:.2f} s, {time.monotonic() - t_start:.1f} s wall since start")
        gcs.command(21)  # MAV_CMD_NAV_LAND
        gcs.wait("landing", lambda: gcs.up_m < 0.3 and
                 getattr(gcs.latest.get("EXTENDED_SYS_STATE"), "landed_state", 0) == 1, 60, procs, outs)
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




def test_rotorpy_px4multirotor_takeoff_hover_land(tmp_path: Path) -> None:
    """RotorPy's own PX4 interface (accel/gyro + ground truth): the emulator flies on ground truth."""
    fly_takeoff_hover_land(ROTORPY_SIM, ["120", "0.004"],
                           "Estimation: ground truth (HIL_STATE_QUATERNION", agree_m=0.2, log_dir=tmp_path)


def test_rotorpy_dynamics_with_full_sensors_takeoff_hover_land(tmp_path: Path) -> None:
    """RotorPy's Multirotor physics and IMU behind a small simulator loop of this test that also
    sends mag, baro and HIL_GPS: the emulator estimates from the sensors, as in the built-in world."""
    mag = ",".join(f"{v:.6f}" for v in SITL_HOME_FIELD.ned())
    fly_takeoff_hover_land(ROTORPY_SENSOR_SIM, ["120", "0.004", mag],
                           "Estimation: sensors (attitude: IMU + mag, position: HIL_GPS + baro)", agree_m=0.3,
                           log_dir=tmp_path)
