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


def test_latest_value_topic_update_returns_newest_once():
    bus = Bus()
    sub = bus.subscribe(vehicle_status)
    assert sub.update() is None and sub.peek() is None and bus.latest(vehicle_status) is None
    for t in (1, 2, 3):
        bus.publish(vehicle_status, VehicleStatus(timestamp_us=t))
    assert sub.update().timestamp_us == 3  # queue length 1: only the newest
    assert sub.update() is None
    assert sub.peek().timestamp_us == 3 and bus.latest(vehicle_status).timestamp_us == 3


def test_advertised_publication_is_the_same_as_bus_publish():
    bus = Bus()
    pub = bus.advertise(vehicle_status)
    sub = bus.subscribe(vehicle_status)
    qpub, qsub = bus.advertise(mavlink_log), bus.subscribe(mavlink_log)
    assert pub.topic is vehicle_status and bus.generation(vehicle_status) == 0
    pub.publish(VehicleStatus(timestamp_us=5))
    bus.publish(vehicle_status, VehicleStatus(timestamp_us=6))
    pub.publish(VehicleStatus(timestamp_us=7))
    assert bus.generation(vehicle_status) == 3 and sub.update().timestamp_us == 7
    for i in range(3):
        qpub.publish(MavlinkLog(timestamp_us=i, text=str(i)))
    assert [qsub.update().timestamp_us for _ in range(3)] == [0, 1, 2]
    with pytest.raises(TypeError):
        pub.publish(MavlinkLog(timestamp_us=0, text="x"))
    assert bus.generation(vehicle_status) == 3


def test_channel_is_the_live_latest_value_and_generation():
    bus = Bus()
    ch = bus.channel(vehicle_status)
    assert ch.latest is None and ch.generation == 0
    msg = VehicleStatus(timestamp_us=5)
    bus.publish(vehicle_status, msg)
    assert ch.latest is msg and ch.generation == 1 and bus.channel(vehicle_status) is ch
