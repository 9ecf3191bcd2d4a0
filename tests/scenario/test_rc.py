"""Issue 5 must-shows: RC and MAVLink-joystick manual control against the whole vehicle in
lockstep — stick override (COM_RC_OVERRIDE), RC loss (NAV_RCL_ACT with the COM_FAIL_ACT_T Hold
delay, COM_RCL_EXCEPT), RC + offboard lost together, RC missing at arming, kill switch, arming
by switch and by stick gesture, the flight-mode switch, and the manual modes flown with sticks.

The RC is a virtual SBUS/CRSF receiver (real frames through the real parsers, rc_update and
manual_control) given to the vehicle; the joystick is pymavlink's MANUAL_CONTROL at 10 Hz over
the UDP link. Facts from ``/work/shared/reference/px4-offboard-behaviour.md`` §5–§7: loss after
COM_RC_LOSS_T (0.5 s; rc_update repeats an unchanged RC sample only every 300 ms and
manual_control re-runs at least every 200 ms, the commander checks at 10 Hz), "Failsafe
activated: entering Hold for 5 seconds" (CRITICAL) then Return, "Pilot took over using sticks"
(INFO) → Position mode, "Manual control lost" / "Manual control regained after X s".
"""

from __future__ import annotations

import math

import pytest

from drivers.rc.virtual import VirtualCrsfInput, VirtualSbusInput
from fcu.msg import NavState
from fcu.msg.topics import actuator_armed, vehicle_angular_velocity, vehicle_attitude
from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario

ACCEPTED = 0
CRITICAL, INFO = 2, 6
POSCTL_MODE = 3 << 16
HOLD_MODE = (4 << 16) | (3 << 24)
RC_MAP = {"RC_CHAN_CNT": 8, "RC_MAP_ROLL": 1, "RC_MAP_PITCH": 2, "RC_MAP_THROTTLE": 3, "RC_MAP_YAW": 4}
"""A calibrated AETR transmitter (PX4 needs RC_CHAN_CNT and the RC_MAP_* from calibration)."""
FAIL_ACT_T = 5.0
HOLD_TEXT = (CRITICAL, "Failsafe activated: entering Hold for 5 seconds")
OVERRIDE_TEXT = (INFO, "Pilot took over using sticks")
LOST_TEXT = (INFO, "Manual control lost")
NAN = math.nan


def us(v: float) -> int:
    """Stick −1..1 → pulse width (RCn_MIN 1000, TRIM 1500, MAX 2000)."""
    return round(1500 + 500 * v)


class RcScenario(Scenario):
    """:class:`Scenario` with a virtual receiver (or none) given to the vehicle."""

    def __init__(self, config: VehicleConfig, rc=None) -> None:
        self.rc = rc
        super().__init__(config, rc_inputs=[rc] if rc is not None else [])

    def sticks(self, roll: float = 0.0, pitch: float = 0.0, throttle: float = 0.0, yaw: float = 0.0) -> None:
        self.rc.set_channels((us(roll), us(pitch), us(throttle), us(yaw)))

    def channel(self, n: int, value_us: int) -> None:
        ch = list(self.rc.channels_us)
        ch[n - 1] = value_us
        self.rc.set_channels(ch)

    def new_texts(self, since: int) -> list[tuple[int, str]]:
        return self.statustexts()[since:]

    @property
    def nav(self) -> int:
        return self.status.nav_state


@pytest.fixture
def opened():
    made: list[RcScenario] = []

    def open_(rc: str | None = "sbus", **params) -> RcScenario:
        rx = None
        if rc == "sbus":
            rx = VirtualSbusInput(channels_us=(1500,) * 8 + (1000,) * 8)
        elif rc == "crsf":
            rx = VirtualCrsfInput(channels_us=(1500,) * 8 + (1000,) * 8)
        # SIH physics (airframe 10040): centred throttle in the manual modes is MPC_THR_HOVER,
        # which is the hover thrust of this vehicle (not of the x500, whose airframe says 0.60).
        s = RcScenario(VehicleConfig(airframe=10040, params={**RC_MAP, **params}), rx)
        made.append(s)
        return s

    yield open_
    for s in made:
        s.close()


