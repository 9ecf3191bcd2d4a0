"""The fixed-wing / rover navigator (fcu.navigation.navigator) on the real bus: each auto mode's
position_setpoint_triplet from placed vehicle positions, mission sequencing, reposition, RTL, the
landing pattern, and — with the real commander — takeoff → Hold and mission end → Hold."""

from __future__ import annotations

import math

import pytest

from fcu import system_params
from fcu.bus import Bus
from fcu.commander import params as commander_params
from fcu.commander.commander import Commander
from fcu.geo import MapProjection
from fcu.mavlink import params as mavlink_params
from fcu.mission.items import StoredItem
from fcu.msg import topics as t
from fcu.msg.commands import VehicleCommand
from fcu.msg.estimate import (
    VehicleAngularVelocity,
    VehicleAttitude,
    VehicleGlobalPosition,
    VehicleLocalPosition,
)
from fcu.msg.mission import Mission
from fcu.msg.position_setpoint import (
    SETPOINT_TYPE_IDLE,
    SETPOINT_TYPE_LAND,
    SETPOINT_TYPE_LOITER,
    SETPOINT_TYPE_POSITION,
    SETPOINT_TYPE_TAKEOFF,
)
from fcu.msg.status import (
    VEHICLE_TYPE_FIXED_WING,
    VEHICLE_TYPE_ROTARY_WING,
    VEHICLE_TYPE_ROVER,
    ArmingState,
    HomePosition,
    NavState,
    VehicleLandDetected,
    VehicleStatus,
)
from fcu.navigation import navigator_params
from fcu.navigation import params as navigation_params
from fcu.navigation.nav_rtl import RtlPhase
from fcu.navigation.navigator import Navigator
from fcu.params import Parameters

NAN = math.nan
HOME = (47.397742, 8.545594, 488.0)
PROJ = MapProjection(HOME[0], HOME[1])
WP, LOITER_UNLIM, LOITER_TIME, RTL, LAND, TAKEOFF, LOITER_TO_ALT = 16, 17, 19, 20, 21, 22, 31
DO_JUMP, DO_CHANGE_SPEED, DO_LAND_START = 177, 178, 189


def item(cmd: int, north: float = 0.0, east: float = 0.0, alt: float = 50.0, **params: float) -> StoredItem:
    lat, lon = PROJ.reproject(north, east)
    it = StoredItem(cmd, 6, lat, lon, altitude_is_relative=True)
    it.params[6] = alt
    for k, v in params.items():
        it.params[int(k[1:]) - 1] = v
    return it


def do(cmd: int, **params: float) -> StoredItem:
    it = StoredItem(cmd, 2)
    for k, v in params.items():
        it.params[int(k[1:]) - 1] = v
    return it


def ne(sp) -> tuple[float, float]:
    n, e = PROJ.project(sp.lat, sp.lon)
    return round(n, 1), round(e, 1)


class Rig:
    """The navigator with hand-set vehicle status and a vehicle placed where the test says."""

    def __init__(self, vehicle_type: int = VEHICLE_TYPE_FIXED_WING, **params: float) -> None:
        self.params = Parameters([*navigation_params.PARAMS, *navigator_params.PARAMS, *system_params.PARAMS,
                                  *mavlink_params.PARAMS])
        for name, value in params.items():
            self.params.set(name, value)
        self.bus = Bus()
        self.nav = Navigator(self.bus, self.params)
        self.vehicle_type = vehicle_type
        self.now_us = 0
        self.north = self.east = 0.0
        self.alt = HOME[2]
        self.vel = (0.0, 0.0)
        self.landed = True
        self.armed = False
        self.nav_state = NavState.AUTO_LOITER
        self.logs = self.bus.subscribe(t.mavlink_log)
        self.acks = self.bus.subscribe(t.vehicle_command_ack)
        self.texts: list[str] = []
        self.published = 0
        self._triplets = self.bus.subscribe(t.position_setpoint_triplet)
        self.bus.publish(t.home_position, HomePosition(0, HOME[0], HOME[1], HOME[2], valid_alt=True,
                                                       valid_hpos=True, valid_lpos=True))

    def place(self, north: float, east: float, height: float, landed: bool = False) -> None:
        self.north, self.east, self.alt, self.landed = north, east, HOME[2] + height, landed

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            lat, lon = PROJ.reproject(self.north, self.east)
            now = self.now_us
            arm = ArmingState.ARMED if self.armed else ArmingState.DISARMED
            self.bus.publish(t.vehicle_status, VehicleStatus(now, arming_state=arm, nav_state=self.nav_state,
                                                             vehicle_type=self.vehicle_type))
            self.bus.publish(t.vehicle_global_position, VehicleGlobalPosition(
                now, lat=lat, lon=lon, alt=self.alt, lat_lon_valid=True, alt_valid=True))
            self.bus.publish(t.vehicle_local_position, VehicleLocalPosition(
                now, x=self.north, y=self.east, z=HOME[2] - self.alt, vx=self.vel[0], vy=self.vel[1]))
            self.bus.publish(t.vehicle_land_detected, VehicleLandDetected(now, landed=self.landed))
            self.nav.update(now)
            while (m := self.logs.update()) is not None:
                self.texts.append(m.text)
            while self._triplets.update() is not None:
                self.published += 1
            self.now_us += 50_000

    def mode(self, nav_state: int, armed: bool = True) -> None:
        self.nav_state, self.armed = nav_state, armed
        self.step()

    def command(self, command: int, *params: float) -> None:
        p = list(params) + [NAN] * (7 - len(params))
        self.bus.publish(t.vehicle_command, VehicleCommand(self.now_us, command, *p))

    def upload(self, items: list[StoredItem], mission_id: int = 7) -> None:
        self.bus.publish(t.mission, Mission(self.now_us, count=len(items), mission_id=mission_id,
                                            items=tuple(items)))
        self.step()

    @property
    def triplet(self):
        return self.bus.latest(t.position_setpoint_triplet)

    @property
    def cur(self):
        return self.triplet.current

    @property
    def result(self):
        return self.bus.latest(t.mission_result)


