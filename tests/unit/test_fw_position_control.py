"""fw_pos_control (PX4 v1.15 FixedwingPositionControl) as a module: the triplet published by hand,
mode selection, takeoff (launch detection, runway), loiter, idle, landing flare, Offboard as the
firmware flies it, and the doc-strict fixed-wing setpoint types."""

from __future__ import annotations

import math

import pytest

from fcu.bus import Bus
from fcu.control.fw.position_control import FixedwingPositionControl, FwPosCtrlMode
from fcu.control.fw.takeoff import STATE_FLYING, STATE_WAITING_FOR_LAUNCH, RunwayTakeoffState
from fcu.control.mc.control_math import q_to_euler
from fcu.geo import MapProjection
from fcu.msg.airspeed import AirspeedValidated
from fcu.msg.estimate import VehicleAttitude, VehicleLocalPosition
from fcu.msg.offboard import TrajectorySetpoint
from fcu.msg.position_setpoint import (
    SETPOINT_TYPE_IDLE,
    SETPOINT_TYPE_LAND,
    SETPOINT_TYPE_LOITER,
    SETPOINT_TYPE_POSITION,
    SETPOINT_TYPE_TAKEOFF,
    PositionSetpoint,
    PositionSetpointTriplet,
)
from fcu.msg.status import VehicleControlMode, VehicleLandDetected, VehicleStatus
from fcu.msg.topics import (
    airspeed_validated,
    orbit_status,
    position_setpoint_triplet,
    trajectory_setpoint,
    vehicle_attitude,
    vehicle_attitude_setpoint,
    vehicle_control_mode,
    vehicle_land_detected,
    vehicle_local_position,
    vehicle_status,
)
from fcu.offboard.doc_strict import DocStrictFwSetpoint, doc_strict_fw_setpoint
from fcu.params import Parameters
from fcu.params.registry import fcu_definitions

HOME = (47.397742, 8.545594, 488.0)
PROJ = MapProjection(HOME[0], HOME[1])
TICK = 20_000


def sp(kind: int, north: float, east: float, alt_rel: float, **kw) -> PositionSetpoint:
    lat, lon = PROJ.reproject(north, east)
    return PositionSetpoint(valid=True, type=kind, lat=lat, lon=lon, alt=HOME[2] + alt_rel, **kw)


class Rig:
    def __init__(self, **params: float) -> None:
        self.bus = Bus()
        self.params = Parameters(fcu_definitions())
        for k, v in params.items():
            self.params.set(k, v)
        self.m = FixedwingPositionControl(self.bus, self.params)
        self.t = 0
        self.pos = [0.0, 0.0, -50.0]
        self.vel = [15.0, 0.0, 0.0]
        self.accel_x = 0.0
        self.airspeed = 15.0
        self.bus.publish(vehicle_status, VehicleStatus(0, vehicle_type=2))
        self.landed(False)
        self.mode(auto=True)

    def landed(self, landed: bool) -> None:
        self.bus.publish(vehicle_land_detected, VehicleLandDetected(
            self.t, landed=landed, maybe_landed=landed, ground_contact=landed))

    def mode(self, auto=False, offboard=False, manual=False, position=True, velocity=True,
             armed=True) -> None:
        self.bus.publish(vehicle_control_mode, VehicleControlMode(
            self.t, flag_armed=armed, flag_control_auto_enabled=auto, flag_control_offboard_enabled=offboard,
            flag_control_manual_enabled=manual, flag_control_position_enabled=position,
            flag_control_velocity_enabled=velocity, flag_control_altitude_enabled=True,
            flag_control_climb_rate_enabled=True, flag_control_attitude_enabled=True,
            flag_control_rates_enabled=True))

    def triplet(self, current: PositionSetpoint, previous: PositionSetpoint | None = None) -> None:
        self.bus.publish(position_setpoint_triplet, PositionSetpointTriplet(
            self.t, previous=previous or PositionSetpoint(), current=current))

    def step(self, n: int = 1, move: bool = False) -> None:
        for _ in range(n):
            self.t += TICK
            if move:
                for i in range(3):
                    self.pos[i] += self.vel[i] * TICK * 1e-6
            heading = math.atan2(self.vel[1], self.vel[0])
            self.bus.publish(vehicle_attitude, VehicleAttitude(self.t, q=(math.cos(heading / 2), 0.0, 0.0,
                                                                          math.sin(heading / 2))))
            self.bus.publish(airspeed_validated, AirspeedValidated(self.t, self.airspeed, self.airspeed,
                                                                   self.airspeed, True, 1))
            self.bus.publish(vehicle_local_position, VehicleLocalPosition(
                self.t, self.t, True, True, True, True, self.pos[0], self.pos[1], self.pos[2], *self.vel,
                ax=self.accel_x, heading=heading, xy_global=True, z_global=True, ref_lat=HOME[0],
                ref_lon=HOME[1], ref_alt=HOME[2]))
            self.m.update(self.t)

    def att(self) -> tuple[float, float, float, float]:
        a = self.bus.latest(vehicle_attitude_setpoint)
        assert a is not None
        roll, pitch, yaw = q_to_euler(a.q_d)
        return roll, pitch, yaw, a.thrust_body[0]


