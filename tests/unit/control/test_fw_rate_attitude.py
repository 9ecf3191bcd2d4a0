"""fw_rate_control and fw_att_control on a real bus: rate PI+FF with airspeed scaling and trims,
Manual/Acro/Stabilized from the sticks, attitude laws, offboard attitude setpoints."""

from __future__ import annotations

import math

import pytest

from fcu.bus import Bus
from fcu.control.fw.attitude_control import FixedwingAttitudeControl, FixedwingAttitudeLaws
from fcu.control.fw.params import PARAMS as FW_PARAMS
from fcu.control.fw.rate_control import FixedwingRateControl, airspeed_scaling
from fcu.control.mc.control_math import q_from_euler, q_to_euler
from fcu.msg.airspeed import AirspeedValidated
from fcu.msg.estimate import VehicleAngularVelocity, VehicleAttitude
from fcu.msg.manual import ManualControlSetpoint
from fcu.msg.offboard import VehicleAttitudeSetpoint, VehicleRatesSetpoint
from fcu.msg.status import (
    VEHICLE_TYPE_FIXED_WING,
    VEHICLE_TYPE_ROTARY_WING,
    VehicleControlMode,
    VehicleLandDetected,
    VehicleStatus,
)
from fcu.msg.topics import (
    airspeed_validated,
    manual_control_setpoint,
    vehicle_angular_velocity,
    vehicle_attitude,
    vehicle_attitude_setpoint,
    vehicle_control_mode,
    vehicle_land_detected,
    vehicle_rates_setpoint,
    vehicle_status,
    vehicle_thrust_setpoint,
    vehicle_torque_setpoint,
)
from fcu.params import Parameters

G = 9.80665
STAB = dict(flag_control_manual_enabled=True, flag_control_rates_enabled=True,
            flag_control_attitude_enabled=True)
ACRO = dict(flag_control_manual_enabled=True, flag_control_rates_enabled=True)
MANUAL = dict(flag_control_manual_enabled=True)
OFFBOARD_ATT = dict(flag_control_offboard_enabled=True, flag_control_rates_enabled=True,
                    flag_control_attitude_enabled=True)
OFFBOARD_RATES = dict(flag_control_offboard_enabled=True, flag_control_rates_enabled=True)


@pytest.fixture
def params() -> Parameters:
    return Parameters(FW_PARAMS)


@pytest.fixture
def bus() -> Bus:
    return Bus()


def setup(bus: Bus, flags: dict, vehicle_type: int = VEHICLE_TYPE_FIXED_WING, landed: bool = False,
          airspeed: float | None = 15.0) -> None:
    bus.publish(vehicle_status, VehicleStatus(0, vehicle_type=vehicle_type))
    bus.publish(vehicle_control_mode, VehicleControlMode(0, flag_armed=True, **flags))
    bus.publish(vehicle_land_detected, VehicleLandDetected(0, landed=landed, maybe_landed=landed))
    if airspeed is not None:
        bus.publish(airspeed_validated, AirspeedValidated(0, calibrated_airspeed_m_s=airspeed))


def gyro(bus: Bus, t_us: int, rates=(0.0, 0.0, 0.0)) -> None:
    bus.publish(vehicle_angular_velocity, VehicleAngularVelocity(t_us, t_us, rates))


def rate_step(bus, rc, t_us, rates=(0.0, 0.0, 0.0), sp=None):
    if sp is not None:
        bus.publish(vehicle_rates_setpoint, sp)
    gyro(bus, t_us, rates)
    rc.update(t_us)
    return bus.latest(vehicle_torque_setpoint), bus.latest(vehicle_thrust_setpoint)


# --- fw_rate_control ------------------------------------------------------------------------


def test_airspeed_scaling_limits() -> None:
    assert airspeed_scaling(15.0, 15.0, 7.0, 20.0) == 1.0
    assert airspeed_scaling(30.0, 15.0, 7.0, 20.0) == pytest.approx(0.75)
    assert airspeed_scaling(3.0, 15.0, 7.0, 20.0) == pytest.approx(15.0 / 7.0)
    assert airspeed_scaling(30.0, 15.0, 7.0, 20.0, enabled=False) == 1.0


