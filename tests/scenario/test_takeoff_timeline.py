"""Takeoff timeline on airframe 4001 (PX4 SITL's gz x500): a 2 m/s climb velocity setpoint in
Offboard, commanded 0.25 s after arming, traced every 10 ms in lockstep over a real MAVLink link.

Expected from PX4's source (``mc_pos_control/MulticopterPositionControl.cpp``,
``mc_pos_control/Takeoff/Takeoff.cpp``, ``PositionControl/PositionControl.cpp``,
``mc_hover_thrust_estimator``) with PX4's defaults and 4001_gz_x500's MPC_THR_HOVER 0.60; t from
arming:

* 0.00-1.00 s, ``spoolup`` (COM_SPOOLUP_TIME 1 s): the setpoint is replaced by 100 m/s² down,
  integrators reset, collective thrust at its floor (1e-3): the rotors idle at SIM_GZ_EC_MIN
  (150 rad/s). The climb setpoint at 0.25 s changes nothing yet (``want_takeoff`` is true, the
  state machine waits for the spool-up).
* 1.00 s, ``rampup`` on the first local position after the spool-up (the same cycle: Takeoff.cpp
  falls through ready_for_takeoff when ``want_takeoff``). The up-velocity limit moves linearly
  over MPC_TKO_RAMP_T 3 s from −g/MPC_Z_VEL_P_ACC = −2.45 m/s (i.e. 2.45 m/s *down*) to
  MPC_Z_VEL_MAX_UP 3 m/s (offboard's speed_up): 0 m/s at 2.35 s, the 2 m/s setpoint at 3.45 s.
  The hover thrust is MPC_THR_HOVER 0.60 while not flying; thrust = 0.60·(1 − a_z/g) with
  a_z = 4·(v_sp − v) + the z integrator, which winds up downwards while the limit is still
  downwards (PX4's anti-windup only stops it at the thrust floor). Thrust at the rotors is
  850 rad/s per unit command above 150, thrust ∝ ω² (gz motor model), so the x500's true hover
  command is 0.728: lift-off when the ramp has brought the command there, ≈ 3.0 s.
* 4.00 s, ``flight`` (ramp progress 1). Up to then and after, the vertical loop carries the
  0.128 hover-thrust error in its integrator (gain 2 against P 4: a 2 s time constant), so the
  climb rate approaches 2 m/s slowly: ≈ 1.4 m/s at 4.25 s.
* The hover-thrust estimator fuses only in the air (not landed and 1 m above ground, ≈ 4.3 s),
  becomes valid once its variance is < 0.001 and has stayed so for 2 s (≈ 6.6 s); mc_pos_control
  then uses it (integrator compensated, no thrust step) and later hovers need no integrator.

Differences from PX4 SITL, every one below a tenth of a second: PX4's ekf2 publishes local
position on IMU samples (gz 250 Hz, EKF2_PREDICT_US 10 ms → every 8-12 ms), here every 10 ms
exactly, so each state change can land up to 1 cycle (≤ 12 ms) apart; the estimate here is
ground truth plus noise (no EKF output-predictor lag, a few ms in PX4); gz integrates at 4 ms,
this model at 2.5 ms; PX4 sends the rotor speeds to gz over gz-transport (one physics step,
4 ms, of delay), here the motors are read in the same tick. The numbers below come from reading
PX4's source, not from a PX4 run on this machine.

What the issue measured on the old 4001 (SIH physics: 1 kg, linear drag 1 N/(m/s), no
hover-thrust estimator): lift-off 2.8 s after the command (= 3.05 s after arming) is the same
PX4 ramp as above, not a bug; 1.5 m/s after 4 s came from SIH's body drag (a 2 m/s climb needs
20 % more thrust, 0.59 instead of 0.49) that only the integrator could supply. Fidelity bugs fixed
with this test: 4001 flew SIH's physics instead of the x500 (now :mod:`hil.dynamics.gz_multicopter`),
there was no hover-thrust estimator, and the rampup cleared the vertical acceleration
feed-forward even without a vertical velocity setpoint (PX4 does that only with one).
"""

from __future__ import annotations

import pytest

from fcu.control.mc.takeoff import TakeoffState
from fcu.msg.topics import actuator_motors, hover_thrust_estimate, vehicle_local_position_setpoint
from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario

MAIN_OFFBOARD = 6
STEP_S = 0.01