def test_loiter_setpoint_circles_its_centre_in_the_given_direction():
    r = Rig()
    r.pos, r.vel = [80.0, 0.0, -50.0], [0.0, 15.0, 0.0]  # on the NAV_LOITER_RAD circle, heading east
    r.triplet(sp(SETPOINT_TYPE_LOITER, 0.0, 0.0, 50.0))
    r.step(60)
    assert r.m.mode == FwPosCtrlMode.AUTO and r.m.position_sp_type == SETPOINT_TYPE_LOITER
    assert r.m.npfg.closest_point_on_path == pytest.approx((80.0, 0.0), abs=1e-6)
    steady = math.atan(15.0 ** 2 / 80.0 / 9.80665)
    assert r.att()[0] == pytest.approx(steady, abs=math.radians(3.0))  # clockwise: right bank
    r.pos, r.vel = [120.0, 0.0, -50.0], [0.0, -15.0, 0.0]
    r.triplet(sp(SETPOINT_TYPE_LOITER, 0.0, 0.0, 50.0, loiter_radius=120.0,
                 loiter_direction_counter_clockwise=True))
    r.step(60)
    assert r.m.npfg.closest_point_on_path == pytest.approx((120.0, 0.0), abs=1e-6)
    steady = math.atan(15.0 ** 2 / 120.0 / 9.80665)
    assert r.att()[0] == pytest.approx(-steady, abs=math.radians(3.0))
    orbit = r.bus.latest(orbit_status)
    assert orbit.radius == -120.0 and orbit.z == pytest.approx(HOME[2] + 50.0) and orbit.yaw_behaviour == 3


def test_position_setpoint_laterally_reached_but_far_below_becomes_a_loiter():
    r = Rig()
    r.triplet(sp(SETPOINT_TYPE_POSITION, 1.0, 0.0, 100.0))
    r.step(3)  # the switch distance needs one guidance step (track error bound)
    assert r.m.position_sp_type == SETPOINT_TYPE_LOITER  # 50 m > NAV_FW_ALT_RAD, within the switch distance
    r.triplet(sp(SETPOINT_TYPE_POSITION, 1000.0, 0.0, 100.0))
    r.step(2)
    assert r.m.position_sp_type == SETPOINT_TYPE_LOITER  # PX4: no way out before the altitude is reached
    r.pos[2] = -95.0
    r.step(2)
    assert r.m.position_sp_type == SETPOINT_TYPE_POSITION
    fresh = Rig()
    fresh.triplet(sp(SETPOINT_TYPE_POSITION, 1000.0, 0.0, 100.0))
    fresh.step(3)
    assert fresh.m.position_sp_type == SETPOINT_TYPE_POSITION


def test_position_setpoint_to_the_east_banks_right_and_sets_the_altitude():
    r = Rig()
    r.triplet(sp(SETPOINT_TYPE_POSITION, 0.0, 1000.0, 60.0))
    r.step(50)
    roll, _, _, _ = r.att()
    assert roll > math.radians(10.0)
    assert r.m.altitude_sp == pytest.approx(HOME[2] + 60.0)
    assert r.m.airspeed_sp == pytest.approx(15.0)  # FW_AIRSPD_TRIM


