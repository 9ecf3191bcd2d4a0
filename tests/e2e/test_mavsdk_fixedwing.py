"""MAVSDK 4.1 flies PX4's SIH airplane (airframe 10041) on ``fcu-emu sim`` as it flies PX4 SITL:
``action.takeoff()`` then ``action.goto_location(...)`` (MAV_CMD_DO_REPOSITION → the
navigator's loiter around the new point), and a raw mission with a landing pattern (DO_LAND_START,
an approach waypoint, NAV_LAND) flown to touchdown and auto-disarm.

The emulator is a real ``fcu-emu sim --airframe 10041 --lockstep`` process (as fast as the machine
computes, so a loaded machine slows it down instead of overrunning real-time ticks) on a claimed
SITL instance I, with PX4's offboard API link (MAVSDK on ``udpin://0.0.0.0:14540+I``). Timeouts
are generous wall-clock bounds; nothing measures speed.
"""

from __future__ import annotations

import asyncio
import math
import signal
from collections.abc import Iterator
from pathlib import Path

import pytest

from fcu.geo import MapProjection
from hil.testing.sitl import LINK_LINE, SimProcess, claim_instance, sitl_ports
from tests.e2e.aio import first

mavsdk = pytest.importorskip("mavsdk.asyncio")
from mavsdk.asyncio import ComponentType, Configuration, Mavsdk  # noqa: E402
from mavsdk.asyncio.plugins.action import ActionAsync  # noqa: E402
from mavsdk.asyncio.plugins.mission_raw import (  # noqa: E402
    MissionItem,
    MissionRawAsync,
    MissionRawError,
    MissionRawResult,
)
from mavsdk.asyncio.plugins.offboard import Attitude, OffboardAsync  # noqa: E402
from mavsdk.asyncio.plugins.telemetry import FlightMode, LandedState, TelemetryAsync  # noqa: E402

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
TAKEOFF_ALT = 40.0
"""m above home (MIS_TAKEOFF_ALT set through MAVSDK)."""
LOITER_RAD = 80.0
"""NAV_LOITER_RAD default, m."""


@pytest.fixture
def airplane(tmp_path) -> Iterator[str]:
    """``fcu-emu sim --airframe 10041 --lockstep`` on a claimed instance; its MAVSDK URL. The
    process's output is printed at teardown; it must stop on SIGINT with its outputs disarmed."""
    claim = claim_instance()
    api_port, mavsdk_port, _gcs = sitl_ports(claim.instance)
    args = ["--airframe", "10041", "--lockstep", "--instance", str(claim.instance), "--no-sitl-links",
            "--mavlink", f"udp://0.0.0.0:{api_port}?remote=127.0.0.1:{mavsdk_port}&mode=onboard",
            "--log-dir", str(tmp_path / "rootfs"), "--spacing", "0"]
    proc = SimProcess(args, log_path=tmp_path / "fcu-emu.log", ready=LINK_LINE, ready_timeout_s=120.0,
                      cwd=ROOT)
    try:
        assert proc.ready, f"fcu-emu sim did not start:\n{proc.output()}"
        yield f"udpin://0.0.0.0:{mavsdk_port}"
    finally:
        proc.stop(30.0)
        claim.release()
    out = proc.output()
    print("---- fcu-emu sim ----\n" + "\n".join(out.splitlines()[-30:]))
    assert proc.returncode == 128 + signal.SIGINT and "outputs disarmed" in out, proc.returncode


async def connect(url: str):
    sdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    await sdk.add_any_connection(url)
    system = await sdk.first_autopilot(timeout_s=20.0)
    assert system is not None, f"no autopilot seen on {url}"
    return sdk, system


async def ready(telemetry):
    await first(telemetry.subscribe_health(), lambda h: h.is_global_position_ok and h.is_home_position_ok, 60)
    return await first(telemetry.subscribe_home())


