"""MAVSDK 4.1 drives ``fcu-emu sim`` rovers in Offboard velocity, as it drives PX4 SITL's SIH
rovers: a real process in real time (the public ``px4_sitl`` fixture) on airframe 10048
(differential), 10045 (Ackermann) and 10049 (mecanum).

MAVSDK's ``set_velocity_ned`` is SET_POSITION_TARGET_LOCAL_NED with velocity and yaw; on a
rover the horizontal velocity is used (its yaw field is not: the rover turns to the velocity's
direction), MAV_FWDEXTSP is 1 by default. Timeouts are generous: nothing here measures speed.
"""

from __future__ import annotations

import asyncio
import math

import pytest

from tests.e2e.aio import first

mavsdk = pytest.importorskip("mavsdk.asyncio")
from mavsdk.asyncio import ComponentType, Configuration, Mavsdk  # noqa: E402
from mavsdk.asyncio.plugins.action import ActionAsync  # noqa: E402
from mavsdk.asyncio.plugins.offboard import OffboardAsync, VelocityNedYaw  # noqa: E402
from mavsdk.asyncio.plugins.telemetry import FlightMode, TelemetryAsync  # noqa: E402

pytestmark = pytest.mark.e2e


async def position_ned(telemetry):
    pv = await first(telemetry.subscribe_position_velocity_ned())
    return pv.position


async def drive_velocity(url: str) -> None:
    sdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    await sdk.add_any_connection(url)
    system = await sdk.first_autopilot(timeout_s=20.0)
    assert system is not None, f"no autopilot seen on {url}"
    telemetry, action, offboard = TelemetryAsync(system), ActionAsync(system), OffboardAsync(system)
    try:
        await first(telemetry.subscribe_health(),
                    lambda h: h.is_global_position_ok and h.is_home_position_ok, 30)
        await action.arm()
        await first(telemetry.subscribe_armed(), bool, 10)

        start = await position_ned(telemetry)
        await offboard.set_velocity_ned(VelocityNedYaw(1.0, 0.0, 0.0, 0.0))
        await offboard.start()
        await first(telemetry.subscribe_flight_mode(), lambda m: m == FlightMode.OFFBOARD, 10)
        await asyncio.sleep(5.0)
        moved = await position_ned(telemetry)
        along, cross = moved.north_m - start.north_m, moved.east_m - start.east_m
        assert along > 3.0, f"1 m/s north for 5 s moved {along:.1f} m north"
        assert abs(cross) < 0.5, cross
        assert abs(moved.down_m - start.down_m) < 0.2  # on the ground

        # east: the rover turns to the velocity (yaw field 0 is not used) and drives there
        await offboard.set_velocity_ned(VelocityNedYaw(0.0, 1.0, 0.0, 0.0))
        start = moved
        await asyncio.sleep(8.0)
        moved = await position_ned(telemetry)
        assert moved.east_m - start.east_m > 3.0, (start, moved)
        heading = (await first(telemetry.subscribe_heading())).heading_deg
        assert abs(heading - 90.0) < 15.0, heading

        await offboard.set_velocity_ned(VelocityNedYaw(0.0, 0.0, 0.0, 90.0))
        await asyncio.sleep(3.0)
        pv = await first(telemetry.subscribe_position_velocity_ned())
        assert math.hypot(pv.velocity.north_m_s, pv.velocity.east_m_s) < 0.2  # stopped

        await offboard.stop()
        await first(telemetry.subscribe_flight_mode(), lambda m: m == FlightMode.HOLD, 10)
        await action.disarm()
        await first(telemetry.subscribe_armed(), lambda a: not a, 10)
    finally:
        sdk.destroy()


@pytest.mark.parametrize("px4_sitl", [{"airframe": 10048}, {"airframe": 10045}, {"airframe": 10049}],
                         indirect=True, ids=["differential", "ackermann", "mecanum"])
def test_mavsdk_rover_offboard_velocity(px4_sitl):
    asyncio.run(asyncio.wait_for(drive_velocity(px4_sitl.mavsdk_url), 150))