# --- vehicle types ---------------------------------------------------------------------------
def test_a_multicopter_gets_nothing_from_the_navigator():
    r = Rig(VEHICLE_TYPE_ROTARY_WING)
    r.place(0, 0, 30)
    r.mode(NavState.AUTO_LOITER)
    r.command(178, 0, 12)
    r.step(3)
    assert r.triplet is None and r.result is None and r.acks.update() is None


# --- takeoff ---------------------------------------------------------------------------------
def test_fixed_wing_takeoff_climbs_to_the_minimum_altitude_then_loiters_and_reports_done():
    r = Rig(MIS_TAKEOFF_ALT=40.0)
    r.place(0, 0, 0, landed=True)
    r.mode(NavState.AUTO_LOITER)
    assert r.cur.valid and r.cur.type == SETPOINT_TYPE_IDLE
    r.mode(NavState.AUTO_TAKEOFF)
    assert r.cur.type == SETPOINT_TYPE_TAKEOFF and r.cur.alt == pytest.approx(HOME[2] + 40)
    assert ne(r.cur) == (0.0, 0.0) and not r.triplet.previous.valid
    assert "Using minimum takeoff altitude: 40.00 m" in r.texts
    r.place(150, 0, 39.5)
    r.step(3)
    assert r.cur.type == SETPOINT_TYPE_TAKEOFF and not r.result.finished
    r.place(200, 0, 40.2)
    r.step()
    assert r.cur.type == SETPOINT_TYPE_LOITER and ne(r.cur) == (0.0, 0.0)
    assert r.cur.loiter_radius == 80.0 and r.cur.alt == pytest.approx(HOME[2] + 40)
    assert r.result.finished
    r.mode(NavState.AUTO_LOITER)  # the commander's switch: Hold keeps the takeoff loiter
    assert r.cur.type == SETPOINT_TYPE_LOITER and ne(r.cur) == (0.0, 0.0) and not r.result.finished


def test_takeoff_altitude_from_nav_takeoff_param7_and_the_already_higher_case():
    r = Rig(MIS_TAKEOFF_ALT=20.0)
    r.place(0, 0, 0, landed=True)
    r.mode(NavState.AUTO_LOITER)
    r.command(22, NAN, NAN, NAN, NAN, NAN, NAN, HOME[2] + 70)
    r.mode(NavState.AUTO_TAKEOFF)
    assert r.cur.alt == pytest.approx(HOME[2] + 70) and not r.texts
    r.mode(NavState.AUTO_LOITER)
    r.command(22, NAN, NAN, NAN, NAN, NAN, NAN, HOME[2] + 5)
    r.mode(NavState.AUTO_TAKEOFF)
    assert r.cur.alt == pytest.approx(HOME[2] + 20)
    assert r.texts[-1] == "Using minimum takeoff altitude: 20.00 m"
    r.mode(NavState.AUTO_LOITER)
    r.place(0, 0, 60)
    r.mode(NavState.AUTO_TAKEOFF)
    assert "Already higher than takeoff altitude" in r.texts


def test_rover_has_no_takeoff():
    r = Rig(VEHICLE_TYPE_ROVER)
    r.place(5, 5, 0, landed=True)
    r.mode(NavState.AUTO_TAKEOFF)
    assert r.cur.type == SETPOINT_TYPE_IDLE and r.result.finished


