"""fcu.land_detector: PX4's multicopter land detector, alone and on the simulated vehicle."""

import pytest

from fcu.bus import Bus
from fcu.estimator import EstimatorModule
from fcu.estimator.params import PARAMS as EST_PARAMS
from fcu.land_detector import Hysteresis, LandDetectorModule, MulticopterLandDetector
from fcu.land_detector.params import PARAMS as LND_PARAMS
from fcu.msg.actuators import ActuatorMotors
from fcu.msg.estimate import VehicleLocalPosition
from fcu.msg.offboard import TrajectorySetpoint, VehicleThrustSetpoint
from fcu.msg.outputs import ActuatorArmed
from fcu.msg.status import ArmingState, VehicleControlMode, VehicleStatus
from fcu.msg.topics import (
    actuator_armed,
    actuator_motors,
    trajectory_setpoint,
    vehicle_control_mode,
    vehicle_land_detected,
    vehicle_status,
    vehicle_thrust_setpoint,
)
from fcu.params import Parameters, param_float
from fcu.system_params import PARAMS as SYS_PARAMS
from hil.dynamics import DynamicsModule
from hil.dynamics.params import PARAMS as SIH_PARAMS
from hil.sensors import GroundTruthModule

NAN = float("nan")
LD_TICK = 10_000


def test_hysteresis():
    h = Hysteresis(False, time_from_false_us=100, time_from_true_us=0)
    assert not h.set_state_and_update(True, 0)
    assert not h.set_state_and_update(True, 99)
    assert h.set_state_and_update(True, 100)
    assert not h.set_state_and_update(False, 101)
    assert not h.set_state_and_update(True, 150)
    assert not h.set_state_and_update(False, 200)  # request withdrawn
    assert not h.set_state_and_update(True, 300)
    assert not h.set_state_and_update(True, 399)
    assert h.set_state_and_update(True, 400)


def lpos(t, vz=0.0, vx=0.0, az=0.0, z=0.0, valid=True):
    return VehicleLocalPosition(t, t, valid, valid, valid, valid, 0.0, 0.0, z, vx, 0.0, vz, 0.0, 0.0, az,
                                dist_bottom=-z, dist_bottom_valid=True)


def feed(det, t0, seconds, **kw):
    """Run the detector at 100 Hz; return the time (µs) landed first changed, or None."""
    armed = kw.pop("armed", True)
    throttle = kw.pop("throttle", 0.0)
    climb = kw.pop("climb", True)
    traj_vz = kw.pop("traj_vz", None)
    rates = kw.pop("rates", (0.0, 0.0, 0.0))
    start = det.landed
    changed = None
    t = t0
    for _ in range(round(seconds * 100)):
        det.update(t, armed, lpos(t, **kw), rates, throttle, climb, traj_vz)
        if changed is None and det.landed != start:
            changed = t
        t += LD_TICK
    return changed


def fresh():
    return MulticopterLandDetector(Parameters([*LND_PARAMS]))


def test_disarmed_is_landed_whatever_the_inputs():
    det = fresh()
    assert feed(det, 0, 2.0, armed=False, throttle=0.9, vz=-3.0, rates=(3.0, 3.0, 0.0)) is None
    assert det.landed and det.maybe_landed and det.ground_contact


def test_takeoff_detected_on_the_first_cycle_above_minimum_thrust():
    det = fresh()
    feed(det, 0, 1.0, throttle=0.0)
    assert det.landed
    assert feed(det, 1_000_000, 0.5, throttle=0.5) == 1_000_000
    assert not det.landed and not det.maybe_landed and not det.ground_contact


def in_air():
    det = fresh()
    feed(det, 0, 0.1, throttle=0.6, vz=-1.0)
    assert not det.landed
    return det


def test_landing_takes_lndmc_trig_time_with_commanded_descent():
    det = in_air()
    t0 = 1_000_000
    t = feed(det, t0, 3.0, throttle=0.1, traj_vz=0.7)
    assert t is not None and 0.95e6 <= t - t0 <= 1.1e6
    assert det.landed and det.maybe_landed and det.ground_contact and det.in_descend


def test_position_setpoint_into_the_ground_does_not_land():
    det = in_air()
    assert feed(det, 1_000_000, 5.0, throttle=0.1, traj_vz=NAN) is None
    assert not det.ground_contact and det.has_low_throttle and not det.in_descend


def test_without_climb_rate_control_minimum_throttle_lands():
    det = in_air()
    assert feed(det, 1_000_000, 3.0, throttle=0.085, climb=False) is not None
    det = in_air()
    assert feed(det, 1_000_000, 3.0, throttle=0.1, climb=False) is None  # above MPC_MANTHR_MIN + 0.01


@pytest.mark.parametrize("kw", [{"vz": 0.4}, {"vx": 2.0}, {"rates": (0.5, 0.0, 0.0)}, {"throttle": 0.3}])
def test_movement_or_thrust_prevents_landing(kw):
    det = in_air()
    args = {"throttle": 0.1, "traj_vz": 0.7, **kw}
    assert feed(det, 1_000_000, 3.0, **args) is None


def test_freefall_and_at_rest():
    det = in_air()
    feed(det, 1_000_000, 0.5, throttle=0.0, az=9.80665, vz=5.0)
    assert det.freefall and not det.landed
    det = fresh()
    feed(det, 0, 0.5)
    assert det.landed and not det.at_rest
    feed(det, 500_000, 1.0)
    assert det.at_rest