def test_idle_setpoint_zero_throttle_wings_level():
    r = Rig()
    r.triplet(PositionSetpoint(valid=True, type=SETPOINT_TYPE_IDLE))
    r.step(5)
    roll, pitch, _, thr = r.att()
    assert (roll, pitch, thr) == (pytest.approx(0.0), pytest.approx(0.0), 0.0)


def test_launch_detection_holds_idle_until_the_throw():
    r = Rig(FW_LAUN_DETCN_ON=1, FW_THR_IDLE=0.1)
    r.pos, r.vel = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    r.landed(True)
    r.triplet(sp(SETPOINT_TYPE_TAKEOFF, 0.0, 0.0, 50.0))
    r.step(100)
    assert r.m.mode == FwPosCtrlMode.AUTO_TAKEOFF and r.m.launch_state == STATE_WAITING_FOR_LAUNCH
    _, pitch, _, thr = r.att()
    assert thr == pytest.approx(0.1) and pitch == pytest.approx(math.radians(10.0))  # FW_TKO_PITCH_MIN
    r.accel_x = 40.0  # > FW_LAUN_AC_THLD for > FW_LAUN_AC_T
    r.step(5)
    assert r.m.launch_state == STATE_FLYING
    assert r.m.altitude_sp == pytest.approx(HOME[2] + 50.0 + 10.0)  # clearance + 10 m buffer


def test_takeoff_without_launch_detection_flies_at_once():
    r = Rig()
    r.triplet(sp(SETPOINT_TYPE_TAKEOFF, 0.0, 0.0, 50.0))
    r.step(3)
    assert r.m.launch_state == STATE_FLYING and r.m.altitude_sp == pytest.approx(HOME[2] + 60.0)


def test_runway_takeoff_ramps_throttle_holds_the_runway_then_rotates():
    r = Rig(RWTO_TKOFF=1, RWTO_PSP=3.0)
    r.pos, r.vel, r.airspeed = [0.0, 0.0, 0.0], [0.001, 0.0, 0.0], 0.0
    r.landed(True)
    r.triplet(sp(SETPOINT_TYPE_TAKEOFF, 0.0, 0.0, 50.0))
    r.step(50)  # 1 s of the 2 s ramp
    roll, pitch, _, thr = r.att()
    assert r.m.runway.state == RunwayTakeoffState.THROTTLE_RAMP
    assert thr == pytest.approx(0.5, abs=0.03) and roll == 0.0 and pitch == pytest.approx(math.radians(3.0))
    r.step(60)
    assert r.m.runway.state == RunwayTakeoffState.CLAMPED_TO_RUNWAY and r.att()[3] == 1.0
    r.airspeed = 9.5  # > 0.9 x FW_AIRSPD_MIN (takeoff airspeed = min airspeed)
    r.step(2)
    assert r.m.runway.state == RunwayTakeoffState.CLIMBOUT
    r.pos[2] = -45.0
    r.step(2)
    assert r.m.runway.state == RunwayTakeoffState.CLIMBOUT  # 45 m < the 50 m clearance altitude
    r.pos[2] = -51.0
    r.step(2)
    assert r.m.runway.state == RunwayTakeoffState.FLY


def test_circular_landing_flares_below_the_flare_altitude_and_idles():
    r = Rig(FW_THR_IDLE=0.05)
    r.triplet(sp(SETPOINT_TYPE_LAND, 0.0, 0.0, 0.0))
    r.pos, r.vel = [0.0, 0.0, -20.0], [15.0, 0.0, 1.0]
    r.step(10)
    assert r.m.mode == FwPosCtrlMode.AUTO_LANDING_CIRCULAR and not r.m.flaring
    r.pos[2] = -0.8  # below max(FW_LND_FLALT 0.5, FW_LND_FL_TIME 1 s x 1 m/s)
    r.step(1)
    assert r.m.flaring
    r.step(60)  # > FW_LND_FL_TIME: throttle at idle, pitch within the flare limits
    _, pitch, _, thr = r.att()
    assert thr <= 0.05 + 1e-9
    assert math.radians(2.5) - 1e-6 <= pitch <= math.radians(15.0) + 1e-6