# --- hold / reposition -----------------------------------------------------------------------
def test_fixed_wing_hold_loiters_where_it_is_and_goto_moves_the_centre():
    r = Rig()
    r.place(300, -100, 60)
    r.mode(NavState.AUTO_LOITER)
    assert r.cur.type == SETPOINT_TYPE_LOITER and ne(r.cur) == (300.0, -100.0)
    assert r.cur.alt == pytest.approx(HOME[2] + 60) and r.cur.loiter_radius == 80.0
    lat, lon = PROJ.reproject(-400, 250)
    r.command(192, -1, 1, 0, NAN, lat, lon, HOME[2] + 90)  # MAVSDK goto_location
    r.step()
    tr = r.triplet
    assert tr.current.type == SETPOINT_TYPE_LOITER and ne(tr.current) == (-400.0, 250.0)
    assert tr.current.alt == pytest.approx(HOME[2] + 90) and tr.current.loiter_radius == 80.0
    assert tr.previous.valid and ne(tr.previous) == (300.0, -100.0)
    r.command(192, 18, 1, -120, NAN, NAN, NAN, NAN)  # speed, CCW radius, keep the centre
    r.step()
    assert ne(r.cur) == (-400.0, 250.0) and r.cur.alt == pytest.approx(HOME[2] + 90)
    assert r.cur.loiter_radius == 120.0 and r.cur.loiter_direction_counter_clockwise
    assert r.cur.cruising_speed == 18.0
    r.command(186, HOME[2] + 40)  # DO_CHANGE_ALTITUDE
    r.step()
    assert ne(r.cur) == (-400.0, 250.0) and r.cur.alt == pytest.approx(HOME[2] + 40)


def test_reposition_arrives_before_the_mode_switch_and_is_ignored_disarmed_or_on_the_ground():
    r = Rig()
    r.place(0, 0, 50)
    r.mode(NavState.AUTO_MISSION)
    lat, lon = PROJ.reproject(500, 0)
    r.command(192, -1, 1, 0, NAN, lat, lon, NAN)
    r.step()  # the commander has not switched yet
    r.mode(NavState.AUTO_LOITER)
    assert ne(r.cur) == (500.0, 0.0) and r.cur.alt == pytest.approx(HOME[2] + 50)
    r2 = Rig()
    r2.place(0, 0, 0, landed=True)
    r2.mode(NavState.AUTO_LOITER)
    r2.command(192, -1, 1, 0, NAN, lat, lon, NAN)
    r2.step()
    assert r2.cur.type == SETPOINT_TYPE_IDLE
    r2.mode(NavState.AUTO_LOITER, armed=True)
    r2.command(192, -1, 1, 0, NAN, lat, lon, NAN)
    r2.step()
    assert r2.cur.type == SETPOINT_TYPE_IDLE  # a fixed wing on the ground does not reposition


def test_fixed_wing_orbit_command_sets_the_loiter():
    r = Rig()
    r.place(0, 0, 50)
    r.mode(NavState.AUTO_LOITER)
    lat, lon = PROJ.reproject(100, 100)
    r.command(34, -150, NAN, NAN, NAN, lat, lon, HOME[2] + 80)
    r.step()  # PX4's commander keeps a fixed wing in Hold for DO_ORBIT
    assert r.cur.type == SETPOINT_TYPE_LOITER and ne(r.cur) == (100.0, 100.0)
    assert r.cur.loiter_radius == 150.0 and r.cur.loiter_direction_counter_clockwise
    assert r.cur.alt == pytest.approx(HOME[2] + 80)
    lat, lon = PROJ.reproject(-100, 0)
    r.command(34, 90, NAN, NAN, NAN, lat, lon, NAN)
    r.mode(NavState.ORBIT)  # the ORBIT nav state is served as Hold too
    assert ne(r.cur) == (-100.0, 0.0) and r.cur.loiter_radius == 90.0
    assert not r.cur.loiter_direction_counter_clockwise and r.cur.alt == pytest.approx(HOME[2] + 80)


def test_rover_hold_stops_and_goto_drives_then_stops():
    r = Rig(VEHICLE_TYPE_ROVER)
    r.place(10, 0, 0, landed=True)
    r.mode(NavState.AUTO_LOITER)
    assert r.cur.type == SETPOINT_TYPE_IDLE
    lat, lon = PROJ.reproject(40, 30)
    r.command(192, 2.5, 1, 0, NAN, lat, lon, NAN)
    r.step()
    assert r.cur.type == SETPOINT_TYPE_POSITION and ne(r.cur) == (40.0, 30.0) and r.cur.cruising_speed == 2.5
    assert ne(r.triplet.previous) == (10.0, 0.0)
    r.place(30, 20, 0, landed=True)
    r.step()
    assert r.cur.type == SETPOINT_TYPE_POSITION
    r.place(39, 29, 0, landed=True)
    r.step()
    assert r.cur.type == SETPOINT_TYPE_IDLE and ne(r.cur) == (40.0, 30.0)