def fly_offboard(s: RcScenario, z: float = -3.0, seconds: float = 4.0):
    """Stream, switch to Offboard, arm, climb; returns the setpoint factory."""
    sp = lambda: s.position_sp(0, 0, z, yaw=0.0)  # noqa: E731
    s.stream(sp, 1.2)  # > 1 s, so doc-strict mode accepts it too
    assert [a.result for a in s.set_mode(6)] == [ACCEPTED]
    s.send(sp())
    assert [a.result for a in s.arm()] == [ACCEPTED]
    s.stream(sp, seconds)
    assert s.nav == NavState.OFFBOARD and s.status.armed
    return sp


def stream_until(s: RcScenario, sp, seconds: float, cond) -> float | None:
    """Keep streaming ``sp`` at 20 Hz for up to ``seconds``; time ``cond()`` became true."""
    if s.stream(sp, seconds, until=cond):
        return s.t
    return None


# --- stick override ------------------------------------------------------------------------------


@pytest.mark.parametrize("rc", ["sbus", "crsf"])
def test_stick_override_of_offboard_with_bit1(opened, rc):
    s = opened(rc, COM_RC_OVERRIDE=3)
    sp = fly_offboard(s)
    n = len(s.statustexts())
    s.sticks(roll=0.6)
    t0 = s.t
    t = stream_until(s, sp, 1.0, lambda: s.nav != NavState.OFFBOARD)
    assert t is not None and t - t0 < 0.1
    assert s.nav == NavState.POSCTL and s.status.nav_state_user_intention == NavState.POSCTL
    assert OVERRIDE_TEXT in s.new_texts(n)
    s.run(1.05)
    assert s.heartbeats()[-1].custom_mode == POSCTL_MODE


def test_no_stick_override_of_offboard_with_default(opened):
    s = opened()  # COM_RC_OVERRIDE = 1: auto modes only
    sp = fly_offboard(s)
    n = len(s.statustexts())
    for v in (0.6, -0.6, 0.0, 0.8):
        s.sticks(roll=v, pitch=-v, yaw=v)
        s.stream(sp, 0.5)
    assert s.nav == NavState.OFFBOARD
    assert OVERRIDE_TEXT not in s.new_texts(n)


def test_slow_stick_motion_does_not_override_but_deflection_does_in_doc_strict(opened):
    """Firmware: the stick *rate* must exceed COM_RC_STICK_OV %/s; a stick crawling at 10 %/s
    to full deflection never triggers. Doc-strict: the documented deflection threshold does."""
    for strict, expect in ((0, NavState.OFFBOARD), (1, NavState.POSCTL)):
        s = opened(COM_RC_OVERRIDE=3, EMU_DOC_STRICT=strict)
        sp = fly_offboard(s)
        for i in range(1, 21):
            s.sticks(roll=0.05 * i)  # +0.05 every 0.5 s = 10 %/s
            s.stream(sp, 0.5)
            if s.nav != NavState.OFFBOARD:
                break
        assert s.nav == expect, strict
        if strict:
            assert 0.3 < 0.05 * i < 0.36  # deflection just above COM_RC_STICK_OV = 30 % (+ RC1_DZ)


def test_stick_override_of_takeoff_and_hold_with_default(opened):
    s = opened()
    s.run(0.3)
    assert s.nav == NavState.POSCTL  # RC without a mode switch: POSCTL is the initial mode
    assert [a.result for a in s.arm()] == [ACCEPTED]
    assert [a.result for a in s.command(22, NAN, 0, 0, NAN, NAN, NAN, NAN)] == [ACCEPTED]
    assert s.run(3.0, until=lambda: s.nav == NavState.AUTO_TAKEOFF)
    s.run(1.0)
    n = len(s.statustexts())
    s.sticks(pitch=0.5)
    assert s.run(0.2, until=lambda: s.nav == NavState.POSCTL)
    assert OVERRIDE_TEXT in s.new_texts(n)
    s.sticks()
    s.run(0.5)  # let the filtered stick rate settle (τ 0.1 s), or Hold is overridden at once
    assert [a.result for a in s.set_mode(4, 3)] == [ACCEPTED]
    s.run(1.0)
    assert s.nav == NavState.AUTO_LOITER
    s.sticks(yaw=-0.7)
    assert s.run(0.2, until=lambda: s.nav == NavState.POSCTL)