def test_rate_loop_p_plus_ff_at_trim_airspeed(bus, params) -> None:
    rc = FixedwingRateControl(bus, params)
    setup(bus, OFFBOARD_RATES)
    torque, thrust = rate_step(bus, rc, 10_000, sp=VehicleRatesSetpoint(0, 0.5, -0.2, 0.1, (0.7, 0.0, 0.0)))
    # P·e + FF·sp with FW_RR_P 0.05 / FF 0.5, FW_PR_P 0.08 / 0.5, FW_YR_P 0.05 / 0.3
    expected = (0.05 * 0.5 + 0.5 * 0.5, -0.08 * 0.2 - 0.5 * 0.2, 0.05 * 0.1 + 0.3 * 0.1)
    assert torque.xyz == pytest.approx(expected)
    assert thrust.xyz == (0.7, 0.0, 0.0)


def test_rate_loop_scaled_by_airspeed(bus, params) -> None:
    rc = FixedwingRateControl(bus, params)
    setup(bus, OFFBOARD_RATES, airspeed=30.0)  # limited to FW_AIRSPD_MAX 20: s = 0.75
    torque, _ = rate_step(bus, rc, 10_000, sp=VehicleRatesSetpoint(0, 0.5, 0.0, 0.0))
    s = 0.75
    assert torque.xyz[0] == pytest.approx(0.05 * 0.5 * s * s + 0.5 * s * 0.5)
    params.set("FW_ARSP_SCALE_EN", 0)
    torque, _ = rate_step(bus, rc, 20_000)
    assert rc.airspeed_scaling == 1.0


def test_stale_airspeed_falls_back_to_trim(bus, params) -> None:
    rc = FixedwingRateControl(bus, params)
    setup(bus, OFFBOARD_RATES, airspeed=30.0)
    rate_step(bus, rc, 10_000, sp=VehicleRatesSetpoint(0, 0.5, 0.0, 0.0))
    assert rc.airspeed_scaling == pytest.approx(0.75)
    rate_step(bus, rc, 1_500_000)
    assert rc.airspeed_scaling == 1.0


def test_trim_scheduled_over_airspeed(bus, params) -> None:
    params.set("TRIM_PITCH", 0.05)
    params.set("FW_DTRIM_P_VMIN", 0.2)
    params.set("FW_DTRIM_R_VMAX", -0.1)
    rc = FixedwingRateControl(bus, params)
    setup(bus, OFFBOARD_RATES, airspeed=12.5)  # halfway between FW_AIRSPD_MIN 10 and TRIM 15
    torque, _ = rate_step(bus, rc, 10_000, sp=VehicleRatesSetpoint(0, 0.0, 0.0, 0.0))
    s = 15.0 / 12.5
    assert torque.xyz[1] == pytest.approx(0.05 + 0.1)
    assert torque.xyz[0] == pytest.approx(0.0)
    assert rc.airspeed_scaling == pytest.approx(s)
    bus.publish(airspeed_validated, AirspeedValidated(10_000, calibrated_airspeed_m_s=20.0))
    torque, _ = rate_step(bus, rc, 20_000)
    assert torque.xyz[0] == pytest.approx(-0.1) and torque.xyz[1] == pytest.approx(0.05)


def test_integrator_runs_in_flight_and_resets_on_ground(bus, params) -> None:
    rc = FixedwingRateControl(bus, params)
    setup(bus, OFFBOARD_RATES)
    sp = VehicleRatesSetpoint(0, 0.0, 0.2, 0.0)
    for k in range(1, 101):
        rate_step(bus, rc, k * 4000, sp=sp if k == 1 else None)
    assert rc.control.integral[1] == pytest.approx(0.1 * 0.2 * 0.4, rel=0.05)  # I·e·t, 100 × 4 ms
    bus.publish(vehicle_land_detected, VehicleLandDetected(0, landed=True))
    rate_step(bus, rc, 500_000)
    assert rc.control.integral == [0.0, 0.0, 0.0]


def test_nan_rate_setpoint_gives_trim_and_nan_thrust_zero(bus, params) -> None:
    params.set("TRIM_ROLL", 0.02)
    rc = FixedwingRateControl(bus, params)
    setup(bus, OFFBOARD_RATES)
    torque, thrust = rate_step(bus, rc, 10_000, sp=VehicleRatesSetpoint(0, math.nan, 0.0, 0.0,
                                                                         (math.nan, 0.0, 0.0)))
    assert torque.xyz == pytest.approx((0.02, 0.0, 0.0))
    assert thrust.xyz == (0.0, 0.0, 0.0)