def test_do_change_speed_sets_the_cruising_speed_until_the_mode_changes():
    r = Rig()
    r.place(0, 0, 50)
    r.mode(NavState.AUTO_LOITER)
    r.command(178, 0, -1, 60)  # no speed: the throttle
    r.step()
    assert math.isnan(r.cur.cruising_speed) and r.cur.cruising_throttle == pytest.approx(0.6)
    r.command(178, 0, 17, 30)  # a speed: the throttle stays
    r.step()
    assert r.cur.cruising_speed == 17.0 and r.cur.cruising_throttle == pytest.approx(0.6)
    assert [r.acks.update().result, r.acks.update().result] == [0, 0]
    r.mode(NavState.AUTO_RTL)
    assert math.isnan(r.cur.cruising_speed)


def test_leaving_the_auto_modes_publishes_one_invalid_triplet():
    r = Rig()
    r.place(0, 0, 50)
    r.mode(NavState.AUTO_LOITER)
    n = r.published
    r.mode(NavState.OFFBOARD)
    r.step(5)
    assert not r.cur.valid and r.published == n + 1


# --- mission ---------------------------------------------------------------------------------
def test_fixed_wing_mission_sequences_waypoints_with_previous_current_next():
    r = Rig()
    r.upload([item(WP, 300, 0, 60), item(WP, 300, 300, 60), item(LOITER_TIME, 0, 300, 60, p1=5, p3=-60)])
    assert r.result.valid and r.result.seq_total == 3
    r.place(0, 0, 60)
    r.mode(NavState.AUTO_LOITER)
    r.mode(NavState.AUTO_MISSION)
    tr = r.triplet
    assert tr.current.type == SETPOINT_TYPE_POSITION and ne(tr.current) == (300.0, 0.0)
    assert tr.previous.valid and ne(tr.previous) == (0.0, 0.0) and ne(tr.next) == (300.0, 300.0)
    assert r.result.seq_current == 0 and r.result.seq_reached == -1
    r.place(280, 20, 60)  # outside NAV_ACC_RAD, not yet past
    r.step()
    assert r.result.seq_current == 0
    r.place(305, 40, 60)  # past the waypoint along the track: reached (line following)
    r.step()
    tr = r.triplet
    assert r.result.seq_current == 1 and r.result.seq_reached == 0
    assert ne(tr.previous) == (300.0, 0.0) and ne(tr.current) == (300.0, 300.0)
    assert tr.next.type == SETPOINT_TYPE_LOITER and tr.next.loiter_radius == 60.0
    r.place(300, 295, 75)  # within NAV_ACC_RAD but 15 m too high (NAV_FW_ALT_RAD 10 m)
    r.step()
    assert r.result.seq_current == 1
    r.place(300, 295, 65)
    r.step()
    assert r.result.seq_current == 2 and r.cur.type == SETPOINT_TYPE_LOITER
    assert r.cur.loiter_direction_counter_clockwise and not r.triplet.next.valid
    r.place(60, 300, 60)  # on the circle: NAV_ACC_RAD + radius
    r.step(96)  # 4.8 s of the 5 s inside the circle
    assert not r.result.complete
    r.step(6)
    assert r.result.complete and r.result.finished and r.result.seq_reached == 2
    assert "Mission finished, loitering" in r.texts
    assert r.cur.type == SETPOINT_TYPE_LOITER and ne(r.cur) == (0.0, 300.0) and r.cur.loiter_radius == 60.0


def test_fixed_wing_mission_from_the_ground_takes_off_first_and_honours_do_items():
    r = Rig(MIS_TAKEOFF_ALT=30.0)
    r.upload([item(TAKEOFF, 0, 0, 40), do(DO_CHANGE_SPEED, p2=-1, p3=45), do(DO_CHANGE_SPEED, p2=22, p3=80),
              item(WP, 500, 0, 60),
              do(DO_JUMP), item(WP, 0, 0, 60)])
    r.place(0, 0, 0, landed=True)
    r.mode(NavState.AUTO_MISSION)
    assert r.cur.type == SETPOINT_TYPE_TAKEOFF and r.cur.alt == pytest.approx(HOME[2] + 40)
    r.place(100, 0, 41, landed=False)
    r.step()
    assert r.result.seq_current == 3 and r.result.seq_reached == 2
    assert r.cur.type == SETPOINT_TYPE_POSITION and r.cur.cruising_speed == 22.0
    assert r.cur.cruising_throttle == pytest.approx(0.45)
    assert r.triplet.previous.type == SETPOINT_TYPE_POSITION and ne(r.triplet.previous) == (0.0, 0.0)
    r2 = Rig(MIS_TAKEOFF_ALT=30.0)
    r2.upload([item(WP, 400, 0, 20)])
    r2.place(0, 0, 0, landed=True)
    r2.mode(NavState.AUTO_MISSION)
    assert r2.cur.type == SETPOINT_TYPE_TAKEOFF and r2.cur.alt == pytest.approx(HOME[2] + 30)
    r2.place(150, 0, 31)
    r2.step()
    assert r2.cur.type == SETPOINT_TYPE_POSITION and ne(r2.cur) == (400.0, 0.0)
    assert r2.result.seq_current == 0