# --- RC loss -----------------------------------------------------------------------------------


@pytest.mark.parametrize("rc,how", [("sbus", "silent"), ("sbus", "failsafe-flag"), ("crsf", "silent")])
def test_rc_loss_in_offboard_holds_5s_then_returns(opened, rc, how):
    """The transmitter goes off: the receiver goes silent, or (SBUS) keeps sending frames with
    the failsafe flag set; both are RC loss for rc_update."""
    s = opened(rc)
    sp = fly_offboard(s)
    n = len(s.statustexts())
    if how == "silent":
        s.rc.stop()
    else:
        s.rc.set_flags(frame_lost=True, failsafe=True)
    t_stop = s.t
    t_hold = stream_until(s, sp, 1.5, lambda: s.nav == NavState.AUTO_LOITER)
    assert t_hold is not None and 0.2 <= t_hold - t_stop <= 0.8
    texts = s.new_texts(n)
    assert texts[:2] == [LOST_TEXT, HOLD_TEXT]
    assert s.status.failsafe and s.status.rc_signal_lost
    assert s.status.nav_state_user_intention == NavState.OFFBOARD
    t_rtl = stream_until(s, sp, FAIL_ACT_T + 0.5, lambda: s.nav != NavState.AUTO_LOITER)
    assert s.nav == NavState.AUTO_RTL
    assert t_rtl is not None and abs(t_rtl - t_hold - FAIL_ACT_T) <= 0.02
    assert s.heartbeats()[-1].system_status == 5  # MAV_STATE_CRITICAL


# NAV_RCL_ACT → (mode right after the loss, mode COM_FAIL_ACT_T later, armed at the end)
RCL_CASES = {
    1: (NavState.AUTO_LOITER, NavState.AUTO_LOITER, True),
    3: (NavState.AUTO_LOITER, NavState.AUTO_LAND, True),
    5: (NavState.TERMINATION, NavState.TERMINATION, False),  # no delay; lockdown → disarm 5 s later
    6: (NavState.OFFBOARD, NavState.OFFBOARD, False),  # forced disarm at once, in the air
}


@pytest.mark.parametrize("act", sorted(RCL_CASES))
def test_rc_loss_action_per_nav_rcl_act(opened, act):
    first, later, armed = RCL_CASES[act]
    s = opened(NAV_RCL_ACT=act)
    sp = fly_offboard(s)
    s.rc.stop()
    t_stop = s.t
    t = stream_until(s, sp, 1.5, lambda: s.nav != NavState.OFFBOARD or not s.status.armed)
    assert t is not None and 0.2 <= t - t_stop <= 0.8
    assert s.nav == first
    s.stream(sp, FAIL_ACT_T + 0.2)
    assert s.nav == later and s.status.armed == armed
    if act == 5:
        assert (INFO, "Disarmed by lockdown") in s.statustexts()  # COM_KILL_DISARM
    if act == 6:
        assert (INFO, "Disarmed by failsafe") in s.statustexts()


def test_rc_loss_without_hold_delay(opened):
    s = opened(COM_FAIL_ACT_T=0.0)
    sp = fly_offboard(s)
    n = len(s.statustexts())
    s.rc.stop()
    assert stream_until(s, sp, 1.5, lambda: s.nav != NavState.OFFBOARD) is not None
    assert s.nav == NavState.AUTO_RTL
    assert (CRITICAL, "Failsafe activated") in s.new_texts(n) and HOLD_TEXT not in s.new_texts(n)


