"""Ground-station parameter clients against a real ``fcu-emu sim`` process: MAVProxy (GCS link,
udp 14550) fetches and sets, MAVSDK's param plugin (API link, udp 14540) reads and writes.
Integer parameters must arrive as integers (PX4's bytewise encoding), floats as floats."""

from __future__ import annotations

import asyncio
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.e2e

MAVPROXY = Path(sys.executable).with_name("mavproxy.py")


def _mavproxy(workdir: Path, script: list[tuple[str, float]], timeout_s: float = 60.0) -> str:
    """Run MAVProxy as a GCS on udpin 14550, feeding ``script`` (command, seconds to wait
    after it) on stdin; return everything it printed."""
    proc = subprocess.Popen(
        [str(MAVPROXY), "--master=udpin:127.0.0.1:14550", "--default-modules=param",
         f"--state-basedir={workdir}", "--nowait"],
        cwd=workdir, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        for line, wait_s in script:
            proc.stdin.write(line + "\n")
            proc.stdin.flush()
            time.sleep(wait_s)
        out, _ = proc.communicate(timeout=timeout_s)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return out


def _shown(out: str, name: str) -> list[str]:
    return re.findall(rf"^(?:\S*> )*{name}\s+(\S+)\s*$", out, flags=re.MULTILINE)


@pytest.mark.skipif(shutil.which(str(MAVPROXY)) is None, reason="mavproxy not installed")
def test_mavproxy_param_fetch_and_set(sim_process, tmp_path):
    out = _mavproxy(tmp_path, [
        ("param fetch", 12.0),
        ("param show MIS_TAKEOFF_ALT", 0.3), ("param show SYS_AUTOSTART", 0.3),
        ("param show COM_DISARM_LAND", 0.3), ("param show MAV_SYS_ID", 0.3),
        ("param set MPC_XY_VEL_MAX 11.5", 1.0), ("param set COM_FLTMODE1 4", 1.0),
        ("param fetch", 12.0),
        ("param show MPC_XY_VEL_MAX", 0.3), ("param show COM_FLTMODE1", 0.5),
    ])
    assert re.search(r"Received \d{3,} parameters", out), out[-3000:]
    assert _shown(out, "MIS_TAKEOFF_ALT")[:1] == ["2.5"], out[-3000:]
    assert _shown(out, "SYS_AUTOSTART")[:1] == ["4001"]
    assert _shown(out, "COM_DISARM_LAND")[:1] == ["2.0"]
    assert _shown(out, "MAV_SYS_ID")[:1] == ["1"]
    assert _shown(out, "MPC_XY_VEL_MAX")[-1:] == ["11.5"]
    assert _shown(out, "COM_FLTMODE1")[-1:] == ["4"]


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