def test_mission_landing_pattern_flies_the_approach_and_finishes_landed():
    r = Rig()
    r.upload([item(WP, 600, 0, 60), do(DO_LAND_START), item(LOITER_TO_ALT, 600, -400, 30, p3=80),
              item(WP, 300, -400, 15), item(LAND, 0, -400, 0)])
    r.place(0, 0, 60)
    r.mode(NavState.AUTO_MISSION)
    r.place(600, 5, 60)
    r.step()
    assert r.result.seq_current == 2 and r.cur.type == SETPOINT_TYPE_LOITER and r.cur.loiter_radius == 80.0
    r.place(600, -320, 45)  # on the circle, 15 m above: the approach ignores the altitude
    r.step()
    tr = r.triplet
    assert r.result.seq_current == 3 and ne(tr.current) == (300.0, -400.0)
    assert tr.next.type == SETPOINT_TYPE_LAND
    r.place(290, -400, 40)
    r.step()
    tr = r.triplet
    assert r.result.seq_current == 4 and tr.current.type == SETPOINT_TYPE_LAND
    assert ne(tr.current) == (0.0, -400.0) and tr.current.alt == pytest.approx(HOME[2])
    assert ne(tr.previous) == (300.0, -400.0) and tr.previous.alt == pytest.approx(HOME[2] + 15)
    r.place(5, -400, 0.5)
    r.step(3)
    assert not r.result.complete
    r.landed = True
    r.step()
    assert r.result.complete and r.cur.type == SETPOINT_TYPE_IDLE and "Mission finished, landed" in r.texts
    r.mode(NavState.AUTO_MISSION, armed=False)  # auto-disarm: nothing runs, the mission stays complete
    r.step(5)
    assert not r.cur.valid and r.result.complete
    r.mode(NavState.AUTO_MISSION, armed=True)  # armed again on the ground: from item 0
    assert r.result.seq_current == 0 and not r.result.complete and r.cur.type == SETPOINT_TYPE_TAKEOFF


def test_altitude_acceptance_before_a_landing_is_nav_fw_altl_rad():
    r = Rig()
    r.upload([item(WP, 300, 0, 30), item(LAND, 650, 0, 0)])
    assert r.result.valid
    r.place(0, 0, 30)
    r.mode(NavState.AUTO_MISSION)
    r.place(300, 0, 37)  # 7 m: inside NAV_FW_ALT_RAD, outside NAV_FW_ALTL_RAD
    r.step()
    assert r.result.seq_current == 0
    r.place(300, 0, 34)
    r.step()
    assert r.result.seq_current == 1


def test_mission_return_item_and_set_current_commands():
    r = Rig()
    r.upload([item(WP, 300, 0, 60), item(WP, 300, 300, 60), do(RTL)])
    cmds = r.bus.subscribe(t.vehicle_command)
    r.place(0, 0, 60)
    r.mode(NavState.AUTO_MISSION)
    r.command(224, 1)  # DO_SET_MISSION_CURRENT
    r.step(2)
    assert r.acks.update().result == 0 and r.result.seq_current == 1 and ne(r.cur) == (300.0, 300.0)
    r.command(224, 9)
    r.step()
    assert r.acks.update().result != 0
    r.place(300, 300, 60)
    r.step()
    sent = [c.command for c in iter(cmds.update, None) if not c.from_external]
    assert sent == [20] and r.result.complete


def test_rover_mission_ignores_altitude_and_stops_at_the_end():
    r = Rig(VEHICLE_TYPE_ROVER)
    r.upload([item(WP, 20, 0, 0), item(WP, 20, 20, 0), item(LOITER_TIME, 0, 20, 0, p1=2)])
    r.place(0, 0, 0, landed=True)
    r.mode(NavState.AUTO_MISSION)
    assert r.cur.type == SETPOINT_TYPE_POSITION and ne(r.cur) == (20.0, 0.0)
    r.place(19, 1, 30, landed=True)  # any altitude
    r.step()
    assert r.result.seq_current == 1
    r.place(20, 19, 0, landed=True)
    r.step()
    assert r.result.seq_current == 2 and r.cur.type == SETPOINT_TYPE_POSITION  # a rover does not circle
    r.place(1, 20, 0, landed=True)
    r.step(36)  # 1.8 s of the 2 s
    assert not r.result.complete
    r.step(6)
    assert r.result.complete and r.cur.type == SETPOINT_TYPE_IDLE and ne(r.cur) == (0.0, 20.0)


