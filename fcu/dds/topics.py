"""The /fmu/in and /fmu/out topics fcu-emu serves, named as PX4's uXRCE-DDS client names them.

PX4 v1.15.0 (the release fcu-emu claims in AUTOPILOT_VERSION) has no message versioning: no
``.msg`` carries ``MESSAGE_VERSION``, so no topic has a ``_v<N>`` suffix (suffixes start with
v1.16, e.g. ``/fmu/out/vehicle_status_v1``). Its ``dds_topics.yaml`` has no ``rate_limit``
keys either: every publication is polled with ``orb_set_interval(UXRCE_DEFAULT_POLL_RATE)``
= 10 ms, i.e. at most 100 Hz per topic (:data:`POLL_INTERVAL_US`).

DDS names (``generate_topic_name``): ``rt/fmu/in/<name>`` / ``rt/fmu/out/<name>``, with a
namespace ``rt/<ns>/fmu/...``; ROS 2 shows them as ``/fmu/...`` and ``/<ns>/fmu/...``. DDS type
names are ``px4_msgs::msg::dds_::<Type>_``.
"""

from __future__ import annotations

from dataclasses import dataclass

from fcu.dds.px4_msgs import DDS_TOPICS_PUBLICATIONS, DDS_TOPICS_SUBSCRIPTIONS, MSGS

POLL_INTERVAL_US = 10_000
"""v1.15 ``UXRCE_DEFAULT_POLL_RATE`` (ms → µs): minimum interval between two samples of one
/fmu/out topic."""


@dataclass(frozen=True, slots=True)
class DdsTopic:
    """One served topic.

    Attributes:
        name: the uORB / ROS topic name without prefix, e.g. ``trajectory_setpoint``.
        px4_type: px4_msgs type, e.g. ``TrajectorySetpoint``.
        inbound: True for /fmu/in (ROS → PX4), False for /fmu/out.
        queue_len: uORB queue length of the topic (the /fmu/in reader depth is twice this).
    """

    name: str
    px4_type: str
    inbound: bool
    queue_len: int = 1

    @property
    def ros_name(self) -> str:
        """``fmu/in/<name>`` or ``fmu/out/<name>`` (+ ``_v<N>`` from MESSAGE_VERSION > 0)."""
        version = MSGS[self.px4_type].message_version
        suffix = f"_v{version}" if version else ""
        return f"fmu/{'in' if self.inbound else 'out'}/{self.name}{suffix}"

    def dds_name(self, namespace: str = "") -> str:
        """The DDS topic name: ``rt/[<ns>/]fmu/...``."""
        ns = namespace.strip("/")
        return f"rt/{ns}/{self.ros_name}" if ns else f"rt/{self.ros_name}"

    @property
    def dds_type_name(self) -> str:
        return MSGS[self.px4_type].dds_type_name


IN_TOPICS: tuple[DdsTopic, ...] = (
    DdsTopic("offboard_control_mode", "OffboardControlMode", True),
    DdsTopic("trajectory_setpoint", "TrajectorySetpoint", True),
    DdsTopic("vehicle_attitude_setpoint", "VehicleAttitudeSetpoint", True),
    DdsTopic("vehicle_rates_setpoint", "VehicleRatesSetpoint", True),
    DdsTopic("vehicle_thrust_setpoint", "VehicleThrustSetpoint", True),
    DdsTopic("vehicle_torque_setpoint", "VehicleTorqueSetpoint", True),
    DdsTopic("actuator_motors", "ActuatorMotors", True),
    DdsTopic("actuator_servos", "ActuatorServos", True),
    DdsTopic("vehicle_command", "VehicleCommand", True, queue_len=8),
)
"""The /fmu/in topics served (v1.15 ``subscriptions`` that reach an fcu-emu module). The rest
of the yaml's subscriptions (external modes, mocap/visual odometry, goto, rover, ...) are not
read."""

OUT_TOPICS: tuple[DdsTopic, ...] = (
    DdsTopic("battery_status", "BatteryStatus", False),
    DdsTopic("failsafe_flags", "FailsafeFlags", False),
    DdsTopic("sensor_combined", "SensorCombined", False),
    DdsTopic("timesync_status", "TimesyncStatus", False),
    DdsTopic("vehicle_attitude", "VehicleAttitude", False),
    DdsTopic("vehicle_control_mode", "VehicleControlMode", False),
    DdsTopic("vehicle_command_ack", "VehicleCommandAck", False, queue_len=4),
    DdsTopic("vehicle_global_position", "VehicleGlobalPosition", False),
    DdsTopic("vehicle_gps_position", "SensorGps", False),
    DdsTopic("vehicle_local_position", "VehicleLocalPosition", False),
    DdsTopic("vehicle_odometry", "VehicleOdometry", False),
    DdsTopic("vehicle_status", "VehicleStatus", False),
)
"""The /fmu/out topics published (v1.15 ``publications`` that fcu-emu has data for).
``vehicle_land_detected`` is not among v1.15's publications (it was added in a later
release), so it is not published."""

IN_BY_NAME = {t.name: t for t in IN_TOPICS}
OUT_BY_NAME = {t.name: t for t in OUT_TOPICS}


def release_table() -> dict[str, str]:
    """``/fmu/in/x`` / ``/fmu/out/x`` → px4_msgs type, from the pinned dds_topics.yaml."""
    return {topic: typ for topic, typ in (*DDS_TOPICS_PUBLICATIONS, *DDS_TOPICS_SUBSCRIPTIONS)}


def default_namespace(instance: int, env_namespace: str | None) -> str:
    """PX4 SITL's namespace choice (``px4-rc.simulator``/``rcS``): ``PX4_UXRCE_DDS_NS`` if set,
    else ``px4_<instance>`` for instance > 0, else none."""
    if env_namespace:
        return env_namespace
    return f"px4_{instance}" if instance > 0 else ""
