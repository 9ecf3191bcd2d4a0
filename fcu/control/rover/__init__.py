"""PX4's rover modules, following PX4 v1.16 (``src/modules/rover_differential``,
``rover_ackermann``, ``rover_mecanum``, ``src/lib/rover_control``; messages
RoverPositionSetpoint / RoverSpeedSetpoint / RoverAttitudeSetpoint / RoverRateSetpoint /
RoverThrottleSetpoint / RoverSteeringSetpoint of that release, :mod:`fcu.msg.rover`).

* :mod:`.module`: the scheduler modules :class:`RoverDifferential`, :class:`RoverAckermann`,
  :class:`RoverMecanum` and :func:`rover_module_for` (by CA_AIRFRAME);
* :mod:`.modes`: setpoints per mode (manual modes, auto from the navigator's triplet, Offboard);
* :mod:`.position`, :mod:`.stages`, :mod:`.actuators`: the stages of the setpoint hierarchy
  Position → Speed → Attitude → Rate → Throttle/Steering → actuators;
* :mod:`.control`: the shared control functions (RoverControl, PID, slew rates, pure pursuit);
* :mod:`.params`: RO_*, RD_*, RA_*, RM_*, PP_* parameters.
"""

from fcu.control.rover.module import (
    RoverAckermann,
    RoverDifferential,
    RoverMecanum,
    RoverModule,
    rover_module_for,
)

__all__ = ["RoverAckermann", "RoverDifferential", "RoverMecanum", "RoverModule", "rover_module_for"]
