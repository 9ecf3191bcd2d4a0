"""Ground-station parameter clients against a real ``fcu-emu sim`` process: MAVProxy (GCS link,
udp 14550) fetches and sets, MAVSDK's param plugin (API link, udp 14540) reads and writes.
Integer parameters must arrive as integers (PX4's bytewise encoding), floats as floats."""

from __future__ import annotations

import asyncio
import re
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.e2e

MAVPROXY = Path(sys.executable).with_name("mavproxy.py")


class MavProxy:
    """MAVProxy as a GCS on udpin 14550 (the README's command, on loopback), driven like a user
    at its prompt: each step sends a command and waits for what it must print (generous
    timeouts; nothing depends on how fast the machine is)."""

    def __init__(self, workdir: Path) -> None:
        self.proc = subprocess.Popen(
            [str(MAVPROXY), "--master=udpin:127.0.0.1:14550", "--default-modules=param",
             f"--state-basedir={workdir}", "--nowait"],
            cwd=workdir, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.out: list[str] = []
        self._reader = threading.Thread(target=lambda: self.out.extend(iter(self.proc.stdout.readline, "")),
                                        daemon=True)
        self._reader.start()

    def text(self) -> str:
        return "".join(self.out)

    def send(self, line: str) -> None:
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()

    def expect(self, pattern: str, timeout_s: float = 60.0, after: int = 0) -> re.Match:
        """The first match of ``pattern`` (multiline) in the output from character ``after``."""
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            m = re.compile(pattern, re.MULTILINE).search(self.text(), after)
            if m:
                return m
            time.sleep(0.05)
        raise AssertionError(f"MAVProxy never printed {pattern!r}:\n{self.text()[-3000:]}")

    def show(self, name: str, want: str | None = None, timeout_s: float = 30.0) -> str:
        """``param show NAME`` (repeated until it shows ``want``, if given); the value shown."""
        end = time.monotonic() + timeout_s
        while True:
            mark = len(self.text())
            self.send(f"param show {name}")
            value = self.expect(rf"^(?:\S*> )*{name}\s+(\S+)\s*$", timeout_s, mark).group(1)
            if want is None or value == want or time.monotonic() > end:
                return value
            time.sleep(0.5)

    def close(self) -> None:
        if self.proc.poll() is None:
            try:
                self.proc.stdin.close()
            except OSError:
                pass
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


@pytest.mark.sitl_ports
@pytest.mark.skipif(shutil.which(str(MAVPROXY)) is None, reason="mavproxy not installed")
def test_mavproxy_param_fetch_and_set(sim_process, tmp_path):
    gcs = MavProxy(tmp_path)
    try:
        gcs.send("param fetch")
        gcs.expect(r"Received \d{3,} parameters", 90.0)
        assert gcs.show("MIS_TAKEOFF_ALT") == "2.5"
        assert gcs.show("SYS_AUTOSTART") == "4001"
        assert gcs.show("COM_DISARM_LAND") == "2.0"
        assert gcs.show("MAV_SYS_ID") == "1"
        gcs.send("param set MPC_XY_VEL_MAX 11.5")
        gcs.send("param set COM_FLTMODE1 4")
        assert gcs.show("MPC_XY_VEL_MAX", want="11.5") == "11.5"  # the vehicle's PARAM_VALUE echo
        assert gcs.show("COM_FLTMODE1", want="4") == "4"
        mark = len(gcs.text())
        gcs.send("param fetch")
        gcs.expect(r"Received \d{3,} parameters", 90.0, mark)
        assert gcs.show("MPC_XY_VEL_MAX") == "11.5"  # read back from the vehicle
        assert gcs.show("COM_FLTMODE1") == "4"  # an INT32 shown as an integer (bytewise encoding)
    finally:
        gcs.close()


def test_mavsdk_param_plugin_reads_and_writes(sim_process):
    pytest.importorskip("mavsdk.asyncio")
    from mavsdk.asyncio import ComponentType, Configuration, Mavsdk
    from mavsdk.asyncio.plugins.param import ParamAsync

    async def run() -> None:
        sdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
        await sdk.add_any_connection("udpin://0.0.0.0:14540")
        system = await sdk.first_autopilot(timeout_s=20.0)
        assert system is not None
        param = ParamAsync(system)
        try:
            assert await asyncio.wait_for(param.get_param_int("SYS_AUTOSTART"), 20) == 4001
            assert await asyncio.wait_for(param.get_param_float("MIS_TAKEOFF_ALT"), 20) == pytest.approx(2.5)
            await asyncio.wait_for(param.set_param_int("COM_FLTMODE2", 3), 20)
            await asyncio.wait_for(param.set_param_float("MIS_TAKEOFF_ALT", 4.25), 20)
            assert await asyncio.wait_for(param.get_param_int("COM_FLTMODE2"), 20) == 3
            assert await asyncio.wait_for(param.get_param_float("MIS_TAKEOFF_ALT"), 20) == pytest.approx(4.25)
            everything = await asyncio.wait_for(param.get_all_params(), 60)
            ints = {p.name: p.value for p in everything.int_params}
            floats = {p.name: p.value for p in everything.float_params}
            assert ints["SYS_AUTOSTART"] == 4001 and ints["COM_FLTMODE2"] == 3
            assert floats["MIS_TAKEOFF_ALT"] == pytest.approx(4.25) and "MAV_SYS_ID" in ints
        finally:
            param.destroy()
            sdk.destroy()

    asyncio.run(run())
