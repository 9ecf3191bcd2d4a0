"""MAVLink link status (PX4 ``telemetry_status.msg``), one message per link."""

from __future__ import annotations

from dataclasses import dataclass

HEARTBEAT_TIMEOUT_US = 2_500_000
"""PX4 ``telemetry_status::HEARTBEAT_TIMEOUT_US``: a remote counts as present this long after
its last HEARTBEAT."""

LINK_TYPE_GENERIC, LINK_TYPE_UBIQUITY_BULLET, LINK_TYPE_WIRE, LINK_TYPE_USB = 0, 1, 2, 3


@dataclass(slots=True)
class TelemetryStatus:
    """Topic ``telemetry_status`` (queue: one message per link, published by ``mavlink_tx`` once
    a second per link and at once when a remote appears).

    Attributes:
        timestamp_us: time of publication.
        link_index: the link's position in the endpoint (0-based; PX4: the instance).
        link_name: transport description, e.g. ``"udp 0.0.0.0:18570 -> 127.0.0.1:14550"``.
        type: LINK_TYPE_* (GENERIC for network links, WIRE for serial).
        mode: stream profile name (``"normal"``, ``"onboard"``, ``"radio"``).
        data_rate_bps: the link's configured data rate, 0 = unlimited.
        rate_multiplier: PX4's update_rate_mult (0.05..1).
        tx_message_count, rx_message_count, rx_parse_errors, tx_buffer_overruns: counters.
        heartbeat_type_gcs: a MAV_TYPE_GCS heartbeat arrived within HEARTBEAT_TIMEOUT_US.
        heartbeat_type_onboard_controller: same for MAV_TYPE_ONBOARD_CONTROLLER.
        heartbeat_gcs_last_us: time of the last GCS heartbeat on this link, 0 = never.
        heartbeat_last_us: time of the last heartbeat of any remote, 0 = never.
        remote_system_id, remote_component_id, remote_type: sender of that last heartbeat
            (0 / 0 / −1 before any).
    """

    timestamp_us: int
    link_index: int = 0
    link_name: str = ""
    type: int = LINK_TYPE_GENERIC
    mode: str = "normal"
    data_rate_bps: float = 0.0
    rate_multiplier: float = 1.0
    tx_message_count: int = 0
    rx_message_count: int = 0
    rx_parse_errors: int = 0
    tx_buffer_overruns: int = 0
    heartbeat_type_gcs: bool = False
    heartbeat_type_onboard_controller: bool = False
    heartbeat_gcs_last_us: int = 0
    heartbeat_last_us: int = 0
    remote_system_id: int = 0
    remote_component_id: int = 0
    remote_type: int = -1