@pytest.mark.parametrize("mask,expect", [(2, NavState.AUTO_LOITER), (4, NavState.AUTO_RTL)])
def test_rc_loss_in_hold_ignored_with_rcl_except_bit1(opened, mask, expect):
    s = opened(COM_RCL_EXCEPT=mask, COM_FAIL_ACT_T=0.0)
    s.run(0.3)
    assert [a.result for a in s.arm()] == [ACCEPTED]
    assert [a.result for a in s.command(22, NAN, 0, 0, NAN, NAN, NAN, NAN)] == [ACCEPTED]
    assert s.run(8.0, until=lambda: s.nav == NavState.AUTO_LOITER)
    s.rc.stop()
    s.run(1.5)
    assert s.nav == expect


def test_sticks_take_over_from_a_gcs_loss_hold(opened):
    """A failsafe whose takeover is allowed (GCS loss → Hold, after the delay) hands over to
    Position mode when the pilot moves the sticks (framework.cpp user takeover)."""
    s = opened(NAV_DLL_ACT=1, COM_DL_LOSS_T=5)
    s.heartbeat_period_s = 1.0
    s.run(0.3)
    assert [a.result for a in s.arm()] == [ACCEPTED]
    s.sticks(throttle=1.0)
    s.run(5.0)
    s.sticks()
    s.run(1.0)
    s.heartbeat_period_s = None  # the GCS goes silent
    assert s.run(10.0, until=lambda: s.nav == NavState.AUTO_LOITER)
    assert s.status.failsafe
    s.run(0.5)
    s.sticks(roll=0.5)  # during the COM_FAIL_ACT_T delay only a mode switch may take over
    s.run(0.5)
    assert s.nav == NavState.AUTO_LOITER and not s.status.failsafe_and_user_took_over
    s.sticks()
    s.run(FAIL_ACT_T)  # past the delay: the Hold action itself allows a stick takeover
    assert s.nav == NavState.AUTO_LOITER
    n = len(s.statustexts())
    s.sticks(pitch=0.5)
    assert s.run(0.3, until=lambda: s.nav == NavState.POSCTL)
    assert s.status.failsafe_and_user_took_over
    assert OVERRIDE_TEXT not in s.new_texts(n)  # an event in PX4 framework.cpp, not a STATUSTEXT


def test_rc_loss_in_offboard_ignored_with_rcl_except_bit2(opened):
    s = opened(COM_RCL_EXCEPT=4)
    sp = fly_offboard(s)
    n = len(s.statustexts())
    s.rc.stop()
    s.stream(sp, 3.0)
    assert s.nav == NavState.OFFBOARD and not s.status.failsafe and s.status.rc_signal_lost
    texts = s.new_texts(n)
    assert LOST_TEXT in texts and HOLD_TEXT not in texts
    s.rc.start()
    s.stream(sp, 1.0)
    assert any(t.startswith("Manual control regained after ") for _, t in s.new_texts(n))
    assert not s.status.rc_signal_lost


def test_rc_and_stream_lost_together_hold_then_rtl(opened):
    s = opened()
    fly_offboard(s)
    n = len(s.statustexts())
    s.rc.stop()
    t_stop = s.t
    assert s.run(1.0, until=lambda: s.nav != NavState.OFFBOARD)
    t_hold = s.t
    assert s.nav == NavState.AUTO_LOITER and 0.2 <= t_hold - t_stop <= 0.8
    s.run(1.5)  # offboard loss (1.0 s) comes on top: RTL outranks FallbackPosCtrl → still Hold
    assert s.nav == NavState.AUTO_LOITER
    assert s.run(FAIL_ACT_T, until=lambda: s.nav != NavState.AUTO_LOITER)
    assert s.nav == NavState.AUTO_RTL and abs(s.t - t_hold - FAIL_ACT_T) <= 0.02
    assert s.new_texts(n)[:2] == [LOST_TEXT, HOLD_TEXT]


