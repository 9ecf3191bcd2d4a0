"""Issue 2's bad input, whole vehicle in lockstep over UDP: setpoints PX4 rejects (all fields
ignored, unsupported frame, FORCE_SET), a NaN in a used field, a wrong target, random bytes,
bad commands. Each gets PX4's answer (STATUSTEXT text and severity, MAV_RESULT, or a silent
drop) and the loop keeps flying (reference: px4-offboard-behaviour.md §3, §7.1, §8.1).
"""

from __future__ import annotations

import itertools
import math
import random

import pytest

from fcu.msg import NavState
from fcu.msg.topics import actuator_motors, trajectory_setpoint
from tests.scenario.harness import MASK_POSITION, NAN, Scenario
from tests.scenario.test_offboard_flight import MAIN_OFFBOARD, enter_offboard_armed

SEVERITY_CRITICAL = 2
MASK_ALL_IGNORED = 0b0000_1101_1111_1111
MASK_ACCELERATION_FORCE = 0b0000_1110_0011_1111
"""Position and velocity ignored, acceleration used, FORCE_SET, yaw rate ignored."""
MASK_POS_Z_VEL_XY = 0b0000_1001_1110_0000
"""x, y, z, vx, vy used; vz, acceleration, yaw rate ignored; yaw used."""
CUSTOM_MODE_OFFBOARD = 6 << 16
RESULT_ACCEPTED, RESULT_TEMPORARILY_REJECTED, RESULT_UNSUPPORTED, RESULT_FAILED = 0, 1, 3, 4
CMD_ARM_DISARM, CMD_SET_MESSAGE_INTERVAL = 400, 511
HOVER = (0.0, 0.0, -5.0)
STEP_S = 0.05


def statustexts(s: Scenario) -> list[tuple[int, str]]:
    return s.statustexts()


def hover(s: Scenario) -> None:
    """Armed in Offboard, settled at HOVER (last valid setpoint sent 0.05 s before return)."""
    enter_offboard_armed(s)
    s.stream(lambda: s.position_sp(*HOVER, yaw=0.0), 8.0)
    assert dist_to(s, HOVER) < 0.3


def dist_to(s: Scenario, p: tuple[float, float, float]) -> float:
    return math.dist((s.pos.x, s.pos.y, s.pos.z), p)


def wait_for_offboard_loss(s: Scenario, make_msg, last_valid_s: float) -> float:
    """Stream ``make_msg`` until Offboard is left; returns the time since the last valid setpoint."""
    loss_t = s.vehicle.params["COM_OF_LOSS_T"]
    left = s.stream(make_msg, loss_t + 1.0, 1.0 / STEP_S,
                    until=lambda: s.status.nav_state != NavState.OFFBOARD)
    assert left, "the vehicle stayed in Offboard: the message counted as proof of life"
    return s.t - last_valid_s


@pytest.fixture
def flying(scenario):
    scenario.heartbeat_period_s = 1.0
    hover(scenario)
    return scenario


def _all_ignored(s: Scenario):
    return s.position_sp(10.0, 10.0, -10.0, yaw=1.0, mask=MASK_ALL_IGNORED)


def _frame_12(s: Scenario):
    return s.position_sp(10.0, 0.0, -5.0, yaw=0.0, frame=12)


def _frame_7(s: Scenario):
    return s.position_sp(10.0, 0.0, -5.0, yaw=0.0, frame=7)


def _force_set(s: Scenario):
    return s.position_sp(0.0, 0.0, 0.0, mask=MASK_ACCELERATION_FORCE, a=(3.0, 0.0, -3.0))