def test_loiter_unlimited_is_never_left():
    for vehicle in (VEHICLE_TYPE_FIXED_WING, VEHICLE_TYPE_ROVER):
        r = Rig(vehicle)
        r.upload([item(LOITER_UNLIM, 30, 0, 40), item(WP, 500, 0, 40)])
        r.place(0, 0, 40, landed=vehicle == VEHICLE_TYPE_ROVER)
        r.mode(NavState.AUTO_MISSION)
        r.place(30, 0, 40, landed=vehicle == VEHICLE_TYPE_ROVER)
        r.step(400)
        assert r.result.seq_current == 0 and r.result.seq_reached == -1


# --- RTL and land ----------------------------------------------------------------------------
def test_fixed_wing_rtl_climbs_returns_descends_loiters_and_lands():
    r = Rig(RTL_RETURN_ALT=100.0, RTL_DESCEND_ALT=40.0, RTL_LAND_DELAY=3.0, RTL_LOITER_RAD=120.0)
    r.place(1500, 800, 60)
    r.mode(NavState.AUTO_RTL)
    rtl = r.nav.rtl
    assert rtl.phase == RtlPhase.CLIMB and r.cur.type == SETPOINT_TYPE_LOITER and r.cur.loiter_radius == 80.0
    assert ne(r.cur) == (1500.0, 800.0) and r.cur.alt == pytest.approx(HOME[2] + 100)
    assert "RTL: start return at 588 m (100 m above destination)" in r.texts
    r.place(1500, 720, 89)  # on the circle, 11 m low: still climbing
    r.step()
    assert rtl.phase == RtlPhase.CLIMB
    r.place(1500, 720, 92)
    r.step()
    assert rtl.phase == RtlPhase.RETURN and ne(r.cur) == (0.0, 0.0) and r.cur.loiter_radius == 120.0
    assert ne(r.triplet.previous) == (1500.0, 720.0) and r.cur.alt == pytest.approx(HOME[2] + 100)
    r.place(125, 0, 100)  # within NAV_ACC_RAD + RTL_LOITER_RAD
    r.step()
    tr = r.triplet
    assert rtl.phase == RtlPhase.DESCEND and tr.current.alt == pytest.approx(HOME[2] + 40)
    assert tr.next.type == SETPOINT_TYPE_LAND and ne(tr.next) == (0.0, 0.0) and not tr.previous.valid
    r.place(0, 120, 45)
    r.step()
    assert rtl.phase == RtlPhase.HOLD and r.cur.type == SETPOINT_TYPE_LOITER
    r.step(56)  # 2.8 s of RTL_LAND_DELAY
    assert rtl.phase == RtlPhase.HOLD
    r.step(6)
    tr = r.triplet
    assert rtl.phase == RtlPhase.TO_LAND and tr.current.type == SETPOINT_TYPE_POSITION
    assert ne(tr.current) == (0.0, 0.0) and tr.current.alt == pytest.approx(HOME[2] + 40)
    assert not tr.previous.valid
    r.place(5, 5, 40)
    r.step()
    tr = r.triplet
    assert rtl.phase == RtlPhase.LAND and tr.current.type == SETPOINT_TYPE_LAND
    assert ne(tr.current) == (0.0, 0.0)
    assert tr.current.alt == pytest.approx(HOME[2]) and tr.current.loiter_radius == 80.0
    assert not tr.previous.valid and "RTL: land at destination" in r.texts  # circular landing


def test_fixed_wing_rtl_already_high_goes_straight_home_and_land_delay_minus_one_stays():
    r = Rig(RTL_RETURN_ALT=60.0, RTL_LAND_DELAY=-1.0)
    r.place(1000, 0, 120)
    r.mode(NavState.AUTO_RTL)
    assert r.nav.rtl.phase == RtlPhase.RETURN and r.cur.alt == pytest.approx(HOME[2] + 120)
    assert "RTL: start return at 608 m (120 m above destination)" in r.texts
    r.place(50, 0, 120)
    r.step()
    assert r.nav.rtl.phase == RtlPhase.DESCEND and r.cur.alt == pytest.approx(HOME[2] + 30)
    r.place(0, 80, 30)
    r.step(200)
    assert r.nav.rtl.phase == RtlPhase.HOLD and r.cur.type == SETPOINT_TYPE_LOITER
    assert "RTL: completed, loitering" in r.texts


