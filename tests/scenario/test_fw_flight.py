"""Issue 14's fixed-wing must-show, lockstep over MAVLink (PX4 airframe 10041, SIH's airplane):
runway takeoff → loiter at 50 m → an Offboard position-setpoint circuit → land, altitude within 5 m
and airspeed within 2 m/s of the TECS targets in cruise; and the Offboard page's fixed-wing
type_mask setpoints (292 glide, 4096 takeoff, 8192 land, 12288 loiter, 16384 idle) executed and
reported in doc-strict mode, plain ignore bits in firmware mode.

PX4's default airspeeds (FW_AIRSPD_TRIM 15 m/s): airframe 10041's propeller of PX4 main (PR #28362,
see hil.dynamics.fixedwing) holds the trim airspeed level at about 0.64 throttle."""

from __future__ import annotations

import math

import pytest

from fcu.control.fw.position_control import FwPosCtrlMode
from fcu.control.mc.control_math import q_to_euler
from fcu.geo import MapProjection
from fcu.msg import NavState
from fcu.msg.position_setpoint import SETPOINT_TYPE_LOITER, SETPOINT_TYPE_POSITION
from fcu.msg.topics import (
    actuator_motors,
    airspeed_validated,
    position_setpoint_triplet,
    vehicle_attitude_setpoint,
)
from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario

MAV_CMD_NAV_TAKEOFF, MAV_CMD_NAV_LAND = 22, 21
MAIN_OFFBOARD = 6
MASK_GLIDE, MASK_TAKEOFF, MASK_LAND, MASK_LOITER, MASK_IDLE = 292, 4096, 8192, 12288, 16384
CRUISE_ALT = 50.0


def airplane(strict: int = 0) -> Scenario:
    return Scenario(VehicleConfig(airframe=10041, params={"EMU_DOC_STRICT": strict}))


def home_alt(s: Scenario) -> float:
    return s.pos.ref_alt


def alt(s: Scenario) -> float:
    return -s.pos.z


def take_off_and_loiter(s: Scenario) -> None:
    """NAV_TAKEOFF to 50 m (runway, RWTO_TKOFF 1), arm; the navigator loiters when done."""
    s.run(2.0)
    assert [a.result for a in s.command(MAV_CMD_NAV_TAKEOFF, 0, 0, 0, math.nan, math.nan, math.nan,
                                        home_alt(s) + CRUISE_ALT)] == [0]
    assert [a.result for a in s.arm()] == [0]
    assert s.run(120.0, until=lambda: s.status.nav_state == NavState.AUTO_LOITER)
    assert alt(s) > CRUISE_ALT - 5.0
    assert "Takeoff on runway" in s.texts() and "Takeoff airspeed reached, climbout" in s.texts()


def loiter_centre(s: Scenario) -> tuple[float, float]:
    """The navigator's loiter centre, local (north, east) m."""
    cur = s.vehicle.bus.latest(position_setpoint_triplet).current
    assert cur.type == SETPOINT_TYPE_LOITER
    return MapProjection(s.pos.ref_lat, s.pos.ref_lon).project(cur.lat, cur.lon)


def motor(s: Scenario) -> float:
    m = s.vehicle.bus.latest(actuator_motors)
    return 0.0 if m is None or math.isnan(m.control[0]) else m.control[0]


def test_takeoff_loiter_offboard_circuit_land():
    s = airplane()
    try:
        take_off_and_loiter(s)
        pc = s.vehicle.position_control
        s.run(40.0)  # settle on the loiter circle
        cx, cy = loiter_centre(s)
        radii = []
        s.run(30.0, until=lambda: radii.append(math.hypot(s.pos.x - cx, s.pos.y - cy)) and False)
        assert 75.0 < min(radii) and max(radii) < 85.0, (min(radii), max(radii))  # NAV_LOITER_RAD 80 m
        assert abs(alt(s) - CRUISE_ALT) < 5.0

        corners = [(400.0, 0.0), (400.0, 400.0), (0.0, 400.0), (0.0, 0.0)]
        leg = [0]

        def corner_sp():
            x, y = corners[leg[0] % 4]
            if math.hypot(s.pos.x - x, s.pos.y - y) < 60.0:
                leg[0] += 1
                x, y = corners[leg[0] % 4]
            return s.position_sp(x, y, -CRUISE_ALT)

        s.stream(corner_sp, 1.0)
        assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
        s.stream(corner_sp, 15.0)
        alt_err, asp_err = [], []

        def sample() -> bool:
            asp = s.vehicle.bus.latest(airspeed_validated)
            alt_err.append(abs(home_alt(s) + alt(s) - pc.altitude_sp))
            asp_err.append(abs(asp.calibrated_airspeed_m_s - pc.airspeed_sp))
            return False

        s.stream(corner_sp, 150.0, until=sample)
        assert s.status.nav_state == NavState.OFFBOARD
        assert leg[0] >= 4, f"only {leg[0]} corners of the circuit in 165 s"
        assert pc.altitude_sp == pytest.approx(home_alt(s) + CRUISE_ALT)
        assert max(alt_err) < 5.0, f"altitude off the TECS setpoint by up to {max(alt_err):.1f} m"
        assert max(asp_err) < 2.0, f"airspeed off the TECS setpoint by up to {max(asp_err):.1f} m/s"

        assert [a.result for a in s.command(MAV_CMD_NAV_LAND)] == [0]
        assert s.run(180.0, until=lambda: not s.status.armed), "not landed and disarmed in 180 s"
        assert "Landing, flaring" in s.texts()
        assert alt(s) < 0.5 and math.hypot(s.pos.vx, s.pos.vy) < 1.0
    finally:
        s.close()


