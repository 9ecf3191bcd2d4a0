"""SET_POSITION_TARGET_* and SET_ATTITUDE_TARGET over UDP: type_mask classes, frames, texts,
gating and the OFFBOARD-only publication."""

from __future__ import annotations

import math

import pytest
from mavlink_harness import Harness

from fcu.msg import topics
from fcu.msg.estimate import VehicleAttitude, VehicleLocalPosition
from fcu.msg.status import HomePosition, NavState, VehicleStatus

NAN = float("nan")
LOCAL_NED, BODY_NED = 1, 8


def same(a, b) -> bool:
    return all((math.isnan(x) and math.isnan(y)) or x == pytest.approx(y, abs=1e-5)
               for x, y in zip(a, b, strict=True))


def offboard(h: Harness) -> None:
    h.bus.publish(topics.vehicle_status, VehicleStatus(h.now_us, nav_state=NavState.OFFBOARD))


def send_local(h: Harness, mask: int, frame: int = LOCAL_NED, pos=(1.0, 2.0, -3.0), vel=(0.5, -0.5, 0.25),
               acc=(0.1, 0.2, 0.3), yaw=1.0, yaw_rate=0.2, target=(1, 1)) -> None:
    h.send(h.peer.mav.set_position_target_local_ned_encode(1234, target[0], target[1], frame, mask,
                                                           *pos, *vel, *acc, yaw, yaw_rate))


@pytest.fixture
def subs(h):
    return (h.bus.subscribe(topics.offboard_control_mode), h.bus.subscribe(topics.trajectory_setpoint),
            h.bus.subscribe(topics.mavlink_log))


@pytest.mark.parametrize("mask, flags, pos, vel, acc, yaw, yawspeed", [
    (3576, (True, False, False), (1.0, 2.0, -3.0), (NAN,) * 3, (NAN,) * 3, NAN, NAN),  # position
    (3527, (False, True, False), (NAN,) * 3, (0.5, -0.5, 0.25), (NAN,) * 3, NAN, NAN),  # velocity
    (1479, (False, True, False), (NAN,) * 3, (0.5, -0.5, 0.25), (NAN,) * 3, NAN, 0.2),  # velocity + yaw rate
    (2552, (True, False, False), (1.0, 2.0, -3.0), (NAN,) * 3, (NAN,) * 3, 1.0, NAN),  # position + yaw
    (3135, (False, False, True), (NAN,) * 3, (NAN,) * 3, (0.1, 0.2, 0.3), NAN, NAN),  # acceleration only
    (3520, (True, True, False), (1.0, 2.0, -3.0), (0.5, -0.5, 0.25), (NAN,) * 3, NAN, NAN),  # pos + vel ff
    (3072, (True, True, True), (1.0, 2.0, -3.0), (0.5, -0.5, 0.25), (0.1, 0.2, 0.3), NAN, NAN),  # all
    (3580, (True, False, False), (1.0, 2.0, NAN), (NAN,) * 3, (NAN,) * 3, NAN, NAN),  # z ignored
])
def test_local_ned_type_masks(h, subs, mask, flags, pos, vel, acc, yaw, yawspeed):
    ocm_sub, traj_sub, _ = subs
    offboard(h)
    send_local(h, mask)
    ocm = ocm_sub.update()
    assert (ocm.position, ocm.velocity, ocm.acceleration, ocm.attitude) == (*flags, False)
    assert ocm.timestamp_us == h.now_us - 2500
    sp = traj_sub.update()
    assert same(sp.position_ned, pos) and same(sp.velocity_ned, vel) and same(sp.acceleration_ned, acc)
    assert same((sp.yaw, sp.yawspeed), (yaw, yawspeed))


def test_nan_in_used_position_is_not_controlled(h, subs):
    ocm_sub, traj_sub, _ = subs
    offboard(h)
    send_local(h, 3576, pos=(NAN, NAN, -5.0))
    assert ocm_sub.update().position
    assert same(traj_sub.update().position_ned, (NAN, NAN, -5.0))
    send_local(h, 3576, pos=(NAN, NAN, NAN))  # all used fields NaN -> invalid
    assert ocm_sub.update() is None