@pytest.fixture(scope="module")
def trace():
    """(rows, scenario facts): one row per 10 ms from arming for 9 s."""
    s = Scenario(VehicleConfig(airframe=4001))
    v = s.vehicle
    hover = v.model.hover_thrust
    hold = lambda: s.velocity_sp(0.0, 0.0, 0.0)  # noqa: E731
    climb = lambda: s.velocity_sp(0.0, 0.0, -2.0)  # noqa: E731
    s.stream(hold, 0.5)
    assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [0]
    assert [a.result for a in s.arm()] == [0]
    t_arm = v.status.armed_time_us / 1e6
    hte_sub = v.bus.subscribe(hover_thrust_estimate)
    rows = []
    hte = None
    k = 0
    while s.t - t_arm < 9.0:
        t = s.t - t_arm
        if k % 5 == 0:  # a 20 Hz stream, as MAVSDK's offboard plugin sends
            s.send(climb() if t >= 0.25 - 1e-9 else hold())
        s.run(STEP_S)
        k += 1
        hte = hte_sub.get() or hte
        lsp = v.bus.latest(vehicle_local_position_setpoint)
        rows.append({
            "t": round(s.t - t_arm, 3),
            "state": v.position_control.takeoff_state,
            "z": v.model.position_ned[2],
            "vz": v.model.velocity_ned[2],
            "vz_sp": lsp.vz,
            "thrust": -lsp.thrust[2],
            "motor0": v.bus.latest(actuator_motors).control[0],
            "rotor0": v.model.rotor_speeds_radps[0],
            "hte": hte.hover_thrust if hte is not None and hte.valid else None,
            "hover_used": v.position_control.control.hover_thrust,
        })
    s.close()
    return rows, hover


def first(rows, cond):
    return next(r for r in rows if cond(r))


def at(rows, t):
    return min(rows, key=lambda r: abs(r["t"] - t))


def test_spoolup_holds_the_rotors_at_idle_for_com_spoolup_time(trace):
    rows, _ = trace
    spool = [r for r in rows if r["t"] < 0.99]
    assert all(r["state"] == TakeoffState.SPOOLUP for r in spool)
    assert all(r["thrust"] == pytest.approx(1e-3) and r["z"] == 0.0 for r in spool)
    assert all(r["rotor0"] == pytest.approx(150.0, abs=2.0) for r in spool if r["t"] > 0.1)
    assert first(rows, lambda r: r["state"] == TakeoffState.RAMPUP)["t"] == pytest.approx(1.0, abs=0.011)


def test_ramp_moves_the_climb_limit_from_minus_g_over_p_to_the_setpoint(trace):
    rows, _ = trace
    g_over_p = 9.80665 / 4.0
    for t in (1.5, 2.0, 2.35, 3.0):  # limit below the −2 m/s setpoint: v_sp = the ramp value
        expect = g_over_p - (t - 1.0) / 3.0 * (g_over_p + 3.0)
        assert at(rows, t)["vz_sp"] == pytest.approx(expect, abs=0.02), t
    assert first(rows, lambda r: r["vz_sp"] <= -2.0)["t"] == pytest.approx(3.45, abs=0.02)
    assert first(rows, lambda r: r["state"] == TakeoffState.FLIGHT)["t"] == pytest.approx(4.0, abs=0.02)
    assert all(r["hover_used"] == 0.6 for r in rows if r["state"] < TakeoffState.FLIGHT)


def test_lift_off_when_the_ramp_reaches_the_true_hover_thrust(trace):
    rows, hover = trace
    lift = first(rows, lambda r: r["z"] < -0.001)
    assert 2.9 <= lift["t"] <= 3.1, lift["t"]
    assert lift["motor0"] >= hover - 0.01
    assert at(rows, lift["t"] - 0.3)["motor0"] < hover


def test_climb_rate_and_hover_thrust_estimate_converge(trace):
    rows, hover = trace
    assert -1.6 < at(rows, 4.25)["vz"] < -1.2  # the integrator still carries MPC_THR_HOVER's error
    valid = first(rows, lambda r: r["hte"] is not None)
    assert 5.5 < valid["t"] < 7.5, valid["t"]
    assert rows[-1]["hte"] == pytest.approx(hover, abs=0.01)
    assert rows[-1]["hover_used"] == pytest.approx(rows[-1]["hte"])
    assert at(rows, 9.0)["vz"] == pytest.approx(-2.0, abs=0.1)