@pytest.mark.parametrize(("make", "text"), [
    (_all_ignored, "SET_POSITION_TARGET_LOCAL_NED invalid"),
    (_frame_12, "SET_POSITION_TARGET_LOCAL_NED coordinate frame 12 unsupported"),
    (_frame_7, "SET_POSITION_TARGET_LOCAL_NED coordinate frame 7 unsupported"),
    (_force_set, "SET_POSITION_TARGET_LOCAL_NED force not supported"),
], ids=["all-ignored", "frame-12", "frame-7", "force-set"])
def test_rejected_setpoint_gets_px4_text_no_effect_and_no_proof_of_life(flying, make, text):
    s = flying
    last_valid = s.t - STEP_S
    traj_gen = s.vehicle.bus.generation(trajectory_setpoint)
    before = len(statustexts(s))
    s.stream(lambda: make(s), 0.6, 1.0 / STEP_S)
    texts = statustexts(s)[before:]
    assert (SEVERITY_CRITICAL, text) in texts, texts
    assert all(t == text for _, t in texts), texts
    assert s.vehicle.bus.generation(trajectory_setpoint) == traj_gen, "a rejected setpoint was published"
    assert s.status.nav_state == NavState.OFFBOARD
    assert dist_to(s, HOVER) < 0.3

    since_valid = wait_for_offboard_loss(s, lambda: make(s), last_valid)
    loss_t = s.vehicle.params["COM_OF_LOSS_T"]
    assert loss_t <= since_valid <= loss_t + 0.15, f"lost after {since_valid:.3f} s"
    assert s.status.nav_state == NavState.POSCTL and s.status.armed


def test_nan_in_used_position_field_counts_as_proof_of_life_and_stops_safely(flying):
    """PX4 copies a NaN in a used field as is (= not controlled). x NaN with y, z set is an
    x/y pair mismatch, so PX4's position control runs its failsafe setpoint ("stop and wait":
    zero velocity) — the vehicle stays put instead of flying to y = 2, keeps Offboard."""
    s = flying
    start = (s.pos.x, s.pos.y, s.pos.z)
    before = len(statustexts(s))
    bad_motors: list[float] = []
    speeds: list[float] = []

    def watch() -> bool:
        m = s.vehicle.bus.latest(actuator_motors)
        if s.status.armed and not all(math.isfinite(u) for u in m.control[:4]):
            bad_motors.append(s.t)
        speeds.append(math.hypot(s.pos.vx, s.pos.vy, s.pos.vz))
        return False

    loss_t = s.vehicle.params["COM_OF_LOSS_T"]
    s.stream(lambda: s.position_sp(NAN, 2.0, -5.0, yaw=0.0), loss_t + 2.0, 1.0 / STEP_S, until=watch)
    sp = s.vehicle.bus.latest(trajectory_setpoint)
    assert math.isnan(sp.position_ned[0]) and sp.position_ned[1:] == (2.0, -5.0)
    assert s.status.nav_state == NavState.OFFBOARD and s.status.armed and not s.status.failsafe
    assert statustexts(s)[before:] == []
    assert bad_motors == []
    assert max(speeds) < 0.5, f"moved at up to {max(speeds):.2f} m/s"
    assert dist_to(s, start) < 0.5, f"drifted {dist_to(s, start):.2f} m"


def test_nan_axes_with_a_velocity_on_them_are_just_not_position_controlled(flying):
    """x, y position NaN but vx = vy = 0 given, z = −6: x/y are velocity controlled (held),
    z climbs to the new altitude."""
    s = flying
    start_xy = (s.pos.x, s.pos.y)
    s.stream(lambda: s.position_sp(NAN, NAN, -6.0, yaw=0.0, mask=MASK_POS_Z_VEL_XY), 5.0)
    assert abs(s.pos.z + 6.0) < 0.3, s.pos.z
    assert math.dist((s.pos.x, s.pos.y), start_xy) < 0.3
    assert s.status.nav_state == NavState.OFFBOARD


def _garbage(rng: random.Random, frames: list[bytes]) -> bytes:
    kind = rng.randrange(4)
    if kind == 0:
        return rng.randbytes(rng.randint(1, 300))
    frame = bytearray(rng.choice(frames))
    if kind == 1:
        i = rng.randrange(len(frame))
        frame[i] ^= rng.randint(1, 255)
        return bytes(frame)
    if kind == 2:
        return bytes(frame[:rng.randint(1, len(frame) - 1)]) + rng.randbytes(rng.randint(0, 40))
    return bytes([0xFD, rng.randint(0, 255)]) + rng.randbytes(rng.randint(0, 60))