def test_body_ned_velocity_rotated_by_heading(h, subs):
    ocm_sub, traj_sub, log_sub = subs
    offboard(h)
    c = math.cos(math.pi / 4)
    h.bus.publish(topics.vehicle_attitude, VehicleAttitude(h.now_us, q=(c, 0.0, 0.0, c)))  # yaw 90°
    send_local(h, 3527, BODY_NED, vel=(1.0, 0.0, 0.5))
    sp = traj_sub.update()
    assert same(sp.velocity_ned, (0.0, 1.0, 0.5))  # forward = east
    assert same(sp.position_ned, (NAN,) * 3)
    send_local(h, 3527 | 16, BODY_NED, vel=(1.0, 0.0, 0.5))  # VY ignored -> whole velocity NaN -> invalid
    assert traj_sub.update() is None
    assert log_sub.update().text == "SET_POSITION_TARGET_LOCAL_NED invalid"
    send_local(h, 3576, BODY_NED)  # position-only BODY_NED is invalid: position discarded
    assert traj_sub.update() is None and log_sub.update().text == "SET_POSITION_TARGET_LOCAL_NED invalid"


def test_body_ned_acceleration_rotated_by_full_attitude(h, subs):
    _, traj_sub, _ = subs
    offboard(h)
    c = math.cos(math.pi / 4)
    h.bus.publish(topics.vehicle_attitude, VehicleAttitude(h.now_us, q=(c, c, 0.0, 0.0)))  # roll 90°
    send_local(h, 3135, BODY_NED, acc=(0.0, 1.0, 0.0))
    assert same(traj_sub.update().acceleration_ned, (0.0, 0.0, 1.0))  # body right = down


def test_texts_for_bad_frames_force_and_empty(h, subs):
    ocm_sub, traj_sub, log_sub = subs
    offboard(h)
    send_local(h, 3576, frame=12)
    entry = log_sub.update()
    assert entry.text == "SET_POSITION_TARGET_LOCAL_NED coordinate frame 12 unsupported"
    assert entry.severity == 2
    send_local(h, 3135 | 512)
    assert log_sub.update().text == "SET_POSITION_TARGET_LOCAL_NED force not supported"
    send_local(h, 0xFFF)
    assert log_sub.update().text == "SET_POSITION_TARGET_LOCAL_NED invalid"
    assert ocm_sub.update() is None and traj_sub.update() is None
    chunks = [m for m in h.peer.of_type("STATUSTEXT") if m.id != 0]
    text = "".join(m.text for m in chunks if m.id == chunks[0].id)
    assert text == "SET_POSITION_TARGET_LOCAL_NED coordinate frame 12 unsupported"
    assert chunks[0].severity == 2


def test_outside_offboard_only_proof_of_life(h, subs):
    ocm_sub, traj_sub, _ = subs
    h.bus.publish(topics.vehicle_status, VehicleStatus(h.now_us, nav_state=NavState.POSCTL))
    send_local(h, 3576)
    assert ocm_sub.update().position
    assert traj_sub.update() is None
    offboard(h)
    send_local(h, 3576)
    assert traj_sub.update() is not None


def test_setpoint_targeting_and_fwdextsp(h, subs):
    ocm_sub, _, _ = subs
    send_local(h, 3576, target=(2, 1))
    send_local(h, 3576, target=(1, 7))
    assert ocm_sub.update() is None
    send_local(h, 3576, target=(0, 0))
    assert ocm_sub.update() is not None
    h.params.set("MAV_FWDEXTSP", 0)
    send_local(h, 3576)
    assert ocm_sub.update() is None