def test_trig_time_param():
    params = Parameters([*LND_PARAMS])
    params.set("LNDMC_TRIG_TIME", 3.0)
    det = MulticopterLandDetector(params)
    feed(det, 0, 0.1, throttle=0.6, vz=-1.0)
    t = feed(det, 1_000_000, 5.0, throttle=0.1, traj_vz=0.7)
    assert 2.95e6 <= t - 1_000_000 <= 3.1e6


class Vehicle:
    """Dynamics + ground truth + estimator + land detector on one bus; the test flies the thrust."""

    def __init__(self):
        self.bus = Bus()
        self.params = Parameters([*SIH_PARAMS, *SYS_PARAMS, *EST_PARAMS, *LND_PARAMS])
        self.dyn = DynamicsModule(self.bus, self.params)
        self.mods = [GroundTruthModule(self.bus, self.params, self.dyn.model),
                     EstimatorModule(self.bus, self.params), LandDetectorModule(self.bus, self.params),
                     self.dyn]
        self.t = 0
        self.sub = self.bus.subscribe(vehicle_land_detected)
        self.published = 0

    def fly(self, seconds, thrust, traj_vz=NAN, armed=True, until=None):
        bus = self.bus
        bus.publish(actuator_armed, ActuatorArmed(self.t, armed=armed))
        bus.publish(vehicle_control_mode, VehicleControlMode(self.t, flag_armed=armed,
                                                             flag_control_climb_rate_enabled=True))
        for _ in range(round(seconds * 400)):
            if self.t % 20_000 == 0:
                bus.publish(trajectory_setpoint, TrajectorySetpoint(self.t, velocity_ned=(NAN, NAN, traj_vz)))
            bus.publish(vehicle_thrust_setpoint, VehicleThrustSetpoint(self.t, self.t, (0.0, 0.0, -thrust)))
            bus.publish(actuator_motors, ActuatorMotors(self.t, control=(thrust if armed else NAN,) * 4))
            for m in self.mods:
                if self.t % round(1e6 / m.rate_hz) == 0:
                    m.update(self.t)
            if self.sub.update() is not None:
                self.published += 1
            self.t += 2500
            if until is not None and until(self):
                return self.t
        return None

    @property
    def land(self):
        return self.bus.latest(vehicle_land_detected)


def test_takeoff_and_landing_on_the_simulated_vehicle():
    v = Vehicle()
    v.fly(1.0, 0.0, armed=False)
    assert v.land.landed
    v.fly(1.0, 0.0)
    assert v.land.landed  # armed at idle on the ground
    t_arm = v.t
    t_takeoff = v.fly(2.0, 0.65, traj_vz=-1.0, until=lambda s: not s.land.landed)
    assert t_takeoff is not None and t_takeoff - t_arm <= 20_000
    v.fly(2.0, 0.65, traj_vz=-1.0)
    assert v.dyn.model.position_ned[2] < -1.0 and not v.land.landed
    # descend at ~0.7 m/s (drag balances thrust 0.45 slightly under hover)
    t_touch = v.fly(20.0, 0.45, traj_vz=0.7, until=lambda s: s.dyn.model.on_ground)
    assert t_touch is not None and not v.land.landed
    t_landed = v.fly(5.0, 0.1, traj_vz=0.7, until=lambda s: s.land.landed)
    assert t_landed is not None and 0.9e6 <= t_landed - t_touch <= 3e6
    assert v.land.maybe_landed and v.land.ground_contact


def test_module_publishes_on_change_and_every_second_and_uses_vehicle_status_fallback():
    v = Vehicle()
    v.fly(3.0, 0.0, armed=False)
    assert 3 <= v.published <= 4  # first message, then once a second
    ld = v.mods[2]
    bus2 = Bus()
    m2 = LandDetectorModule(bus2, v.params)
    bus2.publish(vehicle_status, VehicleStatus(0, arming_state=ArmingState.ARMED))
    bus2.publish(vehicle_thrust_setpoint, VehicleThrustSetpoint(0, 0, (0.0, 0.0, -0.6)))
    m2.update(0)
    assert not bus2.latest(vehicle_land_detected).landed
    assert ld.name == "land_detector" and ld.rate_hz == 100.0


def test_flight_time_is_added_on_disarm():
    v = Vehicle()
    v.fly(0.5, 0.0)
    v.fly(2.0, 0.65, traj_vz=-1.0)
    v.fly(0.1, 0.0, armed=False)
    total = (v.params["LND_FLIGHT_T_HI"] << 32) | (v.params["LND_FLIGHT_T_LO"] & 0xFFFFFFFF)
    assert total == pytest.approx(2.0e6, abs=30_000)


def test_z_vel_max_is_capped_by_land_speeds():
    params = Parameters([*LND_PARAMS, param_float("MPC_LAND_CRWL", 0.3), param_float("MPC_LAND_SPEED", 0.7)])
    params.set("LNDMC_Z_VEL_MAX", 0.5)
    det = MulticopterLandDetector(params)
    assert det.z_vel_max == pytest.approx(0.25)
    params.set("MPC_LAND_CRWL", 0.6)
    det.update(0, False, None, None, 0.0, False)
    assert det.z_vel_max == pytest.approx(0.5)