def test_rc_never_present_at_arming_no_rc_loss_failsafe(opened):
    s = opened()
    s.rc.stop()
    s.run(1.0)
    sp = fly_offboard(s)
    assert s.status.rc_signal_lost
    s.stream(sp, 3.0)
    assert s.nav == NavState.OFFBOARD and not s.status.failsafe
    texts = [t for _, t in s.statustexts()]
    assert "Manual control lost" not in texts and not any(t.startswith("Failsafe") for t in texts)
    # once manual control has been seen, a later loss is a failsafe again
    s.rc.start()
    s.stream(sp, 1.0)
    assert not s.status.rc_signal_lost and s.nav == NavState.OFFBOARD
    s.rc.stop()
    assert stream_until(s, sp, 1.5, lambda: s.nav == NavState.AUTO_LOITER) is not None


# --- switches and gestures ---------------------------------------------------------------------


def test_kill_switch_stops_motors_and_disarms_after_com_kill_disarm(opened):
    s = opened(RC_MAP_KILL_SW=5)
    assert [a.result for a in s.arm()] == [ACCEPTED]  # POSCTL, throttle centred
    n = len(s.statustexts())
    s.channel(5, 2000)
    s.run(0.2)
    t_kill = s.t
    a = s.vehicle.bus.latest(actuator_armed)
    assert a.armed and a.kill
    assert (INFO, "Kill engaged") in s.new_texts(n)  # on the ground: INFO
    s.channel(5, 1000)
    s.run(0.2)
    assert (INFO, "Kill disengaged") in s.new_texts(n)
    assert not s.vehicle.bus.latest(actuator_armed).kill and s.status.armed
    s.channel(5, 2000)
    s.run(0.1)
    t_kill = s.t
    assert s.run(6.0, until=lambda: not s.status.armed)
    assert 4.9 <= s.t - t_kill <= 5.2
    assert (INFO, "Disarmed by kill-switch") in s.new_texts(n)


def test_arm_and_disarm_by_switch(opened):
    s = opened(RC_MAP_ARM_SW=6)
    s.channel(6, 2000)  # a switch already on when RC appears does not arm (no change seen)
    s.run(0.5)
    assert not s.status.armed
    s.channel(6, 1000)
    s.run(0.3)
    n = len(s.statustexts())
    s.channel(6, 2000)
    assert s.run(0.5, until=lambda: s.status.armed)
    assert (INFO, "Armed by RC (switch)") in s.new_texts(n)
    assert s.status.latest_arming_reason == 2
    s.channel(6, 1000)
    assert s.run(0.5, until=lambda: not s.status.armed)
    assert (INFO, "Disarmed by RC (switch)") in s.new_texts(n)
    # not in a manual mode: refused
    assert [a.result for a in s.set_mode(4, 3)] == [ACCEPTED]
    s.run(0.2)
    s.channel(6, 2000)
    s.run(0.5)
    assert not s.status.armed
    assert (CRITICAL, "Arming denied: switch to manual mode first") in s.new_texts(n)


def test_arm_and_disarm_by_stick_gesture(opened):
    s = opened()
    n = len(s.statustexts())
    s.sticks(throttle=-1.0, yaw=1.0)
    t0 = s.t
    assert s.run(1.5, until=lambda: s.status.armed)
    assert 0.95 <= s.t - t0 <= 1.35  # COM_RC_ARM_HYST 1000 ms (+ RC frame and loop timing)
    assert (INFO, "Armed by RC") in s.new_texts(n)
    s.sticks(throttle=-1.0)
    s.run(0.3)
    s.sticks(throttle=-1.0, yaw=-1.0)
    t0 = s.t
    assert s.run(1.5, until=lambda: not s.status.armed)
    assert 0.95 <= s.t - t0 <= 1.35
    assert (INFO, "Disarmed by RC") in s.new_texts(n)


def test_flight_mode_switch(opened):
    s = opened(RC_MAP_FLTMODE=7, COM_FLTMODE1=2, COM_FLTMODE4=4, COM_FLTMODE6=8)
    s.channel(7, 2000)  # slot 6 (Stabilized) when RC appears: requested at once
    assert s.run(0.5, until=lambda: s.nav == NavState.STAB)
    assert s.status.nav_state_user_intention == NavState.STAB
    s.channel(7, 1000)  # slot 1: Position
    assert s.run(0.5, until=lambda: s.nav == NavState.POSCTL)
    s.channel(7, 2000)  # slot 6: Stabilized
    assert s.run(0.5, until=lambda: s.nav == NavState.STAB)
    s.channel(7, 1500)  # slot 4: Hold
    assert s.run(0.5, until=lambda: s.nav == NavState.AUTO_LOITER)
    s.channel(7, 1000)  # slot 1: Position
    assert s.run(0.5, until=lambda: s.nav == NavState.POSCTL)


