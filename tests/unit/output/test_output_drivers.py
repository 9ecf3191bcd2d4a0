"""Driver details: DroneCAN framing/rates, PCA9685 registers, sysfs write order, pigpio."""

from __future__ import annotations

import random

import can
import dronecan
import pytest
from dronecan.transport import Transfer

from drivers.can.codec import (
    ARRAY_COMMAND_DTID,
    NODE_STATUS_DTID,
    RAW_COMMAND_DTID,
    TransferDecoder,
    message_can_id,
    raw_command_frames,
)
from drivers.can.dronecan_output import DroneCanOutput
from drivers.output import open_output
from drivers.pwm.pca9685 import PRE_SCALE, prescale_for
from drivers.pwm.pigpio_core import PigpioPwm
from fcu.bus import Bus
from fcu.msg.actuators import ActuatorMotors, ActuatorServos
from fcu.msg.outputs import ActuatorArmed
from fcu.msg.topics import actuator_armed, actuator_motors, actuator_servos
from fcu.output import OutputCommand, OutputModule
from fcu.output.params import PARAMS
from fcu.params.store import Parameters
from tests.contract.fakes import FakePi, FakeSMBus, KernelRuleWriter, make_sysfs_pwm

NAN = float("nan")


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 8, 12, 20])
def test_raw_command_fast_path_is_bit_exact_with_dronecan(n):
    rng = random.Random(n)
    for _ in range(30):
        cmds = [rng.randint(-8192, 8191) for _ in range(n)]
        tid = rng.randrange(32)
        ref = Transfer(payload=dronecan.uavcan.equipment.esc.RawCommand(cmd=cmds), transfer_id=tid,
                       source_node_id=1, transfer_priority=0).to_frames()
        assert raw_command_frames(cmds, tid) == [bytes(f.bytes) for f in ref]


def test_golden_frame_and_can_id():
    assert raw_command_frames([0, 2000, 4000, 8191], 3) == [bytes.fromhex("0003407a03ffdfc3")]
    assert message_can_id(0, RAW_COMMAND_DTID, 1) == 0x00040601
    assert message_can_id(20, RAW_COMMAND_DTID, 10) == 0x1404060A


class _Obs:
    def __init__(self, channel):
        self.bus = can.Bus(channel, interface="virtual")
        self.dec = TransferDecoder()

    def drain(self):
        out = []
        while (m := self.bus.recv(0.0)) is not None:
            r = self.dec.feed(m.arbitration_id, bytes(m.data))
            if r is not None:
                out.append((m.arbitration_id >> 24, r))
        return out


@pytest.fixture
def can_rig(request):
    ch = f"unit-{request.node.name}"
    obs = _Obs(ch)
    p = Parameters(PARAMS)
    for i in range(1, 5):
        p.set(f"UAVCAN_EC_FUNC{i}", 100 + i)
    p.set("UAVCAN_SV_FUNC1", 201)
    p.set("UAVCAN_SV_FUNC2", 202)
    p.set("UAVCAN_NODE_ID", 7)
    yield ch, obs, p
    obs.bus.shutdown()


def test_dronecan_stream_rates_and_contents(can_rig):
    ch, obs, p = can_rig
    drv = open_output(f"dronecan+virtual://{ch}?arm=1&rate=200", params=p)
    assert drv.node_id == 7
    bus = Bus()
    mod = OutputModule(bus, p, [drv])
    t = 0
    drv.use_clock(lambda: t * 1e-6)  # stalls measured on this test's time, not the machine's
    for k in range(1000):  # 1 kHz for 1 s of emulator time
        t = k * 1000
        bus.publish(actuator_motors, ActuatorMotors(t, control=(0.5,) * 4 + (NAN,) * 8))
        bus.publish(actuator_servos, ActuatorServos(t, control=(0.5, -1.0) + (NAN,) * 13))
        bus.publish(actuator_armed, ActuatorArmed(t, armed=True))
        mod.update(t)
    drv.close()
    msgs = obs.drain()
    raws = [(pr, r) for pr, r in msgs if r[1] == RAW_COMMAND_DTID]
    arrays = [(pr, r) for pr, r in msgs if r[1] == ARRAY_COMMAND_DTID]
    status = [(pr, r) for pr, r in msgs if r[1] == NODE_STATUS_DTID]
    assert 199 <= len(raws) <= 202  # rate cap 200 Hz (plus the final disarmed one on close)
    assert 50 <= len(arrays) <= 52  # 50 Hz
    assert len(status) == 1  # 1 Hz: t = 0 only within [0, 1 s)
    assert all(pr == 0 for pr, _ in raws) and all(pr == 5 for pr, _ in arrays)
    assert all(r[0] == 7 for _, r in msgs)
    assert list(raws[-2][1][2].cmd) == [4096] * 4
    assert list(raws[-1][1][2].cmd) == [0] * 4  # close() disarms
    cmds = arrays[-2][1][2].commands
    assert [c.actuator_id for c in cmds] == [0, 1]
    assert [c.command_type for c in cmds] == [0, 0]
    assert [round(c.command_value, 3) for c in cmds] == [0.5, -1.0]  # (750, 0)/500 − 1
    ns = status[0][1][2]
    assert ns.health == 0 and ns.mode == 0