def test_random_bytes_on_the_link_are_counted_and_the_hover_holds(flying):
    s = flying
    rng = random.Random(20261212)
    mav = s.client.mav
    frames = [mav.heartbeat_encode(6, 8, 0, 0, 0, 4).pack(mav),
              s.position_sp(30.0, -30.0, -1.0, yaw=2.0).pack(mav),
              mav.command_long_encode(1, 1, CMD_ARM_DISARM, 0, 0.0, 21196.0, 0, 0, 0, 0, 0).pack(mav),
              mav.set_mode_encode(1, 1, 4 << 16 | 6 << 24).pack(mav)]
    start = (s.pos.x, s.pos.y, s.pos.z)
    stats = s.link.stats
    bad_before = stats.rx_bad_crc + stats.rx_garbage + stats.rx_unknown + stats.rx_parser_errors
    hb_before = len(s.heartbeats())
    worst = [0.0]

    def watch() -> bool:
        worst[0] = max(worst[0], dist_to(s, start))
        return False

    for _ in range(50):
        for _ in range(4):
            s.send_bytes(_garbage(rng, frames))
        s.send(s.position_sp(*HOVER, yaw=0.0))
        s.run(STEP_S, until=watch)
    assert s.status.nav_state == NavState.OFFBOARD and s.status.armed
    assert worst[0] < 0.3, f"hover moved {worst[0]:.2f} m"
    new_hb = s.heartbeats()[hb_before:]
    assert len(new_hb) >= 2 and all(hb.custom_mode == CUSTOM_MODE_OFFBOARD for hb in new_hb)
    assert stats.rx_bad_crc > 0
    bad_after = stats.rx_bad_crc + stats.rx_garbage + stats.rx_unknown + stats.rx_parser_errors
    assert bad_after - bad_before >= 50, (bad_before, bad_after)
    assert stats.rx_handler_errors == 0


def test_setpoint_for_another_system_is_dropped_silently(flying):
    s = flying
    last_valid = s.t - STEP_S
    ignored = s.link.stats.rx_ignored
    before = len(statustexts(s))
    n = itertools.count()

    def other():
        ts, tc = (42, 1) if next(n) % 2 else (1, 42)
        return s.client.mav.set_position_target_local_ned_encode(
            0, ts, tc, 1, MASK_POSITION, 10.0, 0.0, -5.0, 0, 0, 0, 0, 0, 0, 0.0, 0.0)

    s.stream(other, 0.6, 1.0 / STEP_S)
    assert s.link.stats.rx_ignored - ignored == 12
    assert statustexts(s)[before:] == []
    assert dist_to(s, HOVER) < 0.3
    since_valid = wait_for_offboard_loss(s, other, last_valid)
    assert since_valid <= s.vehicle.params["COM_OF_LOSS_T"] + 0.15
    s.run(0.1)
    assert [t for _, t in statustexts(s)[before:]] == ["Failsafe activated"]


def test_bad_commands_in_flight(flying):
    s = flying
    assert [a.result for a in s.command(4242, 1.0)] == [RESULT_UNSUPPORTED]

    before = len(statustexts(s))
    acks_before = len(s.client.of_type("COMMAND_ACK"))
    s.command(CMD_ARM_DISARM, 2.0)
    s.run(0.25)
    assert s.client.of_type("COMMAND_ACK")[acks_before:] == [], "PX4 sends no ACK for this"
    assert statustexts(s)[before:] == [(SEVERITY_CRITICAL, "Unsupported ARM_DISARM param: 2.000")]
    assert s.status.armed

    assert [a.result for a in s.command(CMD_SET_MESSAGE_INTERVAL, 0.0, 100_000.0)] == [RESULT_FAILED]
    s.stream(lambda: s.position_sp(*HOVER, yaw=0.0), 1.0)
    assert s.status.nav_state == NavState.OFFBOARD and s.status.armed
    assert dist_to(s, HOVER) < 0.3


def test_disarmed_offboard_without_stream_is_accepted_but_arming_is_rejected(scenario):
    s = scenario
    s.heartbeat_period_s = 1.0
    assert s.vehicle.bus.latest(trajectory_setpoint) is None
    assert [a.result for a in s.set_mode(MAIN_OFFBOARD)] == [RESULT_ACCEPTED]
    s.run(1.1)
    hb = s.heartbeats()[-1]
    assert hb.custom_mode == CUSTOM_MODE_OFFBOARD and hb.base_mode & 128 == 0
    before = len(statustexts(s))
    assert [a.result for a in s.arm()] == [RESULT_TEMPORARILY_REJECTED]
    s.run(0.1)
    denied = (SEVERITY_CRITICAL, "Arming denied: Resolve system health failures first")
    assert denied in statustexts(s)[before:]
    assert not s.status.armed
    assert s.status.nav_state == NavState.OFFBOARD