def test_offboard_position_setpoint_is_flown_through_in_a_flower_pattern():
    """The Offboard page's warning: a fixed wing given one position setpoint flies to it, over it
    and turns back to it again and again (PX4 steers straight at the point, never settles)."""
    s = airplane()
    try:
        take_off_and_loiter(s)
        target = (s.pos.x + 300.0, s.pos.y)
        make = lambda: s.position_sp(target[0], target[1], -CRUISE_ALT)  # noqa: E731
        enter_offboard_with(s, make)
        dist = []
        s.stream(make, 150.0, rate_hz=10.0,
                 until=lambda: dist.append(math.hypot(s.pos.x - target[0], s.pos.y - target[1])) and False)
        arrived = next(i for i, d in enumerate(dist) if d < 30.0)
        after = dist[arrived:]
        # passes over the point: closer than the tightest turn at the trim airspeed (15 m/s at
        # FW_R_LIM 50°: v²/(g·tan φ) ≈ 19 m), which bounds how near each petal comes back
        overflights = sum(1 for a, b in zip(after, after[1:], strict=False) if b < 15.0 <= a)
        assert overflights >= 3, overflights
        assert max(after) < 40.0 and max(after[len(after) // 2:]) > 15.0  # petals, no settling
        assert s.vehicle.position_control.position_sp_type == SETPOINT_TYPE_POSITION
    finally:
        s.close()


def test_offboard_global_int_position_setpoint_is_flown_to():
    """SET_POSITION_TARGET_GLOBAL_INT (MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, lat_int/lon_int/alt
    only): the same firmware position setpoint as LOCAL_NED — the airplane flies from its
    loiter to the sent point (360 m away) at the sent height."""
    s = airplane()
    try:
        take_off_and_loiter(s)
        proj = MapProjection(s.pos.ref_lat, s.pos.ref_lon)
        target = (s.pos.x + 300.0, s.pos.y - 200.0)
        lat, lon = proj.reproject(*target)
        height = CRUISE_ALT + 10.0
        frame_global_relative_alt_int, position_only = 6, 0b110111111000

        def make():
            return s.client.mav.set_position_target_global_int_encode(
                0, 1, 1, frame_global_relative_alt_int, position_only, round(lat * 1e7), round(lon * 1e7),
                height, 0, 0, 0, 0, 0, 0, 0, 0)

        enter_offboard_with(s, make)
        assert s.stream(make, 90.0, rate_hz=10.0,
                        until=lambda: math.hypot(s.pos.x - target[0], s.pos.y - target[1]) < 30.0)
        assert abs(alt(s) - height) < 5.0, alt(s)
        assert s.vehicle.position_control.position_sp_type == SETPOINT_TYPE_POSITION
        assert s.status.nav_state == NavState.OFFBOARD
    finally:
        s.close()


def test_offboard_velocity_setpoint_holds_the_course_and_the_climb_rate():
    """Firmware: a velocity setpoint sets the course (NPFG bearing) and, through vz, TECS's height
    rate; the airspeed stays TECS's (the speed of the velocity is not a speed setpoint)."""
    s = airplane()
    try:
        take_off_and_loiter(s)
        east = lambda: s.velocity_sp(0.0, 11.0, 0.0)  # noqa: E731
        enter_offboard_with(s, east)
        s.stream(east, 20.0)
        a0 = alt(s)
        s.stream(east, 10.0)
        course = math.degrees(math.atan2(s.pos.vy, s.pos.vx))
        assert abs(course - 90.0) < 5.0 and abs(alt(s) - a0) < 2.0
        climb = lambda: s.velocity_sp(0.0, 11.0, -1.5)  # noqa: E731
        s.stream(climb, 5.0)
        a1 = alt(s)
        s.stream(climb, 10.0)
        assert (alt(s) - a1) / 10.0 == pytest.approx(1.5, abs=0.3)
    finally:
        s.close()


def enter_offboard_with(s: Scenario, make) -> None:
    s.stream(make, 1.2)
    assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
    s.stream(make, 0.5)
    assert s.status.nav_state == NavState.OFFBOARD


def doc_texts(s: Scenario) -> list[str]:
    return [t for t in s.texts() if t.startswith("doc-strict")]


@pytest.fixture(params=[0, 1], ids=["firmware", "strict"])
def strict(request):
    return request.param


def test_loiter_setpoint_12288(strict):
    s = airplane(strict)
    try:
        take_off_and_loiter(s)
        centre = (s.pos.x + 300.0, s.pos.y)
        make = lambda: s.position_sp(centre[0], centre[1], -60.0, mask=MASK_LOITER)  # noqa: E731
        enter_offboard_with(s, make)
        s.stream(make, 60.0)
        dist = []
        s.stream(make, 30.0, until=lambda: dist.append(math.hypot(s.pos.x - centre[0], s.pos.y - centre[1]))
                 and False)
        if strict:
            assert "doc-strict: fixed-wing loiter setpoint" in doc_texts(s)
            assert 60.0 < min(dist) and max(dist) < 100.0, (min(dist), max(dist))  # circle of NAV_LOITER_RAD
        else:
            # PX4's receiver ignores the type bits: a position + zero velocity setpoint, whose zero
            # path tangent leaves fw_pos_control's last lateral command in place; no circle on it
            assert doc_texts(s) == [] and not (60.0 < min(dist) and max(dist) < 100.0)
    finally:
        s.close()


def test_idle_setpoint_16384(strict):
    s = airplane(strict)
    try:
        take_off_and_loiter(s)
        make = lambda: s.position_sp(s.pos.x + 500.0, s.pos.y, -CRUISE_ALT, mask=MASK_IDLE)  # noqa: E731
        enter_offboard_with(s, make)
        s.stream(make, 5.0)
        att = s.vehicle.bus.latest(vehicle_attitude_setpoint)
        if strict:
            assert "doc-strict: fixed-wing idle setpoint" in doc_texts(s)
            assert motor(s) == 0.0 and att.thrust_body[0] == 0.0
            roll, pitch, _ = q_to_euler(att.q_d)
            assert roll == pytest.approx(0.0, abs=1e-6) and pitch == pytest.approx(0.0, abs=1e-6)
        else:
            assert doc_texts(s) == [] and motor(s) > 0.2
    finally:
        s.close()


def test_glide_setpoint_292(strict):
    s = airplane(strict)
    try:
        take_off_and_loiter(s)
        target = (s.pos.x + 800.0, s.pos.y)
        make = lambda: s.position_sp(target[0], target[1], 0.0, mask=MASK_GLIDE)  # noqa: E731
        enter_offboard_with(s, make)
        a0 = alt(s)
        s.stream(make, 10.0)
        pc = s.vehicle.position_control
        if strict:
            assert "doc-strict: fixed-wing glide setpoint" in doc_texts(s)
            assert motor(s) == 0.0 and alt(s) < a0 - 5.0  # no thrust: it glides down
            # pitch regulates the airspeed: nose down (this SIH airframe's linear drag SIH_KDV
            # needs a steeper dive than FW_P_LIM_MIN allows to keep the trim airspeed unpowered)
            assert pc.pitch_sp < math.radians(-5.0) and pc.position_setpoint.gliding_enabled
        else:
            # PX4: z, vz, az ignored → neither a full position nor a full velocity: an invalid
            # setpoint; fw_pos_control flies nothing and publishes no attitude setpoint
            assert doc_texts(s) == [] and pc.mode == FwPosCtrlMode.OTHER
    finally:
        s.close()


def test_land_setpoint_8192(strict):
    s = airplane(strict)
    try:
        take_off_and_loiter(s)
        spot = (s.pos.x, s.pos.y)
        make = lambda: s.position_sp(spot[0], spot[1], 0.0, mask=MASK_LAND)  # noqa: E731
        enter_offboard_with(s, make)
        landed = s.stream(make, 150.0, until=lambda: not s.status.armed or alt(s) < 0.3)
        if strict:
            assert "doc-strict: fixed-wing land setpoint" in doc_texts(s)
            assert landed and "Landing, flaring" in s.texts()
        else:
            assert doc_texts(s) == [] and "Landing, flaring" not in s.texts()
    finally:
        s.close()


def test_takeoff_setpoint_4096(strict):
    s = airplane(strict)
    try:
        s.run(2.0)
        make = lambda: s.position_sp(500.0, 0.0, -40.0, mask=MASK_TAKEOFF)  # noqa: E731
        enter_offboard_with(s, make)
        s.send(make())
        assert [a.result for a in s.arm()] == [0]
        s.stream(make, 40.0)
        if strict:
            assert "doc-strict: fixed-wing takeoff setpoint" in doc_texts(s)
            assert "Takeoff on runway" in s.texts() and alt(s) > 20.0
        else:
            assert doc_texts(s) == [] and "Takeoff on runway" not in s.texts()
    finally:
        s.close()