def test_straight_landing_with_a_previous_waypoint():
    r = Rig()
    r.triplet(sp(SETPOINT_TYPE_LAND, 500.0, 0.0, 0.0), previous=sp(SETPOINT_TYPE_POSITION, 0.0, 0.0, 30.0))
    r.pos = [100.0, 0.0, -30.0]
    r.step(5)
    assert r.m.mode == FwPosCtrlMode.AUTO_LANDING_STRAIGHT
    # the slope runs from the previous waypoint (30 m) to the land point: 30 m over 500 m, under
    # FW_LND_ANG (5 deg); 400 m before touchdown the setpoint is 24 m, 100 m before it 6 m
    assert r.m.altitude_sp == pytest.approx(HOME[2] + 24.0, abs=0.01)
    r.pos = [400.0, 0.0, -30.0]
    r.step(1)
    assert r.m.altitude_sp == pytest.approx(HOME[2] + 6.0, abs=0.01)
    steep = Rig()
    steep.triplet(sp(SETPOINT_TYPE_LAND, 200.0, 0.0, 0.0),
                  previous=sp(SETPOINT_TYPE_POSITION, 0.0, 0.0, 30.0))
    steep.pos = [0.0, 0.0, -30.0]
    steep.step(1)  # 30 m over 200 m is steeper than 5 deg: the approach is stretched to 343 m
    assert steep.m.altitude_sp == pytest.approx(HOME[2] + 200.0 * math.tan(math.radians(5.0)), abs=0.05)


def test_offboard_position_is_flown_towards_and_past():
    r = Rig()
    r.mode(offboard=True)
    r.step(1)
    r.bus.publish(trajectory_setpoint, TrajectorySetpoint(r.t, position_ned=(300.0, 0.0, -60.0)))
    r.step(1)
    assert r.m.mode == FwPosCtrlMode.AUTO and r.m.position_sp_type == SETPOINT_TYPE_POSITION
    assert r.m.npfg.closest_point_on_path == pytest.approx((300.0, 0.0), abs=1e-6)
    assert r.m.altitude_sp == pytest.approx(HOME[2] + 60.0)
    r.pos = [350.0, 0.0, -60.0]  # past it: it turns back
    r.step(20)
    assert abs(r.att()[0]) > math.radians(20.0)


def test_offboard_without_position_or_velocity_publishes_nothing():
    r = Rig()
    r.mode(offboard=True)
    r.step(1)
    r.bus.publish(trajectory_setpoint, TrajectorySetpoint(r.t, acceleration_ned=(1.0, 0.0, 0.0)))
    r.step(3)
    assert r.m.mode == FwPosCtrlMode.OTHER and r.bus.latest(vehicle_attitude_setpoint) is None


@pytest.mark.parametrize(("kind", "gliding", "mode"), [
    (SETPOINT_TYPE_LOITER, False, FwPosCtrlMode.AUTO),
    (SETPOINT_TYPE_TAKEOFF, False, FwPosCtrlMode.AUTO_TAKEOFF),
    (SETPOINT_TYPE_LAND, False, FwPosCtrlMode.AUTO_LANDING_CIRCULAR),
    (SETPOINT_TYPE_IDLE, False, FwPosCtrlMode.AUTO),
    (SETPOINT_TYPE_POSITION, True, FwPosCtrlMode.AUTO),
])
def test_doc_strict_fixed_wing_setpoint_types_are_executed(kind, gliding, mode):
    r = Rig()
    r.mode(offboard=True)
    r.step(1)
    stamp = r.t
    r.bus.publish(doc_strict_fw_setpoint, DocStrictFwSetpoint(stamp, kind, gliding, 0))
    r.bus.publish(trajectory_setpoint, TrajectorySetpoint(stamp, position_ned=(200.0, 0.0, -60.0),
                                                          velocity_ned=(0.0, 0.0, 0.0)))
    r.step(2)
    assert r.m.mode == mode
    if kind == SETPOINT_TYPE_LOITER:
        assert r.m.position_sp_type == SETPOINT_TYPE_LOITER
        assert r.m.npfg.closest_point_on_path == pytest.approx((120.0, 0.0), abs=1e-6)  # 80 m around it
    if kind == SETPOINT_TYPE_IDLE:
        assert r.att()[3] == 0.0 and r.att()[0] == pytest.approx(0.0)
    if gliding:
        assert r.m.position_setpoint.gliding_enabled and r.att()[3] == 0.0