def ne_of(home, p) -> tuple[float, float]:
    return MapProjection(home.latitude_deg, home.longitude_deg).project(p.latitude_deg, p.longitude_deg)


async def takeoff_and_goto(url: str) -> None:
    sdk, system = await connect(url)
    telemetry, action = TelemetryAsync(system), ActionAsync(system)
    try:
        home = await ready(telemetry)
        await action.set_takeoff_altitude(TAKEOFF_ALT)
        await action.arm()
        await action.takeoff()
        await first(telemetry.subscribe_flight_mode(), lambda m: m == FlightMode.TAKEOFF, 15)
        await first(telemetry.subscribe_in_air(), bool, 60)
        await first(telemetry.subscribe_position(), lambda p: p.relative_altitude_m > TAKEOFF_ALT - 1.0, 90)
        await first(telemetry.subscribe_flight_mode(), lambda m: m == FlightMode.HOLD, 30)

        proj = MapProjection(home.latitude_deg, home.longitude_deg)
        lat, lon = proj.reproject(500.0, 300.0)
        target_alt = home.absolute_altitude_m + 60.0
        await action.goto_location(lat, lon, target_alt, float("nan"))

        def on_circle(p) -> bool:
            n, e = proj.project(p.latitude_deg, p.longitude_deg)
            return abs(math.hypot(n - 500.0, e - 300.0) - LOITER_RAD) < 25.0 and \
                abs(p.absolute_altitude_m - target_alt) < 5.0
        await first(telemetry.subscribe_position(), on_circle, 120)
        # it keeps circling the goto point: sample a good part of a turn
        bearings = []
        async for p in telemetry.subscribe_position():
            n, e = proj.project(p.latitude_deg, p.longitude_deg)
            d = math.hypot(n - 500.0, e - 300.0)
            assert d < LOITER_RAD + 40.0, f"left the loiter around the goto point: {d:.0f} m"
            bearings.append(math.atan2(e - 300.0, n - 500.0))
            if len(bearings) >= 40 and _swept(bearings) > math.pi:
                break
        mode = await first(telemetry.subscribe_flight_mode())
        assert mode == FlightMode.HOLD
    finally:
        sdk.destroy()


def _swept(bearings: list[float]) -> float:
    total = 0.0
    for a, b in zip(bearings, bearings[1:], strict=False):
        total += abs((b - a + math.pi) % (2 * math.pi) - math.pi)
    return total


def raw_item(seq: int, command: int, frame: int, x: int = 0, y: int = 0, z: float = 0.0,
             p1: float = 0.0, p2: float = 0.0, p3: float = 0.0, p4: float = float("nan")) -> MissionItem:
    return MissionItem(seq=seq, frame=frame, command=command, current=1 if seq == 0 else 0, autocontinue=1,
                       param1=p1, param2=p2, param3=p3, param4=p4, x=x, y=y, z=z, mission_type=0)


async def start_mission(mission) -> None:
    """``start_mission()``, again while DENIED for up to 2 s: the navigator checks a new plan on
    its next cycle (20 Hz, as PX4's), and until then Mission is "not available" — in lockstep the
    upload, arm and start can all fall inside one such cycle."""
    for attempt in range(20):
        try:
            await mission.start_mission()
            return
        except MissionRawError as e:
            if e.result != MissionRawResult.DENIED or attempt == 19:
                raise
            await asyncio.sleep(0.1)


