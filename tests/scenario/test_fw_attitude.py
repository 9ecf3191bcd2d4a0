"""Fixed-wing attitude and rate control in closed loop with PX4 SIH's airplane (airframe 10041's
model), over MAVLink in lockstep: the airplane is put in the air at cruise speed (a hand launch
without the throw), then flown in Stabilized (joystick MANUAL_CONTROL) and in Offboard attitude
(SET_ATTITUDE_TARGET).

The tracking tests read the estimator from the ground truth (EMU_EKF_SRC 1) so that they judge
the controllers; the level-flight test flies on the sensor fusion."""

from __future__ import annotations

import math

import pytest

from fcu.control.mc.control_math import q_from_euler, q_to_euler
from fcu.msg import NavState
from fcu.msg.topics import actuator_servos, vehicle_attitude
from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario

MAIN_STABILIZED = 7
MAIN_OFFBOARD = 6
ATT_IGNORE_BODY_RATES = 0b111
LAUNCH_SPEED_M_S = 12.0
LAUNCH_ALT_M = 100.0
LAUNCH_THROTTLE = 0.45
"""Level trim at LAUNCH_SPEED_M_S with 10041's propeller (PX4 main): a launch that does not surge."""

BASE_PARAMS = {
    "CA_ROTOR0_PX": 0.0, "CA_ROTOR0_PY": 0.0,  # PX4's defaults: the pusher on the centreline
    "COM_RC_IN_MODE": 1,  # the joystick (MANUAL_CONTROL) is the pilot
}


def airplane(truth_estimator: bool) -> Scenario:
    params = dict(BASE_PARAMS)
    if truth_estimator:
        params["EMU_EKF_SRC"] = 1
    s = Scenario(VehicleConfig(vehicle="sihsim_airplane", params=params))
    s.heartbeat_period_s = 1.0
    return s


def joy(s: Scenario, roll: float = 0.0, pitch: float = 0.0, throttle: float = 0.6, yaw: float = 0.0):
    """MANUAL_CONTROL with sticks in [-1, 1] (pitch + = stick forward) and throttle in [0, 1]."""
    return s.client.mav.manual_control_encode(1, int(pitch * 1000), int(roll * 1000), int(throttle * 1000),
                                              int(yaw * 1000), 0)


def launch(s: Scenario) -> None:
    """Level at LAUNCH_ALT_M, LAUNCH_SPEED_M_S northwards, throttle at LAUNCH_THROTTLE."""
    s.vehicle.model.set_state((0.0, 0.0, -LAUNCH_ALT_M), (LAUNCH_SPEED_M_S, 0.0, 0.0),
                              throttle=LAUNCH_THROTTLE)


def stabilized_in_flight(s: Scenario) -> None:
    s.stream(lambda: joy(s, throttle=0.0), 0.5, rate_hz=10)
    assert [a.result for a in s.set_mode(MAIN_STABILIZED)] == [0]
    assert [a.result for a in s.arm()] == [0]  # throttle stick low, as PX4 requires
    assert s.status.nav_state == NavState.STAB and s.status.armed
    launch(s)


def true_euler_deg(s: Scenario) -> tuple[float, float, float]:
    return tuple(math.degrees(a) for a in q_to_euler(s.vehicle.model.q))


def estimated_euler_deg(s: Scenario) -> tuple[float, float, float]:
    return tuple(math.degrees(a) for a in q_to_euler(s.vehicle.bus.latest(vehicle_attitude).q))


def record(s: Scenario, seconds: float, make_msg, rate_hz: float = 10.0) -> list[tuple[float, ...]]:
    """Stream ``make_msg`` and sample (t, true roll, pitch, yaw, estimated roll, pitch, alt, speed)."""
    out: list[tuple[float, ...]] = []
    for _ in range(round(seconds * rate_hz)):
        s.send(make_msg())
        s.run(1.0 / rate_hz)
        m = s.vehicle.model
        out.append((s.t, *true_euler_deg(s), *estimated_euler_deg(s)[:2], -m.position_ned[2],
                    math.dist(m.velocity_ned, (0.0, 0.0, 0.0))))
    return out


@pytest.fixture
def sensors_airplane():
    s = airplane(truth_estimator=False)
    yield s
    s.close()


@pytest.fixture
def truth_airplane():
    s = airplane(truth_estimator=True)
    yield s
    s.close()


def test_stabilized_holds_wings_level_after_launch(sensors_airplane):
    s = sensors_airplane
    stabilized_in_flight(s)
    # launch transient: the rate integrators take ~15 s to trim the ailerons against the
    # propeller torque and the rudder against its adverse yaw, the fusion follows
    s.stream(lambda: joy(s, throttle=LAUNCH_THROTTLE), 20.0, rate_hz=10)
    log = record(s, 15.0, lambda: joy(s, throttle=LAUNCH_THROTTLE))
    assert max(abs(r[1]) for r in log) < 1.5, "true roll"
    assert max(abs(r[4]) for r in log) < 1.0, "estimated roll"
    assert max(abs(r[5]) for r in log) < 2.0, "estimated pitch"
    assert max(abs(r[3] - log[0][3]) for r in log) < 2.0, "heading drifts"
    assert min(r[7] for r in log) > 7.0, "airspeed"
    assert abs(log[-1][6] - LAUNCH_ALT_M) < 15.0, "altitude"
    servos = s.vehicle.bus.latest(actuator_servos).control
    assert all(math.isfinite(v) and abs(v) < 0.5 for v in servos[:3])