def test_firmware_offboard_ignores_the_type_bits():
    r = Rig()
    r.mode(offboard=True)
    r.step(1)
    r.bus.publish(trajectory_setpoint, TrajectorySetpoint(r.t, position_ned=(200.0, 0.0, -60.0),
                                                          velocity_ned=(0.0, 0.0, 0.0)))
    r.step(2)  # a loiter mask (12288) without doc-strict: position + zero velocity
    assert r.m.position_sp_type == SETPOINT_TYPE_POSITION and r.m.mode == FwPosCtrlMode.AUTO


def test_manual_altitude_sticks_to_height_rate_and_roll():
    r = Rig()
    r.mode(manual=True, position=False, velocity=False)
    from fcu.msg.manual import ManualControlSetpoint
    from fcu.msg.topics import manual_control_setpoint
    r.bus.publish(manual_control_setpoint, ManualControlSetpoint(r.t, valid=True, roll=0.5, pitch=0.0,
                                                                 throttle=0.0))
    r.step(25)  # FW_PN_R_SLEW_MAX 90 deg/s
    assert r.m.mode == FwPosCtrlMode.MANUAL_ALTITUDE
    assert r.att()[0] == pytest.approx(0.5 * math.radians(50.0), abs=math.radians(2.0))
    assert r.m._manual_height_rate(1.0) == pytest.approx(-2.0)  # full forward: FW_T_SINK_R_SP
    assert r.m._manual_height_rate(-1.0) == pytest.approx(3.0)  # full back: FW_T_CLMB_R_SP
    assert r.m._manual_height_rate(0.05) == 0.0


def test_do_change_speed_sets_the_airspeed_with_the_slew_rate():
    from fcu.msg.commands import VehicleCommand
    from fcu.msg.topics import vehicle_command
    r = Rig()
    r.triplet(sp(SETPOINT_TYPE_LOITER, 0.0, 0.0, 50.0))
    r.step(10)
    assert r.m.airspeed_sp == pytest.approx(15.0)
    r.bus.publish(vehicle_command, VehicleCommand(r.t, 178, 0.0, 18.0))
    r.step(100)  # 2 s at ASPD_SP_SLEW_RATE 1 m/s²
    assert r.m.airspeed_sp == pytest.approx(17.0, abs=0.05)
    r.step(100)
    assert r.m.airspeed_sp == pytest.approx(18.0)
    r.bus.publish(vehicle_command, VehicleCommand(r.t, 178, 1.0, 5.0))  # ground speed: not ours
    r.step(10)
    assert r.m.airspeed_sp == pytest.approx(18.0)


def test_manual_position_holds_the_course_line_with_sticks_centred():
    from fcu.msg.manual import ManualControlSetpoint
    from fcu.msg.topics import manual_control_setpoint
    r = Rig()
    r.mode(manual=True, position=True, velocity=True)
    r.bus.publish(manual_control_setpoint, ManualControlSetpoint(r.t, valid=True, throttle=0.0))
    r.step(5)  # locks the heading (north) at the current position
    assert r.m.mode == FwPosCtrlMode.MANUAL_POSITION
    r.pos[1] = 40.0  # pushed 40 m east of the held line
    r.step(40)
    assert r.att()[0] < math.radians(-5.0)  # banks left, back to the line
    r.bus.publish(manual_control_setpoint, ManualControlSetpoint(r.t, valid=True, roll=-0.4, throttle=0.0))
    r.step(40)
    assert r.att()[0] == pytest.approx(-0.4 * math.radians(50.0), abs=math.radians(1.0))  # roll stick
