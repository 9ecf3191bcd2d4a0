import math

import pytest

from fcu.msg import ManualControlSetpoint, NavState, TrajectorySetpoint, VehicleLocalPosition
from fcu.msg import topics as t
from fcu.msg.manual import SOURCE_MAVLINK_0
from fcu.navigation.tasks import AutoLand, AutoLoiter, Descend, ManualPosition, TaskState
from fcu.navigation.tasks.base import MPC_DEFAULTS
from fcu.navigation.tasks.land import land_speed
from fcu.navigation.tasks.rtl import return_height
from fcu.navigation.tasks.takeoff import AutoTakeoff

P = {
    **MPC_DEFAULTS,
    "MIS_TAKEOFF_ALT": 2.5,
    "NAV_MC_ALT_RAD": 0.8,
    "MPC_TKO_SPEED": 1.5,
    "MPC_LAND_SPEED": 0.7,
    "MPC_Z_V_AUTO_DN": 1.5,
    "MPC_Z_V_AUTO_UP": 3.0,
    "MPC_LAND_ALT1": 10.0,
    "MPC_LAND_ALT2": 5.0,
    "MPC_XY_CRUISE": 5.0,
    "MPC_VEL_MANUAL": 10.0,
    "MPC_Z_VEL_MAX_UP": 3.0,
    "MPC_Z_VEL_MAX_DN": 1.5,
    "MPC_HOLD_DZ": 0.1,
    "MPC_MAN_Y_MAX": 150.0,
    "RTL_RETURN_ALT": 60.0,
    "NAV_ACC_RAD": 10.0,
    "RTL_CONE_ANG": 45,
    "RTL_MIN_DIST": 10.0,
}


def state(x=0.0, y=0.0, z=0.0, heading=0.0, manual=None, landed=False) -> TaskState:
    return TaskState(
        lpos=VehicleLocalPosition(
            0,
            xy_valid=True,
            z_valid=True,
            v_xy_valid=True,
            v_z_valid=True,
            x=x,
            y=y,
            z=z,
            heading=heading,
            ref_alt=400.0,
        ),
        param=P.__getitem__,
        manual=manual,
        landed=landed,
    )


def test_loiter_holds_entry_position():
    task = AutoLoiter()
    task.activate(0, state(3.0, 4.0, -10.0, heading=1.0))
    sp = task.update(20_000, state(3.5, 4.2, -9.0))
    assert sp.position_ned == (3.0, 4.0, -10.0) and sp.yaw == 1.0


def test_position_hold_without_sticks_and_stick_velocity():
    task = ManualPosition()
    task.activate(0, state(1.0, 2.0, -5.0))
    sp = task.update(20_000, state(1.0, 2.0, -5.0))
    assert sp.position_ned == (1.0, 2.0, -5.0) and sp.velocity_ned == (0.0, 0.0, 0.0)
    m = ManualControlSetpoint(0, valid=True, data_source=SOURCE_MAVLINK_0, pitch=1.0, throttle=0.0)
    sp = task.update(40_000, state(1.0, 2.0, -5.0, heading=math.pi / 2, manual=m))
    assert math.isnan(sp.position_ned[0])
    # forward = east, slewed at MPC_ACC_HOR 3 m/s² over the 20 ms step, with that as feed-forward
    assert abs(sp.velocity_ned[0]) < 1e-9 and abs(sp.velocity_ned[1] - 0.06) < 1e-9
    assert abs(sp.acceleration_ned[1] - 3.0) < 1e-6
    assert sp.position_ned[2] == -5.0
    t = 40_000
    for _ in range(200):
        t += 20_000
        sp = task.update(t, state(1.0, 2.0, -5.0, heading=math.pi / 2, manual=m))
    assert abs(sp.velocity_ned[1] - 10.0) < 1e-9 and sp.acceleration_ned[1] == 0.0  # MPC_VEL_MANUAL
    # sticks released: brakes at MPC_ACC_HOR, then locks the position where it is then
    m0 = ManualControlSetpoint(0, valid=True, data_source=SOURCE_MAVLINK_0, throttle=0.0)
    for _ in range(170):
        t += 20_000
        sp = task.update(t, state(1.0, 30.0, -5.0, heading=math.pi / 2, manual=m0))
        assert sp.velocity_ned[1] >= 0.0
    assert sp.position_ned[:2] == (1.0, 30.0) and sp.velocity_ned[:2] == (0.0, 0.0)