def test_stabilized_follows_roll_and_pitch_sticks(truth_airplane):
    s = truth_airplane
    stabilized_in_flight(s)
    s.stream(lambda: joy(s), 5.0, rate_hz=10)
    roll_sp = 0.5 * 45.0  # FW_MAN_R_MAX
    log = record(s, 6.0, lambda: joy(s, roll=0.5))
    settled = [r for r in log if r[0] - log[0][0] > 2.0]
    assert all(abs(r[1] - roll_sp) < 2.0 for r in settled), [round(r[1], 1) for r in settled]
    assert log[-1][3] - log[0][3] > 30.0, "a right bank turns right (coordinated turn)"
    log = record(s, 6.0, lambda: joy(s, roll=-0.5))
    settled = [r for r in log if r[0] - log[0][0] > 3.0]
    assert all(abs(r[1] + roll_sp) < 2.0 for r in settled), [round(r[1], 1) for r in settled]
    record(s, 4.0, lambda: joy(s))
    pitch_sp = 0.3 * 30.0  # stick back 30 % × FW_MAN_P_MAX
    log = record(s, 6.0, lambda: joy(s, pitch=-0.3, throttle=0.8))
    settled = [r for r in log if r[0] - log[0][0] > 2.0]
    assert all(abs(r[2] - pitch_sp) < 2.5 for r in settled), [round(r[2], 1) for r in settled]
    assert all(abs(r[1]) < 3.0 for r in settled)
    assert log[-1][6] > log[0][6] + 3.0, "nose up at more throttle climbs"


def test_offboard_attitude_tracks_set_attitude_target(truth_airplane):
    s = truth_airplane
    stabilized_in_flight(s)
    s.stream(lambda: joy(s), 3.0, rate_hz=10)

    def target(roll_deg: float, pitch_deg: float, thrust: float = 0.6):
        q = q_from_euler(math.radians(roll_deg), math.radians(pitch_deg), 0.0)
        return lambda: s.client.mav.set_attitude_target_encode(0, 1, 1, ATT_IGNORE_BODY_RATES, list(q),
                                                               0.0, 0.0, 0.0, thrust)

    s.stream(target(0.0, 2.0), 1.0, rate_hz=20)
    assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
    assert s.status.nav_state == NavState.OFFBOARD
    for roll, pitch in ((20.0, 4.0), (-25.0, 0.0), (0.0, 6.0)):
        log = record(s, 6.0, target(roll, pitch), rate_hz=20)
        settled = [r for r in log if r[0] - log[0][0] > 2.5]
        assert all(abs(r[1] - roll) < 2.0 for r in settled), (roll, [round(r[1], 1) for r in settled])
        assert all(abs(r[2] - pitch) < 2.5 for r in settled), (pitch, [round(r[2], 1) for r in settled])
    # the commanded yaw (0) is not controlled: a fixed-wing turns by banking, as PX4
    assert s.status.nav_state == NavState.OFFBOARD and s.status.armed


def test_offboard_body_rates_roll_the_airplane(truth_airplane):
    s = truth_airplane
    stabilized_in_flight(s)
    s.stream(lambda: joy(s), 3.0, rate_hz=10)
    ignore_attitude = 0b10000000

    def rates(roll_rate: float, thrust: float = 0.6):
        return lambda: s.client.mav.set_attitude_target_encode(0, 1, 1, ignore_attitude, [1.0, 0.0, 0.0, 0.0],
                                                               roll_rate, 0.0, 0.0, thrust)

    s.stream(rates(0.0), 1.0, rate_hz=20)
    assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
    # with PX4's default gains the rate loop is feed-forward dominated (FW_RR_FF 0.5, FW_RR_P
    # 0.05) and SIH's airplane rolls faster than 20 °/s for that aileron: the sense is checked
    start = true_euler_deg(s)[0]
    log = record(s, 0.5, rates(math.radians(20.0)), rate_hz=20)
    assert log[-1][1] - start > 5.0 and s.vehicle.model.rates_frd[0] > 0.0
    assert s.vehicle.bus.latest(actuator_servos).control[0] < 0.0  # rolling right: left aileron up
    top = log[-1][1]
    log = record(s, 1.0, rates(math.radians(-20.0)), rate_hz=20)
    assert log[-1][1] < top - 5.0 and s.vehicle.model.rates_frd[0] < 0.0
    assert s.vehicle.bus.latest(actuator_servos).control[0] > 0.0