def test_outputs_clamped(bus, params) -> None:
    rc = FixedwingRateControl(bus, params)
    setup(bus, OFFBOARD_RATES)
    torque, _ = rate_step(bus, rc, 10_000, sp=VehicleRatesSetpoint(0, 10.0, -10.0, 10.0))
    assert torque.xyz == (1.0, -1.0, 1.0)


def test_rotary_wing_does_nothing(bus, params) -> None:
    rc = FixedwingRateControl(bus, params)
    setup(bus, OFFBOARD_RATES, vehicle_type=VEHICLE_TYPE_ROTARY_WING)
    torque, thrust = rate_step(bus, rc, 10_000, sp=VehicleRatesSetpoint(0, 0.5, 0.0, 0.0))
    assert torque is None and thrust is None


def test_manual_mode_sticks_to_torque_and_thrust(bus, params) -> None:
    params.set("FW_MAN_R_SC", 0.5)
    params.set("TRIM_YAW", 0.1)
    params.set("FW_RLL_TO_YAW_FF", 0.2)
    rc = FixedwingRateControl(bus, params)
    setup(bus, MANUAL)
    bus.publish(manual_control_setpoint, ManualControlSetpoint(0, valid=True, roll=0.8, pitch=0.5, yaw=-0.4,
                                                               throttle=0.2))
    torque, thrust = rate_step(bus, rc, 10_000)
    roll = 0.8 * 0.5
    assert torque.xyz == pytest.approx((roll, -0.5, -0.4 + 0.1 + 0.2 * roll))
    assert thrust.xyz == pytest.approx((0.6, 0.0, 0.0))
    torque, _ = rate_step(bus, rc, 20_000)  # the feed-forward does not pile up
    assert torque.xyz[2] == pytest.approx(-0.4 + 0.1 + 0.2 * roll)


def test_acro_sticks_to_rates_and_direct_yaw(bus, params) -> None:
    rc = FixedwingRateControl(bus, params)
    setup(bus, ACRO)
    bus.publish(manual_control_setpoint, ManualControlSetpoint(0, valid=True, roll=0.5, pitch=-1.0, yaw=0.3,
                                                               throttle=1.0))
    torque, thrust = rate_step(bus, rc, 10_000)
    sp = bus.latest(vehicle_rates_setpoint)
    assert (sp.roll, sp.pitch, sp.yaw) == pytest.approx((0.5 * math.radians(90), math.radians(90),
                                                         0.3 * math.radians(45)))
    assert thrust.xyz == (1.0, 0.0, 0.0)
    assert torque.xyz[2] == pytest.approx(0.3)  # FW_ACRO_YAW_EN 0: the stick drives the rudder
    assert torque.xyz[0] == pytest.approx((0.05 + 0.5) * sp.roll)
    params.set("FW_ACRO_YAW_EN", 1)
    torque, _ = rate_step(bus, rc, 20_000)
    assert torque.xyz[2] == pytest.approx(0.05 * sp.yaw + 0.3 * sp.yaw, rel=0.01)


# --- fw_att_control -------------------------------------------------------------------------


def test_laws_roll_pitch_time_constants_and_limits() -> None:
    laws = FixedwingAttitudeLaws()
    p, q, _ = laws.update(0.1, -0.05, 0.0, 0.0, 15.0)
    assert p == pytest.approx(0.1 / 0.4) and q == pytest.approx(-0.05 / 0.4)
    p, q, _ = laws.update(1.0, 1.0, 0.0, 0.0, 15.0)
    assert p == pytest.approx(math.radians(70.0)) and q == pytest.approx(math.radians(60.0))
    laws.pitch_rmax_neg = math.radians(20.0)
    _, q, _ = laws.update(0.0, -1.0, 0.0, 0.0, 15.0)
    assert q == pytest.approx(-math.radians(20.0))


