import pytest

from fcu.bus import Bus, Topic
from fcu.msg import MavlinkLog, VehicleStatus
from fcu.msg.topics import mavlink_log, vehicle_status


def test_latest_value_and_updated():
    bus = Bus()
    sub = bus.subscribe(vehicle_status)
    assert not sub.updated() and sub.get() is None
    bus.publish(vehicle_status, VehicleStatus(timestamp_us=1))
    bus.publish(vehicle_status, VehicleStatus(timestamp_us=2))
    assert sub.updated()
    assert sub.get().timestamp_us == 2
    assert not sub.updated()
    assert bus.generation(vehicle_status) == 2


def test_queued_topic_delivers_in_order_and_drops_oldest():
    bus = Bus()
    sub = bus.subscribe(mavlink_log)
    for i in range(mavlink_log.queue_len + 3):
        bus.publish(mavlink_log, MavlinkLog(timestamp_us=i, text=str(i)))
    got = []
    while (m := sub.update()) is not None:
        got.append(m.timestamp_us)
    assert got == list(range(3, mavlink_log.queue_len + 3))
    assert sub.update() is None


def test_wrong_type_is_rejected():
    bus = Bus()
    with pytest.raises(TypeError):
        bus.publish(vehicle_status, MavlinkLog(timestamp_us=0, text="x"))


def test_same_name_different_type_is_rejected():
    bus = Bus()
    bus.subscribe(vehicle_status)
    with pytest.raises(TypeError):
        bus.subscribe(Topic("vehicle_status", MavlinkLog))
