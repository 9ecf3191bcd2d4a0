"""NPFG (PX4 lib/npfg) on a point-mass airplane: line and loiter convergence, signs, limits, wind."""

from __future__ import annotations

import math

import pytest

from fcu.control.fw.npfg import NPFG

G = 9.80665


def fly(n: NPFG, step, pos=(0.0, 0.0), heading=0.0, airspeed=15.0, wind=(0.0, 0.0), seconds=120.0,
        dt=0.02):
    """Coordinated-turn point mass: turn rate = g·tan(roll)/V; returns the final position/heading."""
    x, y, psi = pos[0], pos[1], heading
    for _ in range(int(seconds / dt)):
        vel = (airspeed * math.cos(psi) + wind[0], airspeed * math.sin(psi) + wind[1])
        step(n, (x, y), vel)
        psi += G * math.tan(n.roll_setpoint) / airspeed * dt
        x += vel[0] * dt
        y += vel[1] * dt
    return x, y, psi


def test_line_following_converges_from_100_m_abeam():
    n = NPFG()
    x, y, psi = fly(n, lambda n, p, v: n.navigate_line((0.0, 0.0), (1.0, 0.0), p, v, (0.0, 0.0)),
                    pos=(0.0, 100.0))
    assert abs(y) < 0.5 and abs(math.remainder(psi, 2 * math.pi)) < 0.02
    assert abs(n.signed_track_error) < 0.5 and n.airspeed_ref == pytest.approx(15.0)


def test_vehicle_right_of_a_northbound_line_banks_left_up_to_the_roll_limit():
    n = NPFG()
    n.roll_lim_rad = math.radians(35.0)
    n.navigate_line((0.0, 0.0), (1.0, 0.0), (0.0, 500.0), (15.0, 0.0), (0.0, 0.0))  # flying north
    assert n.roll_setpoint == pytest.approx(-math.radians(35.0))
    assert n.signed_track_error == pytest.approx(500.0)
    assert n.bearing_vec[1] < -0.99  # far off track: head straight for the line (west)


@pytest.mark.parametrize("ccw", [False, True])
def test_loiter_settles_on_the_radius_with_the_steady_bank(ccw):
    n = NPFG()
    x, y, _ = fly(n, lambda n, p, v: n.navigate_loiter((0.0, 0.0), p, 80.0, ccw, v, (0.0, 0.0)),
                  pos=(0.0, 0.0), seconds=180.0)
    assert math.hypot(x, y) == pytest.approx(80.0, abs=1.0)
    steady = math.atan(15.0 ** 2 / 80.0 / G)
    assert n.roll_setpoint == pytest.approx(-steady if ccw else steady, abs=math.radians(2.0))


def test_waypoint_is_flown_through_and_circled_back_to():
    n = NPFG()
    seen_behind = False
    x, y, psi = 0.0, 0.0, 0.0
    for _ in range(int(60 / 0.02)):
        vel = (15.0 * math.cos(psi), 15.0 * math.sin(psi))
        n.navigate_waypoint((200.0, 0.0), (x, y), vel, (0.0, 0.0))
        psi += G * math.tan(n.roll_setpoint) / 15.0 * 0.02
        x += vel[0] * 0.02
        y += vel[1] * 0.02
        seen_behind = seen_behind or x > 210.0
    assert seen_behind  # it overflies the point (PX4's "flower" pattern around a position setpoint)
    assert math.hypot(x - 200.0, y) < 150.0


def test_segment_in_front_of_the_start_point_goes_to_the_start_first():
    n = NPFG()
    n.navigate_waypoints((0.0, 0.0), (100.0, 0.0), (-300.0, 50.0), (15.0, 0.0), (0.0, 0.0))
    assert n.closest_point_on_path == (0.0, 0.0)
    n.navigate_waypoints((0.0, 0.0), (100.0, 0.0), (50.0, 20.0), (15.0, 0.0), (0.0, 0.0))
    assert n.closest_point_on_path == pytest.approx((50.0, 0.0))


def test_switch_distance_is_a_fraction_of_the_track_error_bound():
    n = NPFG()
    n.navigate_line((0.0, 0.0), (1.0, 0.0), (0.0, 0.0), (15.0, 0.0), (0.0, 0.0))
    assert n.track_error_bound == pytest.approx(15.0 * n.time_const)
    assert n.switch_distance(500.0) == pytest.approx(0.32 * n.track_error_bound)
    assert n.switch_distance(1.0) == 1.0


def test_headwind_stronger_than_max_airspeed_commands_max_airspeed_into_the_wind():
    n = NPFG()
    n.airspeed_nom, n.airspeed_max = 15.0, 20.0
    wind = (-25.0, 0.0)
    n.navigate_bearing((0.0, 0.0), 0.0, (15.0 + wind[0], 0.0), wind)
    assert n.feas == pytest.approx(0.0)
    assert n.airspeed_ref == pytest.approx(20.0)
    assert n.air_vel_ref[0] == pytest.approx(20.0)


def test_crosswind_is_crabbed_into():
    n = NPFG()
    wind = (0.0, 5.0)
    n.navigate_bearing((0.0, 0.0), 0.0, (15.0, 0.0), wind)
    ax, ay = n.air_vel_ref
    assert ay == pytest.approx(-5.0) and math.hypot(ax, ay) == pytest.approx(15.0)


def test_can_run_without_wind_needs_forward_ground_speed():
    assert NPFG.can_run((15.0, 0.0), 0.3, 0.0, False) == 1.0
    assert NPFG.can_run((-5.0, 0.0), 0.3, 0.0, False) == 0.0  # pushed backwards
    assert NPFG.can_run((0.5, 0.0), 0.3, 0.0, False) == 0.0  # below 2 x evh
    assert NPFG.can_run((-5.0, 0.0), 0.3, 0.0, True) == 1.0


def test_period_lower_bound_from_the_roll_time_constant():
    n = NPFG()
    n.period, n.roll_time_const = 1.0, 2.0
    n.navigate_line((0.0, 0.0), (1.0, 0.0), (0.0, 0.0), (15.0, 0.0), (0.0, 0.0))
    assert n.adapted_period == pytest.approx(math.pi * 2.0 / 0.7 * 1.5)