def test_dronecan_zeros_while_disarmed_and_generic_encoder(can_rig):
    ch, obs, p = can_rig
    drv = open_output(f"dronecan+virtual://{ch}?arm=1&fast=0", params=p)
    bus = Bus()
    mod = OutputModule(bus, p, [drv])
    for k in range(10):
        bus.publish(actuator_motors, ActuatorMotors(k, control=(0.9,) * 4 + (NAN,) * 8))
        mod.update(k * 2500)
    raws = [r for _, r in obs.drain() if r[1] == RAW_COMMAND_DTID]
    drv.close()
    assert len(raws) == 10 and all(list(r[2].cmd) == [0, 0, 0, 0] for r in raws)


def test_dronecan_ignores_own_echo_and_garbage(can_rig):
    ch, obs, p = can_rig
    drv = open_output(f"dronecan+virtual://{ch}?arm=1", params=p)
    obs.bus.send(can.Message(arbitration_id=message_can_id(16, 1034, 7), data=b"\x00\xc0"))  # "own" id
    obs.bus.send(can.Message(arbitration_id=0x123, data=b"\x01", is_extended_id=False))
    obs.bus.send(can.Message(arbitration_id=message_can_id(16, 1034, 30), data=b"\x01\x02\x80"))  # no EOT
    assert drv.poll(0) == 0
    assert drv.esc_status(0) is None
    drv.close()


def test_dronecan_esc_status_online_rule(can_rig):
    ch, obs, p = can_rig
    drv = open_output(f"dronecan+virtual://{ch}?arm=1", params=p)
    drv.configure("UAVCAN_EC", drv.configs["UAVCAN_EC"])
    st = dronecan.uavcan.equipment.esc.Status(error_count=3, voltage=12.0, current=-1.5, temperature=310.0,
                                              rpm=-1234, power_rating_pct=40, esc_index=2)
    for f in Transfer(payload=st, source_node_id=22, transfer_id=1, transfer_priority=16).to_frames():
        obs.bus.send(can.Message(arbitration_id=f.message_id, data=bytes(f.bytes)))
    assert drv.poll(5_000_000) == 1
    s = drv.esc_status(5_000_000 + 1_199_999)
    assert s.esc_online_flags == 0b100 and s.esc_count == 0
    r = s.esc[2]
    assert (r.esc_rpm, r.esc_errorcount, r.esc_address, r.esc_power) == (-1234, 3, 22, 40)
    assert r.esc_current == -1.5 and r.esc_temperature == pytest.approx(36.85, abs=0.2)
    assert drv.esc_status(5_000_000 + 1_200_000).esc_online_flags == 0
    drv.close()


def test_dronecan_send_error_is_counted_not_raised(can_rig):
    ch, obs, p = can_rig
    bus = can.Bus(ch, interface="virtual")
    drv = DroneCanOutput(bus, allow_arm=True, watchdog_s=0.05)
    drv.start()
    cfg = drv.configs["UAVCAN_EC"]
    from dataclasses import replace

    drv.configure("UAVCAN_EC", replace(cfg, functions=(101,) + cfg.functions[1:]))
    bus.shutdown()
    drv.write(OutputCommand(0, {"UAVCAN_EC": (100.0,) * 8}, False, True))
    assert drv.stats.errors == 1 and drv.stats.last_error
    drv.close()


def test_pca9685_registers():
    assert prescale_for(400) == 14
    with pytest.raises(ValueError):
        prescale_for(2000)
    fake = FakeSMBus()
    d = open_output("pca9685+i2c://1/0x41?channels=0,1,2,3,15&arm=1", smbus=fake)
    assert fake.regs[0x41][PRE_SCALE] == 14 and d.rate_hz == pytest.approx(406.9, abs=0.05)
    first = fake.log[:2]
    assert first[0] == ("byte", 0x41, 0x00, 0x30) and first[1] == ("byte", 0x41, PRE_SCALE, 14)
    assert [d.counts_for(us) for us in (1000, 1500, 2000, 1100)] == [1667, 2500, 3333, 1833]
    p = Parameters(PARAMS)
    for i in range(1, 6):
        p.set(f"PWM_MAIN_FUNC{i}", 100 + i)
    d.configure("PWM_MAIN", OutputModule(Bus(), p, [d]).mixers["PWM_MAIN"].config)
    d.write(OutputCommand(0, {"PWM_MAIN": (1000.0, 1500.0, 2000.0, 1100.0, 1500.0, 0, 0, 0)}, False, True))
    regs = fake.regs[0x41]
    counts = [regs[0x08 + 4 * c] | regs[0x09 + 4 * c] << 8 for c in (0, 1, 2, 3, 15)]
    assert counts == [1667, 2500, 3333, 1833, 2500]
    d.close()
    assert regs[0x09 + 4 * 15] & 0x0F == (1667 >> 8)  # disarmed 1000 µs
    assert not fake.closed  # injected bus is not ours to close


