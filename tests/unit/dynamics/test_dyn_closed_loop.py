"""The simulated vehicle under the real controller cascade (lockstep, no commander).

Order as the runner's: ground truth → ekf2 → land_detector → mc_pos_control → mc_att_control →
mc_rate_control → control_allocator → simulator. Checks that the dynamics' conventions (motor
order, spin directions, frames) match the allocator's CA_* geometry and that the land detector
sees takeoff and touchdown.
"""

from fcu.allocation.module import ControlAllocator
from fcu.allocation.params import PARAMS as CA_PARAMS
from fcu.bus import Bus
from fcu.control.mc.attitude_control import MulticopterAttitudeControl
from fcu.control.mc.params import PARAMS as MC_PARAMS
from fcu.control.mc.position_control import MulticopterPositionControl
from fcu.control.mc.rate_control import MulticopterRateControl
from fcu.estimator import EstimatorModule
from fcu.estimator.params import PARAMS as EST_PARAMS
from fcu.land_detector import LandDetectorModule
from fcu.land_detector.params import PARAMS as LND_PARAMS
from fcu.msg.offboard import TrajectorySetpoint
from fcu.msg.outputs import ActuatorArmed
from fcu.msg.status import VehicleControlMode
from fcu.msg.topics import actuator_armed, trajectory_setpoint, vehicle_control_mode, vehicle_land_detected
from fcu.params import Parameters
from fcu.scheduler import Scheduler
from fcu.system_params import PARAMS as SYS_PARAMS
from hil.clock import LockstepClock
from hil.dynamics import DynamicsModule
from hil.dynamics.params import PARAMS as SIH_PARAMS
from hil.sensors import GroundTruthModule

NAN = float("nan")


def test_offboard_takeoff_hover_and_land_on_the_simulated_quad():
    bus = Bus()
    params = Parameters([*MC_PARAMS, *CA_PARAMS, *SYS_PARAMS, *EST_PARAMS, *LND_PARAMS, *SIH_PARAMS])
    dyn = DynamicsModule(bus, params)
    model = dyn.model
    clock = LockstepClock()
    sched = Scheduler(clock)
    for m in (GroundTruthModule(bus, params, model), EstimatorModule(bus, params),
              LandDetectorModule(bus, params), MulticopterPositionControl(bus, params),
              MulticopterAttitudeControl(bus, params), MulticopterRateControl(bus, params),
              ControlAllocator(bus, params), dyn):
        sched.add(m)
    bus.publish(vehicle_control_mode, VehicleControlMode(
        0, flag_armed=True, flag_multicopter_position_control_enabled=True,
        flag_control_offboard_enabled=True, flag_control_position_enabled=True,
        flag_control_velocity_enabled=True, flag_control_altitude_enabled=True,
        flag_control_climb_rate_enabled=True, flag_control_acceleration_enabled=True,
        flag_control_attitude_enabled=True, flag_control_rates_enabled=True))
    bus.publish(actuator_armed, ActuatorArmed(0, armed=True))

    setpoint = ((0.0, 0.0, -3.0), (NAN, NAN, NAN))
    takeoff_s = touchdown_s = landed_s = None
    for k in range(400 * 22):
        t = clock.now_us()
        if k == 400 * 10:
            setpoint = ((NAN, NAN, NAN), (0.0, 0.0, 0.7))
        if k % 20 == 0:
            bus.publish(trajectory_setpoint, TrajectorySetpoint(t, *setpoint))
        sched.run_tick()
        landed = bus.latest(vehicle_land_detected).landed
        if takeoff_s is None and not landed:
            takeoff_s = t / 1e6
            assert model.position_ned[2] > -0.5
        if k == 400 * 10 - 1:
            x, y, z = model.position_ned
            assert abs(z + 3.0) < 0.1 and abs(x) < 0.05 and abs(y) < 0.05
            assert not landed
        if k > 400 * 10:
            if touchdown_s is None and model.on_ground:
                touchdown_s = t / 1e6
            if touchdown_s is not None and landed_s is None and landed:
                landed_s = t / 1e6
            if landed_s is not None:
                assert landed and model.position_ned[2] == 0.0
    assert takeoff_s is not None and takeoff_s < 3.0
    assert touchdown_s is not None and landed_s is not None
    assert 1.0 <= landed_s - touchdown_s <= 3.0