def test_rc_channels_telemetry(opened):
    s = opened()
    s.channel(5, 1700)
    s.run(1.0)
    msgs = s.client.of_type("RC_CHANNELS")
    assert msgs, "no RC_CHANNELS stream"
    m = msgs[-1]
    assert m.chan5_raw == 1700 and m.chan1_raw == 1500 and m.chancount >= 8


def test_flight_mode_slot_without_a_mode_does_nothing(opened):
    """A slot whose COM_FLTMODEn is -1 (unassigned) requests nothing."""
    s = opened(RC_MAP_FLTMODE=7, COM_FLTMODE1=2, COM_FLTMODE6=-1)
    s.channel(7, 1000)
    assert s.run(0.5, until=lambda: s.nav == NavState.POSCTL)
    assert [a.result for a in s.set_mode(4, 3)] == [ACCEPTED]
    s.channel(7, 2000)  # slot 6 unassigned: stays in Hold
    s.run(0.5)
    assert s.nav == NavState.AUTO_LOITER


# --- manual modes flown with sticks -------------------------------------------------------------


def euler_deg(q) -> tuple[float, float]:
    w, x, y, z = q
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    return math.degrees(roll), math.degrees(pitch)


def hover_in_position_mode(s: RcScenario) -> None:
    """Arm in Position mode, full throttle through PX4's takeoff ramp, then centre the sticks."""
    s.run(0.3)
    assert s.nav == NavState.POSCTL
    assert [a.result for a in s.arm()] == [ACCEPTED]
    s.sticks(throttle=1.0)
    s.run(5.0)
    assert s.pos.z < -1.5 and s.pos.vz < -1.5  # climbing at about MPC_Z_VEL_MAX_UP (3 m/s)
    s.sticks()
    s.run(2.0)


def test_position_mode_holds_with_centred_sticks_and_moves_with_stick(opened):
    s = opened()
    hover_in_position_mode(s)
    x0, y0, z0 = s.pos.x, s.pos.y, s.pos.z
    s.run(3.0)
    assert math.dist((s.pos.x, s.pos.y, s.pos.z), (x0, y0, z0)) < 0.1
    s.sticks(pitch=0.5)  # forward (heading north): expo'd 0.22 · MPC_VEL_MANUAL 10 m/s
    s.run(3.0)
    assert 1.5 < s.pos.vx < 2.3 and abs(s.pos.vy) < 0.1 and s.pos.x - x0 > 3.0
    assert abs(s.pos.z - z0) < 0.3
    x_release = s.pos.x
    s.sticks()
    s.run(4.0)  # brakes at MPC_ACC_HOR and locks where the velocity setpoint reached zero
    x1 = s.pos.x
    assert 0.5 < x1 - x_release < 1.5
    s.run(2.0)
    assert abs(s.pos.vx) < 0.1 and abs(s.pos.x - x1) < 0.1


def test_altitude_mode_holds_altitude_and_tilts_with_stick(opened):
    s = opened()
    hover_in_position_mode(s)
    assert [a.result for a in s.set_mode(2)] == [ACCEPTED]
    s.run(0.5)
    assert s.nav == NavState.ALTCTL
    z0 = s.pos.z
    s.run(3.0)
    assert abs(s.pos.z - z0) < 0.1
    s.sticks(roll=0.5)  # tilt 0.49 · MPC_MAN_TILT_MAX 35° to the right
    s.run(1.5)
    roll, _ = euler_deg(s.vehicle.bus.latest(vehicle_attitude).q)
    assert 14.0 < roll < 20.0 and s.pos.vy > 1.0 and abs(s.pos.z - z0) < 0.3