async def mission_with_landing(url: str) -> None:
    sdk, system = await connect(url)
    telemetry, action, mission = TelemetryAsync(system), ActionAsync(system), MissionRawAsync(system)
    try:
        home = await ready(telemetry)
        proj = MapProjection(home.latitude_deg, home.longitude_deg)

        def at(seq: int, command: int, north: float, east: float, height: float, **kw) -> MissionItem:
            lat, lon = proj.reproject(north, east)
            return raw_item(seq, command, 6, round(lat * 1e7), round(lon * 1e7), height, **kw)

        land_ne = (0.0, 600.0)
        items = [
            at(0, 22, 0.0, 0.0, TAKEOFF_ALT),
            at(1, 16, 600.0, 0.0, 50.0),
            at(2, 16, 600.0, 600.0, 50.0),
            raw_item(3, 189, 2),
            at(4, 16, 450.0, 600.0, 25.0),
            at(5, 21, *land_ne, 0.0),
        ]
        await mission.upload_mission(items)
        await first(mission.subscribe_mission_progress(), lambda p: p.total == len(items), 30)
        await action.arm()
        await start_mission(mission)
        await first(telemetry.subscribe_flight_mode(), lambda m: m == FlightMode.MISSION, 15)
        await first(telemetry.subscribe_in_air(), bool, 60)
        await first(mission.subscribe_mission_progress(), lambda p: p.current >= 4, 300)
        await first(mission.subscribe_mission_progress(), lambda p: p.current == 5, 120)
        await first(telemetry.subscribe_landed_state(), lambda s: s == LandedState.ON_GROUND, 240)
        touchdown = await first(telemetry.subscribe_position())
        n, e = ne_of(home, touchdown)
        along, cross = land_ne[0] - n, e - land_ne[1]
        assert abs(cross) < 15.0, f"touched down {cross:.1f} m beside the landing line"
        assert -150.0 < along < 150.0, f"touched down {along:.1f} m along the line from the land point"
        assert abs(touchdown.relative_altitude_m) < 3.0
        await first(telemetry.subscribe_armed(), lambda a: not a, 60)
    finally:
        sdk.destroy()


async def offboard_attitude(url: str) -> None:
    """After a takeoff, MAVSDK's Offboard attitude (SET_ATTITUDE_TARGET: roll, pitch, yaw,
    thrust) banks the airplane to each commanded roll and back, as PX4's fw_att_control does;
    the commanded yaw is not controlled (a fixed wing turns by banking)."""
    sdk, system = await connect(url)
    telemetry, action, offboard = TelemetryAsync(system), ActionAsync(system), OffboardAsync(system)
    try:
        await ready(telemetry)
        await action.set_takeoff_altitude(TAKEOFF_ALT)
        await action.arm()
        await action.takeoff()
        await first(telemetry.subscribe_flight_mode(), lambda m: m == FlightMode.HOLD, 120)
        await offboard.set_attitude(Attitude(0.0, 3.0, 0.0, 0.65))
        await offboard.start()
        await first(telemetry.subscribe_flight_mode(), lambda m: m == FlightMode.OFFBOARD, 15)
        for roll in (25.0, -25.0, 0.0):
            await offboard.set_attitude(Attitude(roll, 3.0, 0.0, 0.65))
            await first(telemetry.subscribe_attitude_euler(), lambda a, r=roll: abs(a.roll_deg - r) < 3.0, 20)
            held = []
            async for a in telemetry.subscribe_attitude_euler():  # it stays there
                held.append(a.roll_deg)
                if len(held) == 20:
                    break
            assert all(abs(r - roll) < 5.0 for r in held), (roll, held)
        position = await first(telemetry.subscribe_position())
        assert position.relative_altitude_m > 15.0, "lost height in Offboard attitude"
        await offboard.stop()
        await first(telemetry.subscribe_flight_mode(), lambda m: m == FlightMode.HOLD, 15)
    finally:
        sdk.destroy()


def test_mavsdk_fixedwing_offboard_attitude(airplane):
    asyncio.run(asyncio.wait_for(offboard_attitude(airplane), 300))


def test_mavsdk_fixedwing_takeoff_and_goto(airplane):
    asyncio.run(asyncio.wait_for(takeoff_and_goto(airplane), 300))


def test_mavsdk_fixedwing_mission_lands_on_its_landing_pattern(airplane):
    asyncio.run(asyncio.wait_for(mission_with_landing(airplane), 600))