def test_acro_rates_and_stabilized_attitude_from_sticks():
    from fcu.navigation.tasks.manual import Acro, Stabilized, superexpo, throttle_curve

    assert superexpo(1.0, 0.69, 0.7) == 1.0 and superexpo(0.0, 0.69, 0.7) == 0.0
    assert abs(superexpo(0.5, 0.69, 0.7) - (0.31 * 0.5 + 0.69 * 0.125) * 0.3 / 0.65) < 1e-12
    m = ManualControlSetpoint(0, valid=True, data_source=SOURCE_MAVLINK_0, roll=1.0, pitch=1.0, yaw=-1.0,
                              throttle=0.0)
    sp = Acro().update(0, state(manual=m))
    assert (math.degrees(sp.roll), math.degrees(sp.pitch), math.degrees(sp.yaw)) == pytest.approx(
        (720.0, -720.0, -540.0))
    assert sp.thrust_body == (0.0, 0.0, -0.5)
    # Stabilized thrust curve: (-1, MPC_MANTHR_MIN) (0, hover) (1, MPC_THR_MAX); 0 minimum landed
    assert throttle_curve(-1.0, state()) == pytest.approx(0.08)
    assert throttle_curve(0.0, state()) == pytest.approx(0.5)
    assert throttle_curve(1.0, state()) == pytest.approx(1.0)
    assert throttle_curve(-1.0, state(landed=True)) == 0.0
    task = Stabilized()
    task.activate(0, state(heading=1.0))
    m = ManualControlSetpoint(0, valid=True, data_source=SOURCE_MAVLINK_0, roll=1.0, throttle=0.0)
    sp = task.update(20_000, state(heading=1.0, manual=m))
    w, x, y, z = sp.q_d
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    assert math.degrees(roll) == pytest.approx(35.0) and yaw == pytest.approx(1.0)
    assert sp.thrust_body == (0.0, 0.0, pytest.approx(-0.5))


def test_land_and_descend_setpoints():
    task = AutoLand()
    task.activate(0, state(5.0, 6.0, -20.0))
    sp = task.update(20_000, state(5.5, 6.0, -3.0))
    assert sp.position_ned[:2] == (5.0, 6.0) and math.isnan(sp.position_ned[2])
    assert sp.velocity_ned[2] == 0.7
    assert land_speed(20.0, P.__getitem__) == 1.5 and abs(land_speed(7.5, P.__getitem__) - 1.1) < 1e-9
    d = Descend()
    d.activate(0, state())
    sp = d.update(1, state())
    assert sp.velocity_ned[2] == 0.7 and sp.acceleration_ned[:2] == (0.0, 0.0)
    assert math.isnan(sp.acceleration_ned[2]) and math.isnan(sp.position_ned[2])


def test_descend_without_vertical_velocity_uses_fixed_downward_acceleration():
    d = Descend()
    blind = state()
    blind.lpos.v_z_valid = False
    d.activate(0, blind)
    sp = d.update(1, blind)
    assert math.isnan(sp.velocity_ned[2]) and sp.acceleration_ned == (0.0, 0.0, 0.15)


def test_takeoff_target_and_texts():
    task = AutoTakeoff()
    task.activate(0, state(z=0.0))
    assert task.target_z == -2.5 and task.texts[-1][0] == "Using minimum takeoff altitude: 2.50 m"
    task = AutoTakeoff()
    task.requested_alt_amsl = 401.0
    s = state(z=0.0)
    from fcu.msg import HomePosition

    s.home = HomePosition(0, alt=400.0, valid_alt=True, valid_hpos=True, valid_lpos=True)
    task.activate(0, s)
    assert task.target_z == -2.5 and task.texts[-1][1] == 2  # CRITICAL: raised to the minimum
    task = AutoTakeoff()
    task.requested_alt_amsl = 410.0
    task.activate(0, s)
    assert task.target_z == -10.0 and task.texts == []


def test_rtl_return_height_cone():
    assert return_height(100.0, 5.0, P.__getitem__) == 60.0
    assert return_height(100.0, 80.0, P.__getitem__) == 80.0
    assert return_height(5.0, 1.0, P.__getitem__) == 10.0  # within NAV_ACC_RAD: 2 x distance
    assert abs(return_height(10.0, 1.0, P.__getitem__) - 20.0) < 1e-9  # cone limited, >= 2 x NAV_ACC_RAD
    assert return_height(100.0, 1.0, dict(P, RTL_RETURN_ALT=15.0).__getitem__) == 15.0
    assert return_height(100.0, 1.0, dict(P, RTL_CONE_ANG=0).__getitem__) == 60.0


def test_fmm_publishes_nothing_in_offboard(sim):
    sim.bus.publish(
        t.offboard_control_mode,
        __import__("fcu.msg", fromlist=["OffboardControlMode"]).OffboardControlMode(
            timestamp_us=sim.now_us, position=True
        ),
    )
    sim.step()
    sim.command(400, 1.0, 0.0)
    sim.command(176, 1.0, 6.0)
    sim.run_s(0.1)
    gen = sim.bus.generation(t.trajectory_setpoint)
    sim.bus.publish(
        t.offboard_control_mode,
        __import__("fcu.msg", fromlist=["OffboardControlMode"]).OffboardControlMode(
            timestamp_us=sim.now_us, position=True
        ),
    )
    sim.run_s(0.2)
    assert sim.status.nav_state == NavState.OFFBOARD
    assert sim.bus.generation(t.trajectory_setpoint) == gen


def test_fmm_publishes_in_hold_when_armed_only(sim):
    assert sim.bus.generation(t.trajectory_setpoint) == 0
    sim.command(400, 1.0, 0.0)
    sim.run_s(0.1)
    sp = sim.bus.latest(t.trajectory_setpoint)
    assert isinstance(sp, TrajectorySetpoint) and sp.position_ned == (0.0, 0.0, 0.0)