def test_sysfs_write_order_and_rate_change(tmp_path):
    chip = make_sysfs_pwm(tmp_path, precreate=2)
    (chip / "pwm0" / "period").write_text("4000000")  # left at 250 Hz by someone else
    (chip / "pwm0" / "duty_cycle").write_text("3000000")
    w = KernelRuleWriter()
    d = open_output(f"pwm+sysfs://pwmchip0?channels=0,1&root={tmp_path}&arm=1", writer=w)
    names = [(p.split("/")[-2], p.split("/")[-1], t) for p, t in w.log]
    assert names[:2] == [("pwm0", "duty_cycle", "0"), ("pwm0", "period", "2500000")]
    assert names.index(("pwm1", "period", "2500000")) < names.index(("pwm1", "duty_cycle", "0"))
    assert names[-2:] == [("pwm0", "enable", "1"), ("pwm1", "enable", "1")]
    assert w.violations == 0
    assert (chip / "pwm1" / "duty_cycle").read_text() == "0"  # no function yet: no pulse
    d.close()


def test_pigpio_range_and_duty():
    pi = FakePi()
    d = PigpioPwm(pi, (18, 19), rate_hz=490, allow_arm=True)
    d.start()
    assert pi.freq[18] == 500 and pi.range[18] == 2000  # 490 Hz is not on pigpio's table
    p = Parameters(PARAMS)
    p.set("PWM_MAIN_FUNC1", 101)
    OutputModule(Bus(), p, [d])
    d.write(OutputCommand(0, {"PWM_MAIN": (1234.4,) + (NAN,) * 7}, False, True))
    assert pi.duty[18] == 1234 and pi.duty[19] == 0
    d.close()
    assert pi.duty[18] == 1000 and not pi.stopped


def test_dronecan_motor_test_while_disarmed(can_rig):
    from fcu.msg.outputs import ActuatorTest
    from fcu.msg.topics import actuator_test

    ch, obs, p = can_rig
    drv = open_output(f"dronecan+virtual://{ch}?arm=1", params=p)
    bus = Bus()
    mod = OutputModule(bus, p, [drv])
    t = 0
    drv.use_clock(lambda: t * 1e-6)  # stalls measured on this test's time, not the machine's
    for k in range(40):
        t = k * 2500
        if k % 10 == 0:  # QGC's motor slider repeats the command
            bus.publish(actuator_test, ActuatorTest(t, 1, 103, 0.25, 1000))
        bus.publish(actuator_armed, ActuatorArmed(t, armed=False))
        mod.update(t)
    raws = [list(r[2].cmd) for _, r in obs.drain() if r[1] == RAW_COMMAND_DTID]
    drv.close()
    assert raws[0] == [0, 0, 0, 0]  # INIT: 50 ms of zeros first
    assert raws[-1] == [0, 0, 2049, 0]


def test_direct_actuator_servo_reaches_dronecan(can_rig):
    """direct_actuator offboard: actuator_servos from outside go straight to the servo outputs."""
    ch, obs, p = can_rig
    drv = open_output(f"dronecan+virtual://{ch}?arm=1", params=p)
    bus = Bus()
    mod = OutputModule(bus, p, [drv])
    t = 0
    drv.use_clock(lambda: t * 1e-6)  # stalls measured on this test's time, not the machine's
    for k in range(100):
        t = k * 2500
        bus.publish(actuator_servos, ActuatorServos(t, control=(-0.5, 0.25) + (NAN,) * 13))
        bus.publish(actuator_armed, ActuatorArmed(t, armed=True))
        mod.update(t)
    arrays = [r[2] for _, r in obs.drain() if r[1] == ARRAY_COMMAND_DTID]
    drv.close()
    assert [round(c.command_value, 3) for c in arrays[-1].commands] == [-0.5, 0.25]


def test_dronecan_rate_cap_tolerates_real_time_jitter():
    """A 400 Hz loop whose tick times jitter (real-time clock) keeps all 400 RawCommands/s under
    the 400 Hz cap; a 1 kHz loop is still capped at exactly 400."""
    import random

    import can

    from drivers.can.codec import RAW_COMMAND_DTID as RAW

    p = Parameters(PARAMS)
    for i in range(1, 5):
        p.set(f"UAVCAN_EC_FUNC{i}", 100 + i)
    rng = random.Random(3)
    for times in ([k * 2500 + rng.randrange(0, 300) for k in range(400)], [k * 1000 for k in range(1000)]):
        obs = can.Bus("jitter", interface="virtual")
        drv = open_output("dronecan+virtual://jitter?arm=1&watchdog_ms=50", params=p)
        drv.poll = lambda now_us: None
        bus = Bus()
        mod = OutputModule(bus, p, [drv])
        for t in times:
            bus.publish(actuator_motors, ActuatorMotors(t, control=(0.5,) * 4 + (NAN,) * 8))
            mod.update(t)
        n = 0
        while (m := obs.recv(0.0)) is not None:
            n += ((m.arbitration_id >> 8) & 0xFFFF) == RAW
        drv.close()
        obs.shutdown()
        assert n == 400, n