def test_attitude_target(h):
    ocm_sub = h.bus.subscribe(topics.offboard_control_mode)
    att_sub = h.bus.subscribe(topics.vehicle_attitude_setpoint)
    rates_sub = h.bus.subscribe(topics.vehicle_rates_setpoint)
    offboard(h)
    q = (0.9238795, 0.0, 0.0, 0.3826834)
    mav = h.peer.mav
    h.send(mav.set_attitude_target_encode(0, 1, 1, 7, q, 0.0, 0.0, 0.0, 0.6))  # attitude only
    ocm = ocm_sub.update()
    assert (ocm.attitude, ocm.body_rate) == (True, False)
    sp = att_sub.update()
    assert same(sp.q_d, q) and same(sp.thrust_body, (0.0, 0.0, -0.6)) and rates_sub.update() is None
    h.send(mav.set_attitude_target_encode(0, 1, 1, 128, q, 0.1, -0.2, 0.3, 0.5))  # rates only
    ocm = ocm_sub.update()
    assert (ocm.attitude, ocm.body_rate) == (False, True)
    r = rates_sub.update()
    assert same((r.roll, r.pitch, r.yaw), (0.1, -0.2, 0.3)) and same(r.thrust_body, (0.0, 0.0, -0.5))
    h.send(mav.set_attitude_target_encode(0, 1, 1, 128 | 1, q, 0.1, -0.2, 0.3, 0.5))  # nothing usable
    assert ocm_sub.update() is None
    h.params.set("MAV_TYPE", 1)  # fixed wing: +x thrust
    h.send(mav.set_attitude_target_encode(0, 1, 1, 7, q, 0.0, 0.0, 0.0, 0.6))
    assert same(att_sub.update().thrust_body, (0.6, 0.0, 0.0))


def test_global_int_projected():
    pytest.importorskip("fcu.geo")
    h = Harness()
    try:
        traj_sub = h.bus.subscribe(topics.trajectory_setpoint)
        offboard(h)
        h.bus.publish(topics.vehicle_local_position, VehicleLocalPosition(
            h.now_us, xy_valid=True, z_valid=True, xy_global=True, z_global=True, ref_lat=47.0, ref_lon=8.0,
            ref_alt=400.0))
        h.bus.publish(topics.home_position, HomePosition(h.now_us, alt=400.0, valid_alt=True,
                                                         valid_hpos=True))
        mav = h.peer.mav
        h.send(mav.set_position_target_global_int_encode(0, 1, 1, 5, 3576, 470001000, 80000000, 410.0,
                                                         0, 0, 0, 0, 0, 0, 0, 0))
        sp = traj_sub.update()
        assert sp.position_ned[0] == pytest.approx(11.1, abs=0.1) and sp.position_ned[1] == pytest.approx(0.0)
        assert sp.position_ned[2] == pytest.approx(-10.0)
        h.send(mav.set_position_target_global_int_encode(0, 1, 1, 3, 3576, 470001000, 80000000, 410.0,
                                                         0, 0, 0, 0, 0, 0, 0, 0))
        assert traj_sub.update() is None
    finally:
        h.close()


def test_global_int_without_reference_dropped_silently(h):
    ocm_sub = h.bus.subscribe(topics.offboard_control_mode)
    log_sub = h.bus.subscribe(topics.mavlink_log)
    h.send(h.peer.mav.set_position_target_global_int_encode(0, 1, 1, 5, 3576, 470001000, 80000000, 410.0,
                                                            0, 0, 0, 0, 0, 0, 0, 0))
    assert ocm_sub.update() is None and log_sub.update() is None
    h.send(h.peer.mav.set_position_target_global_int_encode(0, 1, 1, 5, 3527, 0, 0, 0, 1.0, 2.0, 0.0,
                                                            0, 0, 0, 0, 0))
    assert ocm_sub.update().velocity


def test_attitude_target_with_attitude_and_rates_publishes_only_the_attitude(h):
    ocm_sub = h.bus.subscribe(topics.offboard_control_mode)
    att_sub = h.bus.subscribe(topics.vehicle_attitude_setpoint)
    rates_sub = h.bus.subscribe(topics.vehicle_rates_setpoint)
    offboard(h)
    q = (1.0, 0.0, 0.0, 0.0)
    h.send(h.peer.mav.set_attitude_target_encode(0, 1, 1, 0, q, 0.1, -0.2, 0.3, 0.5))  # both used
    ocm = ocm_sub.update()
    assert (ocm.attitude, ocm.body_rate) == (True, True)
    assert att_sub.update() is not None
    assert rates_sub.update() is None