def test_stabilized_mode_levels_and_tilts_with_stick(opened):
    s = opened()
    hover_in_position_mode(s)
    assert [a.result for a in s.set_mode(7)] == [ACCEPTED]
    s.run(1.0)
    assert s.nav == NavState.STAB
    roll, pitch = euler_deg(s.vehicle.bus.latest(vehicle_attitude).q)
    assert abs(roll) < 1.0 and abs(pitch) < 1.0
    s.sticks(pitch=-0.5)  # stick back: nose up 0.49 · 35°
    s.run(1.0)
    roll, pitch = euler_deg(s.vehicle.bus.latest(vehicle_attitude).q)
    assert 15.0 < pitch < 19.0 and abs(roll) < 1.0
    s.sticks()
    s.run(1.0)
    roll, pitch = euler_deg(s.vehicle.bus.latest(vehicle_attitude).q)
    assert abs(roll) < 1.0 and abs(pitch) < 1.0  # levels again


def test_acro_mode_stick_commands_body_rates(opened):
    s = opened()
    hover_in_position_mode(s)
    assert [a.result for a in s.set_mode(5)] == [ACCEPTED]
    s.run(0.3)
    assert s.nav == NavState.ACRO
    s.sticks(roll=0.3)  # 0.286 after RC1_DZ: superexpo(0.286, 0.69, 0.7) · 720 °/s ≈ 28 °/s
    s.run(0.3)
    p, q, r = s.vehicle.bus.latest(vehicle_angular_velocity).xyz
    assert 24.0 < math.degrees(p) < 33.0 and abs(math.degrees(q)) < 2.0 and abs(math.degrees(r)) < 2.0
    s.sticks()
    s.run(0.3)
    p, q, r = s.vehicle.bus.latest(vehicle_angular_velocity).xyz
    assert abs(math.degrees(p)) < 2.0  # rates stop; the attitude stays where it got to
    roll, _ = euler_deg(s.vehicle.bus.latest(vehicle_attitude).q)
    assert roll > 5.0


# --- MAVLink joystick ------------------------------------------------------------------------


def test_mavlink_joystick_flies_position_mode_and_its_loss_is_rc_loss(opened):
    s = opened(rc=None)
    joy = {"x": 0, "y": 0, "z": 500, "r": 0}

    def manual_control():
        return s.client.mav.manual_control_encode(1, joy["x"], joy["y"], joy["z"], joy["r"], 0)

    s.stream(manual_control, 0.5, rate_hz=10)
    assert s.nav == NavState.POSCTL and not s.status.rc_signal_lost  # MAVLink input → POSCTL
    assert [a.result for a in s.arm()] == [ACCEPTED]
    joy["z"] = 1000
    s.stream(manual_control, 5.0, rate_hz=10)
    assert s.pos.z < -1.5
    joy["z"] = 500
    s.stream(manual_control, 2.0, rate_hz=10)
    z0, x0 = s.pos.z, s.pos.x
    joy["x"] = 500
    s.stream(manual_control, 3.0, rate_hz=10)
    assert s.pos.vx > 1.5 and s.pos.x - x0 > 3.0 and abs(s.pos.z - z0) < 0.3
    joy["x"] = 0
    s.stream(manual_control, 2.0, rate_hz=10)
    n = len(s.statustexts())
    t_last = s.t - 0.1  # the last MANUAL_CONTROL went out one period ago
    assert s.run(1.5, until=lambda: s.status.rc_signal_lost)
    # COM_RC_LOSS_T 0.5 s after the last sample, + up to 200 ms manual_control rescheduling
    # + the commander's 10 Hz checks
    assert 0.5 <= s.t - t_last <= 0.8
    assert s.run(0.1, until=lambda: s.nav == NavState.AUTO_LOITER)
    assert s.new_texts(n)[:2] == [LOST_TEXT, HOLD_TEXT]
    assert s.run(FAIL_ACT_T + 0.2, until=lambda: s.nav == NavState.AUTO_RTL)
