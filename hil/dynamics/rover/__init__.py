"""Ground vehicles (``vehicle_type = "rover"``): PX4's three rover types on the plane z = 0.

Actuator interface (what PX4's rover modules publish for the SIH rover airframes; every wheel
motor is reversible, CA_R_REV set, so motor commands are in [-1, 1]; NaN = stopped):

Differential (airframe 10048 ``sihsim_rover_differential``, PX4 ``rover_differential``,
DifferentialActControl inverse kinematics with throttle t and normalised speed difference s):

* ``actuator_motors.control[0]`` = right wheel side = t − s (PWM_MAIN_FUNC1 101 "Right wheel")
* ``actuator_motors.control[1]`` = left wheel side  = t + s (PWM_MAIN_FUNC2 102 "Left wheel")
* + on both = forward (+x body); s > 0 (left faster than right) turns right: yaw increases.

Ackermann (airframe 10045 ``sihsim_rover_ackermann``, PX4 ``rover_ackermann``,
AckermannActControl; SIH_VEHICLE_TYPE 5):

* ``actuator_motors.control[0]`` = drive throttle t in [-1, 1], + = forward (PWM_MAIN_FUNC2 101)
* ``actuator_servos.control[0]`` = normalised steering in [-1, 1] (PWM_MAIN_FUNC1 201),
  steering angle = control · RA_MAX_STR_ANG; + = front wheels to the right: driving forward
  the yaw increases.

Mecanum (airframe 10049 ``sihsim_rover_mecanum``, PX4 ``rover_mecanum``, MecanumActControl
inverse kinematics with throttle x, throttle y (+ = right) and normalised speed difference s):

* ``actuator_motors.control[0]`` = right front = x − y − s (PWM_MAIN_FUNC1 101)
* ``actuator_motors.control[1]`` = left front  = x + y + s (PWM_MAIN_FUNC2 102)
* ``actuator_motors.control[2]`` = right back  = x + y − s (PWM_MAIN_FUNC3 103)
* ``actuator_motors.control[3]`` = left back   = x − y + s (PWM_MAIN_FUNC4 104)
* so x > 0 drives forward (+x body), y > 0 drives right (+y body), s > 0 turns right (yaw
  increases) on the spot.

Unused motor and servo slots are ignored. Models: :mod:`.planar` (the shared body, friction and
integration), :mod:`.ackermann` (PX4 SIH's model), :mod:`.differential`, :mod:`.mecanum`;
registry entries in :mod:`.entries`, their parameters in :mod:`.params`.
"""

from hil.dynamics.rover.ackermann import AckermannRover
from hil.dynamics.rover.differential import DifferentialRover
from hil.dynamics.rover.mecanum import MecanumRover
from hil.dynamics.rover.planar import PlanarRover, RoverConfig, rover_config_from_params

__all__ = ["AckermannRover", "DifferentialRover", "MecanumRover", "PlanarRover", "RoverConfig",
           "rover_config_from_params"]
