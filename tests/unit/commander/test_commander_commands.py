import math

import pytest

from fcu.commander.command_handler import c_lround_int, c_u8
from fcu.msg import NavState, Severity, VehicleCommand
from fcu.msg import topics as t

ACCEPTED, TEMP_REJECTED, DENIED, UNSUPPORTED, FAILED = 0, 1, 2, 3, 4


def test_unknown_command_unsupported(rig):
    assert rig.command(31000, 1.0) == UNSUPPORTED
    assert rig.command(183, 1.0, 1500.0) == UNSUPPORTED  # DO_SET_SERVO: nobody handles it here


@pytest.mark.parametrize("cmd", [512, 511, 510, 520, 519, 410, 528, 525])
def test_commands_answered_by_mavlink_get_no_commander_ack(rig, cmd):
    assert rig.command(cmd, 33.0) is None


def test_other_target_gets_no_ack(rig):
    rig.bus.publish(
        t.vehicle_command, VehicleCommand(timestamp_us=rig.now_us, command=400, param1=1.0, target_system=7)
    )
    rig.step()
    assert rig.all_acks == [] and not rig.status.armed


def test_takeoff_disarmed_is_accepted_and_does_not_arm(rig):
    assert rig.command(22, *[math.nan] * 6, 500.0) == ACCEPTED
    rig.step()
    assert rig.status.nav_state == NavState.AUTO_TAKEOFF and not rig.status.armed


def test_land_and_rtl_texts(rig):
    rig.arm()
    rig.set_landed(False)
    rig.step()
    assert rig.command(20) == ACCEPTED
    assert ("Returning to launch", Severity.INFO) in rig.texts
    rig.step()
    assert rig.status.nav_state == NavState.AUTO_RTL
    assert rig.command(21) == ACCEPTED
    assert ("Landing at current position", Severity.INFO) in rig.texts
    rig.step()
    assert rig.status.nav_state == NavState.AUTO_LAND


def test_rtl_rejected_without_position_always_reports(rig):
    rig.arm()
    rig.global_ok = False
    rig.run_s(0.3)
    assert rig.command(20) == TEMP_REJECTED
    assert ("Switching to Return is currently not available", Severity.CRITICAL) in rig.texts


def test_reposition_flags(rig):
    assert rig.command(192, -1.0, math.nan) == UNSUPPORTED
    assert rig.command(192, -1.0, 3.0) == UNSUPPORTED
    rig.set_mode(6)
    assert rig.command(192, -1.0, 1.0) == ACCEPTED
    rig.step()
    assert rig.status.nav_state == NavState.AUTO_LOITER


def test_flight_termination(rig):
    assert rig.command(185, 1.0) == DENIED
    rig.arm()
    assert rig.command(185, 0.0) == DENIED
    assert rig.command(185, 1.0) == ACCEPTED
    rig.step()
    assert rig.status.nav_state == NavState.TERMINATION
    assert rig.set_mode(4, 3) == TEMP_REJECTED  # never out of termination


def test_prearm_checks_and_mission_start(rig):
    assert rig.command(401) == ACCEPTED
    assert rig.command(300, 0.0) == DENIED
    assert "Mission start denied! No valid mission" in rig.text_list()


def test_set_mode_decoding(rig):
    assert rig.set_mode(9) == ACCEPTED  # unknown main mode: unchanged, still accepted
    rig.step()
    assert rig.status.nav_state == NavState.AUTO_LOITER
    assert rig.set_mode(4, 7) == TEMP_REJECTED
    assert "Unsupported auto mode" in rig.text_list()
    assert rig.set_mode(3, 2) == ACCEPTED
    rig.step()
    assert rig.status.nav_state == NavState.POSITION_SLOW
    assert rig.set_mode(4, 0) == ACCEPTED
    rig.step()
    assert rig.status.nav_state_user_intention == NavState.AUTO_MISSION
    assert rig.command(176, 64.0 + 16.0) == ACCEPTED  # base mode only: MANUAL_INPUT | STABILIZE
    rig.step()
    assert rig.status.nav_state == NavState.STAB


def test_standard_mode(rig):
    assert rig.command(262, 99.0) == FAILED
    assert rig.command(262, 1.0) == ACCEPTED
    rig.step()
    assert rig.status.nav_state_user_intention == NavState.POSCTL


def test_set_home(rig):
    assert rig.command(179, 1.0) == ACCEPTED
    assert rig.command(179, 0.0, math.nan, math.nan, 0.0, 47.001, 8.0, 410.0) == ACCEPTED
    home = rig.bus.latest(t.home_position)
    assert home.manual_home and abs(home.x - 111.2) < 1.0 and home.z == -10.0
    assert rig.command(179, 0.0) == DENIED


def test_c_casts():
    assert c_lround_int(math.nan, 8) == 0 and c_lround_int(math.inf, 8) == 0
    assert c_lround_int(0.5, 8) == 1 and c_lround_int(-0.5, 8) == -1 and c_lround_int(257.0, 8) == 1
    assert c_lround_int(21196.0, 32) == 21196
    assert c_u8(6.9) == 6 and c_u8(math.nan) == 0 and c_u8(262.0) == 6


def test_orbit_is_the_orbit_mode_for_a_multicopter_and_hold_for_a_fixed_wing(make_rig):
    """PX4's commander: DO_ORBIT switches a multicopter to Orbit; a fixed wing's orbit is its
    loiter, so it goes to Hold (the navigator moves the loiter to the orbit's centre)."""
    mc = make_rig()
    assert mc.arm() == ACCEPTED
    assert mc.command(34, 20.0, 2.0) == ACCEPTED
    mc.step()
    assert mc.status.nav_state == NavState.ORBIT
    from fcu import system_params
    from fcu.commander import params as commander_params
    from fcu.mavlink import params as mavlink_params
    from fcu.params import Parameters
    from tests.unit.commander.conftest import Rig

    params = Parameters([*commander_params.PARAMS, *system_params.PARAMS, *mavlink_params.PARAMS])
    params.set("MAV_TYPE", 1)
    fw = Rig(params)
    fw.set_landed(True)
    fw.run_s(0.5)
    assert fw.arm() == ACCEPTED
    assert fw.command(34, 150.0, 15.0) == ACCEPTED
    fw.step()
    assert fw.status.nav_state == NavState.AUTO_LOITER