def test_rtl_from_the_ground_does_not_fly():
    r = Rig()
    r.place(30, 0, 0, landed=True)
    r.mode(NavState.AUTO_RTL)
    assert r.nav.rtl.phase == RtlPhase.IDLE and r.cur.type == SETPOINT_TYPE_IDLE


def test_rover_rtl_drives_home_and_stops():
    r = Rig(VEHICLE_TYPE_ROVER)
    r.place(50, -20, 0, landed=True)
    r.mode(NavState.AUTO_RTL)
    assert r.cur.type == SETPOINT_TYPE_POSITION and ne(r.cur) == (0.0, 0.0)
    assert ne(r.triplet.previous) == (50.0, -20.0)
    r.place(3, 3, 0, landed=True)
    r.step()
    assert r.cur.type == SETPOINT_TYPE_IDLE and ne(r.cur) == (0.0, 0.0)


def test_fixed_wing_land_lands_at_the_current_position():
    r = Rig()
    r.place(400, 200, 50)
    r.mode(NavState.AUTO_LAND)
    tr = r.triplet
    assert tr.current.type == SETPOINT_TYPE_LAND and ne(tr.current) == (400.0, 200.0)
    assert tr.current.alt == pytest.approx(HOME[2]) and tr.current.loiter_radius == 80.0
    assert not tr.previous.valid
    r.place(420, 200, 0, landed=True)
    r.step()
    assert r.cur.type == SETPOINT_TYPE_IDLE


# --- with the commander ----------------------------------------------------------------------
def test_with_the_commander_takeoff_finishes_into_hold_and_mission_end_into_hold():
    params = Parameters([*commander_params.PARAMS, *navigation_params.PARAMS, *navigator_params.PARAMS,
                         *system_params.PARAMS, *mavlink_params.PARAMS])
    params.set("MAV_TYPE", 1)
    params.set("MIS_TAKEOFF_ALT", 30.0)
    r = Rig()
    r.params, r.bus = params, Bus()
    r.nav = Navigator(r.bus, params)
    r.logs = r.bus.subscribe(t.mavlink_log)
    r.acks = r.bus.subscribe(t.vehicle_command_ack)
    r._triplets = r.bus.subscribe(t.position_setpoint_triplet)
    r.bus.publish(t.home_position, HomePosition(0, HOME[0], HOME[1], HOME[2], valid_alt=True, valid_hpos=True,
                                                valid_lpos=True))
    commander = Commander(r.bus, params)

    def tick(n: int = 1) -> None:
        for _ in range(n):
            lat, lon = PROJ.reproject(r.north, r.east)
            now = r.now_us
            r.bus.publish(t.vehicle_global_position, VehicleGlobalPosition(
                now, lat=lat, lon=lon, alt=r.alt, lat_lon_valid=True, alt_valid=True))
            r.bus.publish(t.vehicle_local_position, VehicleLocalPosition(
                now, xy_valid=True, z_valid=True, v_xy_valid=True, v_z_valid=True, x=r.north, y=r.east,
                z=HOME[2] - r.alt, xy_global=True, z_global=True, ref_timestamp_us=1, ref_lat=HOME[0],
                ref_lon=HOME[1], ref_alt=HOME[2]))
            r.bus.publish(t.vehicle_land_detected, VehicleLandDetected(now, landed=r.landed,
                                                                       maybe_landed=r.landed,
                                                                       ground_contact=r.landed))
            r.bus.publish(t.vehicle_attitude, VehicleAttitude(now))
            r.bus.publish(t.vehicle_angular_velocity, VehicleAngularVelocity(now))
            commander.update(now)
            r.nav.update(now)
            r.now_us += 50_000

    tick(20)
    status = r.bus.latest(t.vehicle_status)
    assert status.vehicle_type == VEHICLE_TYPE_FIXED_WING
    r.bus.publish(t.vehicle_command, VehicleCommand(r.now_us, 400, 1.0))
    tick(2)
    r.bus.publish(t.vehicle_command, VehicleCommand(r.now_us, 22))
    tick(2)
    assert r.bus.latest(t.vehicle_status).armed
    assert r.bus.latest(t.vehicle_status).nav_state == NavState.AUTO_TAKEOFF
    assert r.cur.type == SETPOINT_TYPE_TAKEOFF
    r.place(200, 0, 31)
    tick(3)
    assert r.bus.latest(t.vehicle_status).nav_state == NavState.AUTO_LOITER
    assert r.cur.type == SETPOINT_TYPE_LOITER and ne(r.cur) == (0.0, 0.0)
    r.bus.publish(t.mission, Mission(r.now_us, count=1, mission_id=3, items=(item(WP, 500, 0, 30),)))
    tick(2)
    r.bus.publish(t.vehicle_command, VehicleCommand(r.now_us, 176, 1, 4, 4))  # DO_SET_MODE auto mission
    tick(2)
    assert r.bus.latest(t.vehicle_status).nav_state == NavState.AUTO_MISSION
    r.place(505, 0, r.cur.alt - HOME[2])  # the commander's home is where it armed
    tick(3)
    assert r.bus.latest(t.vehicle_status).nav_state == NavState.AUTO_LOITER
    assert r.cur.type == SETPOINT_TYPE_LOITER and ne(r.cur) == (500.0, 0.0)