def test_laws_coordinated_turn() -> None:
    laws = FixedwingAttitudeLaws()
    roll, pitch = math.radians(30.0), math.radians(5.0)
    for _ in range(3):  # the laws couple through the previous step's Euler rates
        p, q, r = laws.update(roll, pitch, roll, pitch, 15.0)
    yaw_rate = math.tan(roll) * math.cos(pitch) * G / 15.0
    assert laws.yaw_euler_rate == pytest.approx(yaw_rate)
    assert r == pytest.approx(math.cos(roll) * math.cos(pitch) * yaw_rate)
    assert q == pytest.approx(math.cos(pitch) * math.sin(roll) * yaw_rate)
    assert p == pytest.approx(-math.sin(pitch) * yaw_rate)
    # the roll used for the turn is limited to the setpoint's magnitude and ±80°
    laws.update(math.radians(10.0), 0.0, roll, 0.0, 15.0)
    assert laws.yaw_euler_rate == pytest.approx(math.tan(math.radians(10.0)) * G / 15.0)


def att_step(bus, ac, t_us, euler=(0.0, 0.0, 0.0)):
    bus.publish(vehicle_attitude, VehicleAttitude(t_us, t_us, q_from_euler(*euler)))
    ac.update(t_us)
    return bus.latest(vehicle_rates_setpoint)


def test_stabilized_sticks_to_attitude_setpoint(bus, params) -> None:
    params.set("FW_PSP_OFF", 3.0)
    ac = FixedwingAttitudeControl(bus, params)
    setup(bus, STAB)
    bus.publish(manual_control_setpoint, ManualControlSetpoint(0, valid=True, roll=0.5, pitch=-0.5, yaw=0.0,
                                                               throttle=0.0))
    rates = att_step(bus, ac, 10_000, euler=(0.0, 0.0, 1.2))
    sp = bus.latest(vehicle_attitude_setpoint)
    r, p, y = q_to_euler(sp.q_d)
    assert r == pytest.approx(math.radians(22.5))
    assert p == pytest.approx(math.radians(15.0 + 3.0))
    assert y == pytest.approx(1.2)  # yaw not controlled: the current heading
    assert sp.thrust_body == (0.5, 0.0, 0.0)
    assert rates.roll == pytest.approx(math.radians(22.5) / 0.4)
    assert rates.thrust_body == (0.5, 0.0, 0.0)
    bus.publish(manual_control_setpoint, ManualControlSetpoint(0, valid=True, pitch=-1.0, throttle=0.0))
    att_step(bus, ac, 20_000, euler=(0.0, 0.0, 1.2))
    assert q_to_euler(bus.latest(vehicle_attitude_setpoint).q_d)[1] == pytest.approx(math.radians(30.0))


def test_yaw_stick_adds_yaw_rate_in_stabilized(bus, params) -> None:
    ac = FixedwingAttitudeControl(bus, params)
    setup(bus, STAB)
    bus.publish(manual_control_setpoint, ManualControlSetpoint(0, valid=True, yaw=0.5, throttle=0.0))
    rates = att_step(bus, ac, 10_000)
    assert rates.yaw == pytest.approx(0.5 * math.radians(30.0))


def test_offboard_attitude_setpoint_followed(bus, params) -> None:
    ac = FixedwingAttitudeControl(bus, params)
    setup(bus, OFFBOARD_ATT)
    sp = VehicleAttitudeSetpoint(0, q_from_euler(0.2, 0.1, 0.7), (0.55, 0.0, 0.0))
    bus.publish(vehicle_attitude_setpoint, sp)
    rates = att_step(bus, ac, 10_000, euler=(0.0, 0.0, 0.3))
    assert rates.roll == pytest.approx(0.2 / 0.4)
    assert rates.pitch == pytest.approx(0.1 / 0.4)
    assert rates.thrust_body == (0.55, 0.0, 0.0)
    assert bus.latest(vehicle_attitude_setpoint).thrust_body == (0.55, 0.0, 0.0)  # not overwritten


def test_attitude_control_idle_without_attitude_flag_or_for_multicopter(bus, params) -> None:
    ac = FixedwingAttitudeControl(bus, params)
    setup(bus, OFFBOARD_RATES)
    bus.publish(vehicle_attitude_setpoint, VehicleAttitudeSetpoint(0, q_from_euler(0.2, 0.1, 0.0)))
    assert att_step(bus, ac, 10_000) is None
    setup(bus, OFFBOARD_ATT, vehicle_type=VEHICLE_TYPE_ROTARY_WING)
    assert att_step(bus, ac, 20_000) is None
