"""Transport details that need no second process: Cyclone's loopback-only configuration and
QoS, Zenoh key expressions, the attachment layout, and how a Zenoh sample is sorted."""

from __future__ import annotations

import socket
import struct

import pytest

from fcu.dds.px4_msgs import MSGS
from fcu.dds.topics import IN_BY_NAME, OUT_BY_NAME, default_namespace


def test_cyclone_default_config_stays_on_loopback() -> None:
    pytest.importorskip("cyclonedds")
    from drivers.dds.cyclone import loopback_config
    xml = loopback_config()
    assert '<NetworkInterface name="lo"/>' in xml
    assert "<AllowMulticast>false</AllowMulticast>" in xml
    assert '<Peer Address="127.0.0.1"/>' in xml
    assert "<SPDPInterval>1s</SPDPInterval>" in xml


def test_cyclone_qos_is_px4s() -> None:
    pytest.importorskip("cyclonedds")
    from cyclonedds.core import Policy

    from drivers.dds.cyclone import reader_qos, writer_qos
    w = writer_qos()
    assert w[Policy.Reliability] == Policy.Reliability.BestEffort
    assert w[Policy.Durability] == Policy.Durability.TransientLocal
    assert w[Policy.DataRepresentation] == Policy.DataRepresentation(use_cdrv0_representation=True)
    r = reader_qos(IN_BY_NAME["vehicle_command"].queue_len)
    assert r[Policy.Reliability] == Policy.Reliability.BestEffort
    assert r[Policy.Durability] == Policy.Durability.Volatile
    assert r[Policy.History] == Policy.History.KeepLast(16)


def test_cyclone_transport_names_and_close(monkeypatch) -> None:
    pytest.importorskip("cyclonedds")
    from drivers.dds.cyclone import CycloneTransport
    monkeypatch.delenv("CYCLONEDDS_URI", raising=False)
    tr = CycloneTransport(domain_id=229, namespace="uav7")
    try:
        assert tr.description == "DDS domain 229, topics rt/uav7/fmu/{in,out}/* (loopback only)"
        names = tr.dds_names()
        assert "rt/uav7/fmu/in/offboard_control_mode" in names
        assert "rt/uav7/fmu/out/vehicle_status" in names
        assert tr.take() == []
    finally:
        tr.close()
        tr.close()  # idempotent


def test_sitl_namespace_choice() -> None:
    assert default_namespace(0, None) == ""
    assert default_namespace(2, None) == "px4_2"
    assert default_namespace(2, "drone") == "drone"


def test_zenoh_keys_and_attachment() -> None:
    pytest.importorskip("zenoh")
    from drivers.dds.zenoh import attachment, topic_key
    key = topic_key(0, "", IN_BY_NAME["trajectory_setpoint"])
    assert key == ("0/fmu/in/trajectory_setpoint/px4_msgs::msg::dds_::TrajectorySetpoint_/"
                   + MSGS["TrajectorySetpoint"].rihs01)
    rihs = MSGS["TrajectorySetpoint"].rihs01
    assert rihs.startswith("RIHS01_") and len(rihs) == 71
    assert topic_key(3, "uav1", OUT_BY_NAME["vehicle_status"]).startswith(
        "3/uav1/fmu/out/vehicle_status/px4_msgs::msg::dds_::VehicleStatus_/RIHS01_")
    att = attachment(20, 123456789, bytes(range(16)))
    assert len(att) == 33
    assert struct.unpack("<qqB", att[:17]) == (20, 123456789, 16) and att[17:] == bytes(range(16))


class _Payload:
    def __init__(self, data: bytes) -> None:
        self.data = data

    def to_bytes(self) -> bytes:
        return self.data


class _Sample:
    def __init__(self, key: str, data: bytes) -> None:
        self.key_expr = key
        self.payload = _Payload(data)


def test_zenoh_samples_sorted_by_key() -> None:
    pytest.importorskip("zenoh")
    from drivers.dds.zenoh import ZenohTransport
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    tr = ZenohTransport(0, "", listen=[f"tcp/127.0.0.1:{port}"])
    try:
        base = "0/fmu/in/trajectory_setpoint/"
        tr._on_sample(_Sample(base + "px4_msgs::msg::dds_::TrajectorySetpoint_/RIHS01_abc", b"x"))
        tr._on_sample(_Sample(base + "px4_msgs::msg::dds_::TrajectorySetpoint_/TypeHashNotSupported", b"y"))
        tr._on_sample(_Sample(base + "px4_msgs::msg::dds_::VehicleCommand_/RIHS01_abc", b"z"))  # wrong type
        tr._on_sample(_Sample("0/fmu/in/goto_setpoint/px4_msgs::msg::dds_::GotoSetpoint_/RIHS01_0", b"w"))
        tr._on_sample(_Sample("1/fmu/in/trajectory_setpoint/x/y", b"v"))  # another domain
        assert tr.take() == [("trajectory_setpoint", b"x"), ("trajectory_setpoint", b"y")]
        assert tr.stats.wrong_type_writers == 1 and tr.stats.received == 2
    finally:
        tr.close()