# --- fixed-wing landing feasibility ------------------------------------------------------------
@pytest.mark.parametrize(("items", "texts"), [
    ([item(WP, 300, 0, 30), item(LAND, 600, 0, 0)],
     ["Mission rejected: the landing glide slope is steeper than the vehicle setting of 5.0 degrees.",
      "Reduce the glide slope, lower the entrance altitude 26 meters, or increase the landing approach "
      "distance 337 meters."]),
    ([item(WP, 300, 0, 0), item(LAND, 600, 0, 0)],
     ["Mission rejected: the approach waypoint must be above the landing point."]),
    ([item(LOITER_TO_ALT, 300, 0, 20, p3=80), item(LAND, 350, 0, 0)],
     ["Mission rejected: the landing point must be outside the orbit radius."]),
    ([item(WP, 300, 0, 20), do(DO_CHANGE_SPEED, p2=15, p7=600), item(LAND, 900, 0, 0)],
     ["Mission rejected: unsupported landing approach entrance waypoint type. Only ORBIT_TO_ALT or WAYPOINT "
      "allowed."]),
    ([do(DO_LAND_START), item(WP, 300, 0, 20), do(DO_LAND_START), item(LAND, 900, 0, 0)],
     ["Mission rejected: more than one land start."]),
    ([item(WP, 300, 0, 20), do(DO_LAND_START), do(RTL)],
     ["Mission rejected: land start item before RTL item not possible."]),
    ([item(WP, 300, 0, 20), item(LAND, 900, 0, 0), do(DO_LAND_START)],
     ["Mission rejected: invalid land start."]),
])
def test_fixed_wing_missions_with_a_bad_landing_are_rejected_with_px4s_texts(items, texts):
    r = Rig()
    r.place(0, 0, 0, landed=True)
    r.step()
    r.upload(items)
    assert not r.result.valid and r.texts == texts


def test_the_landing_checks_are_fixed_wing_only_and_a_tangent_approach_counts_from_the_circle():
    steep = [item(WP, 300, 0, 30), item(LAND, 600, 0, 0)]
    r = Rig(VEHICLE_TYPE_ROVER)
    r.place(0, 0, 0, landed=True)
    r.step()
    r.upload(steep)
    assert r.result.valid
    r = Rig()
    r.place(0, 0, 0, landed=True)
    r.step()
    r.upload([item(LOITER_TO_ALT, 0, 0, 25, p3=-80), item(LAND, 300, 0, 0)])  # 25 m over 289 m: 4.9°
    assert r.result.valid and not r.texts


def test_fixed_wing_rtl_flies_the_mission_landing_for_rtl_type_1_and_the_closer_one_for_3():
    plan = [item(WP, 600, 0, 60), do(DO_LAND_START), item(WP, 600, 500, 25), item(LAND, 200, 500, 0)]
    r = Rig(RTL_TYPE=1)
    r.upload(plan)
    r.place(900, -300, 80)
    r.mode(NavState.AUTO_RTL)
    tr = r.triplet
    assert tr.current.type == SETPOINT_TYPE_POSITION and ne(tr.current) == (600.0, 500.0)
    assert tr.next.type == SETPOINT_TYPE_LAND and r.result.seq_current == 0  # the mission's own progress
    r.place(600, 495, 27)
    r.step()
    assert r.cur.type == SETPOINT_TYPE_LAND and ne(r.cur) == (200.0, 500.0)
    r0 = Rig(RTL_TYPE=0)
    r0.upload(plan)
    r0.place(900, -300, 80)
    r0.mode(NavState.AUTO_RTL)
    assert r0.cur.type == SETPOINT_TYPE_LOITER and ne(r0.cur) == (0.0, 0.0)
    for where, landing in (((700, 500, 80), True), ((50, -50, 80), False)):
        r3 = Rig(RTL_TYPE=3)
        r3.upload(plan)
        r3.place(*where)
        r3.mode(NavState.AUTO_RTL)
        assert (ne(r3.cur) == (600.0, 500.0)) == landing
