"""Output telemetry and bench commands: ESC_INFO/ESC_STATUS wire definitions (CRC_EXTRA as
mavgen computes it), SERVO_OUTPUT_RAW / ACTUATOR_OUTPUT_STATUS from actuator_outputs,
ACTUATOR_TEST / DO_MOTOR_TEST decisions, DO_SET_ACTUATOR, the ESC CSV log."""

from __future__ import annotations

import csv
import io
import math

import pytest
from pymavlink.generator import mavcrc, mavparse

from drivers.output import open_output
from fcu.bus import Bus
from fcu.commander.actuator_test import actuator_test_command, motor_test_command
from fcu.mavlink.dialect import ESC_MESSAGES_XML, generate_dialect
from fcu.mavlink.streams import PROFILE_RATES_HZ, SPECS, STREAMS, StreamEncoder
from fcu.mavlink.wire import ESC_INFO, ESC_STATUS
from fcu.msg.actuators import ActuatorMotors
from fcu.msg.commands import VehicleCommand
from fcu.msg.outputs import (
    ACTUATOR_TEST_DO_CONTROL,
    ACTUATOR_TEST_RELEASE_CONTROL,
    ActuatorArmed,
    ActuatorOutputs,
    EscReport,
    EscStatus,
)
from fcu.msg.topics import actuator_armed, actuator_motors, actuator_outputs, esc_status, vehicle_command
from fcu.output import OutputModule
from fcu.output.esc_log import EscLogModule
from fcu.output.params import PARAMS
from fcu.params.store import Parameters

NAN = float("nan")
ACCEPTED, DENIED, UNSUPPORTED = 0, 2, 3
PUBLISHED_CRC_EXTRA = {"ESC_INFO": 251, "ESC_STATUS": 10}
"""MAVLink's published CRC_EXTRA values (mavlink/mavlink generated C headers)."""


@pytest.fixture(scope="module")
def dialect(tmp_path_factory):
    return generate_dialect(tmp_path_factory.mktemp("dialect"))


def _mavgen_crc_extra(msg: mavparse.MAVType) -> int:
    """mavgen's CRC_EXTRA: x25 over "NAME ", then "type name " (+ array length byte) per
    field in wire order (extensions excluded), folded to 8 bits."""
    crc = mavcrc.x25crc((msg.name + " ").encode())
    for f in msg.ordered_fields[: msg.base_fields()] if hasattr(msg, "base_fields") else msg.ordered_fields:
        crc.accumulate_str(f.type + " ")
        crc.accumulate_str(f.name + " ")
        if f.array_length:
            crc.accumulate([f.array_length])
    return (crc.crc & 0xFF) ^ (crc.crc >> 8)


def test_esc_messages_crc_extra_recomputed_from_xml():
    xml = mavparse.MAVXML(str(ESC_MESSAGES_XML), mavparse.PROTOCOL_2_0)
    by_name = {m.name: m for m in xml.message}
    for spec in (ESC_INFO, ESC_STATUS):
        m = by_name[spec.name]
        assert m.id == spec.msg_id
        assert m.crc_extra == spec.crc_extra == PUBLISHED_CRC_EXTRA[spec.name]
        assert _mavgen_crc_extra(m) == spec.crc_extra
        assert m.wire_length == spec.max_len == {"ESC_INFO": 46, "ESC_STATUS": 57}[spec.name]


def test_esc_messages_wire_order_matches_generated_dialect(dialect):
    for spec, cls in ((ESC_INFO, dialect.MAVLink_esc_info_message),
                      (ESC_STATUS, dialect.MAVLink_esc_status_message)):
        assert cls.unpacker.format == spec.payload_struct.format
        assert (cls.id, cls.crc_extra) == (spec.msg_id, spec.crc_extra)


def _encoder() -> tuple[Bus, StreamEncoder]:
    bus = Bus()
    return bus, StreamEncoder(bus, Parameters(PARAMS))


def _decode(dialect, name: str, payload: bytes):
    mav = dialect.MAVLink(None, srcSystem=1, srcComponent=1)
    return mav.parse_char(SPECS[name].frame(mav, payload))


def test_esc_info_and_status_values(dialect):
    bus, enc = _encoder()
    assert enc.encode("ESC_INFO", 0) is None and enc.encode("ESC_STATUS", 0) is None
    reps = (EscReport(90, 3, 5400, 16.1, 3.5, 41.25, failures=1 << 6),
            EscReport(91, 0, -1200, 16.0, -0.5, NAN), EscReport(), EscReport(92, 7, 9000, NAN, NAN, 20.0))
    bus.publish(esc_status, EscStatus(100, counter=7, esc_count=4, esc_online_flags=0b1011, esc=reps))
    info = _decode(dialect, "ESC_INFO", enc.encode("ESC_INFO", 100))
    assert (info.index, info.time_usec, info.counter, info.count, info.connection_type, info.info) == \
        (0, 100, 7, 4, 4, 0b1011)
    assert list(info.failure_flags) == [64, 0, 0, 0]
    assert list(info.error_count) == [3, 0, 0, 7]
    assert list(info.temperature) == [4125, 32767, 32767, 2000]
    st = _decode(dialect, "ESC_STATUS", enc.encode("ESC_STATUS", 100))
    assert (st.index, st.time_usec, list(st.rpm)) == (0, 100, [5400, -1200, 0, 9000])
    assert st.voltage[0] == pytest.approx(16.1) and st.current[1] == pytest.approx(-0.5)
    assert math.isnan(st.voltage[3])


def test_esc_stream_rates_are_px4s():
    assert PROFILE_RATES_HZ["normal"]["ESC_INFO"] == PROFILE_RATES_HZ["normal"]["ESC_STATUS"] == 1.0
    assert PROFILE_RATES_HZ["onboard"]["ESC_INFO"] == PROFILE_RATES_HZ["onboard"]["ESC_STATUS"] == 10.0
    assert STREAMS["ESC_STATUS"].on_update is esc_status


def test_servo_output_raw_shows_the_primary_output_group():
    import pymavlink.dialects.v20.common as m2

    bus, enc = _encoder()
    bus.publish(actuator_motors, ActuatorMotors(5, control=(0.5, NAN) + (NAN,) * 10))
    mav = m2.MAVLink(None)
    s = mav.parse_char(SPECS["SERVO_OUTPUT_RAW"].frame(mav, enc.encode("SERVO_OUTPUT_RAW", 5)))
    assert (s.servo1_raw, s.servo2_raw) == (1500, 900)  # no output driver: SITL pwm_out_sim
    assert enc.encode("ACTUATOR_OUTPUT_STATUS", 5) is None
    esc = (4096.0, 1.0, 0.0, 8191.0) + (0.0,) * 12
    bus.publish(actuator_outputs, ActuatorOutputs(7, 4, esc, "UAVCAN_EC"))
    s = mav.parse_char(SPECS["SERVO_OUTPUT_RAW"].frame(mav, enc.encode("SERVO_OUTPUT_RAW", 8)))
    assert (s.time_usec, s.port) == (7, 0)
    assert (s.servo1_raw, s.servo2_raw, s.servo4_raw, s.servo5_raw) == (4096, 1, 8191, 0)
    bus.publish(actuator_outputs, ActuatorOutputs(9, 2, (1100.0, 1900.0) + (0.0,) * 14, "PWM_MAIN"))
    bus.publish(actuator_outputs, ActuatorOutputs(9, 4, (0.0,) * 16, "UAVCAN_EC"))
    s = mav.parse_char(SPECS["SERVO_OUTPUT_RAW"].frame(mav, enc.encode("SERVO_OUTPUT_RAW", 10)))
    assert (s.servo1_raw, s.servo2_raw, s.servo3_raw) == (1100, 1900, 0)  # PWM_MAIN preferred
    a = mav.parse_char(SPECS["ACTUATOR_OUTPUT_STATUS"].frame(mav, enc.encode("ACTUATOR_OUTPUT_STATUS", 10)))
    assert a.active == 2 and list(a.actuator[:3]) == [1100.0, 1900.0, 0.0]


def cmd(command: int, *params: float) -> VehicleCommand:
    p = list(params) + [NAN] * (7 - len(params))
    return VehicleCommand(0, command, *p)


@pytest.mark.parametrize("p5,function", [(1, 101), (4, 104), (12, 112), (33, 201), (40, 208), (1101, 101),
                                         (1201, 201), (1403, 403)])
def test_actuator_test_function_mapping(p5, function):
    r, msg = actuator_test_command(cmd(310, 0.25, 1.5, NAN, NAN, p5), 10, False, 1)
    assert r == ACCEPTED and msg is not None
    assert (msg.function, msg.value, msg.action, msg.timeout_ms, msg.timestamp_us) == \
        (function, 0.25, ACTUATOR_TEST_DO_CONTROL, 1500, 10)


@pytest.mark.parametrize("p5", [0, 13, 32, 41, 999, NAN])
def test_actuator_test_unknown_function_unsupported(p5):
    assert actuator_test_command(cmd(310, 0.5, 1.0, NAN, NAN, p5), 0, False, 1) == (UNSUPPORTED, None)


def test_actuator_test_rules():
    assert actuator_test_command(cmd(310, 0.5, 1.0, 0, 0, 1), 0, True, 1) == (DENIED, None)
    assert actuator_test_command(cmd(310, 0.5, 1.0, 0, 0, 1), 0, False, 0) == (DENIED, None)
    _, stop = actuator_test_command(cmd(310, 0.5, 0.0, 0, 0, 1), 0, False, 1)
    assert stop.action == ACTUATOR_TEST_RELEASE_CONTROL and stop.timeout_ms == 3000
    _, long = actuator_test_command(cmd(310, 0.5, 10.0, 0, 0, 1), 0, False, 1)
    assert long.action == ACTUATOR_TEST_DO_CONTROL and long.timeout_ms == 3000
    _, nan_value = actuator_test_command(cmd(310, NAN, 1.0, 0, 0, 2), 0, False, 1)
    assert math.isnan(nan_value.value) and nan_value.function == 102
    _, nan_timeout = actuator_test_command(cmd(310, 0.5, NAN, 0, 0, 2), 0, False, 1)
    assert nan_timeout.action == ACTUATOR_TEST_RELEASE_CONTROL


def test_motor_test_rules():
    r, m = motor_test_command(cmd(209, 2, 0, 30, 1.5, 0), 5, False, 1)
    assert r == ACCEPTED and (m.function, m.value, m.timeout_ms) == (102, pytest.approx(0.3), 1500)
    assert motor_test_command(cmd(209, 1, 1, 30, 1, 0), 0, False, 1) == (UNSUPPORTED, None)  # not percent
    assert motor_test_command(cmd(209, 1, 0, 30, 1, 4), 0, False, 1) == (UNSUPPORTED, None)  # 4 motors
    assert motor_test_command(cmd(209, 1, 0, 30, 1, 0), 0, True, 1) == (DENIED, None)
    assert motor_test_command(cmd(209, 1, 0, 30, 1, 0), 0, False, 0) == (DENIED, None)
    _, stop = motor_test_command(cmd(209, 1, 0, 0, 0, 0), 0, False, 1)
    assert math.isnan(stop.value) and stop.timeout_ms == 3000
    _, full = motor_test_command(cmd(209, 3, 0, 250, 9, 1), 0, False, 1)
    assert full.value == 1.0 and full.timeout_ms == 3000 and full.function == 103


def test_do_set_actuator_drives_offboard_actuator_set_functions():
    p = Parameters(PARAMS)
    p.set("PWM_MAIN_FUNC1", 301)
    p.set("PWM_MAIN_FUNC2", 302)
    bus = Bus()
    out = open_output("virtual://v?watchdog=0")
    mod = OutputModule(bus, p, [out])
    mod.update(0)
    assert out.last_values["PWM_MAIN"][:2] == (1000.0, 1000.0)
    bus.publish(actuator_armed, ActuatorArmed(1, armed=True))
    bus.publish(vehicle_command, cmd(187, 0.5, -1.0, NAN, NAN, NAN, NAN, 0))
    for t in range(1, 300):
        mod.update(t * 2500)
    assert out.last_values["PWM_MAIN"][:2] == (1750.0, 1000.0)
    bus.publish(vehicle_command, cmd(187, -0.5, 1.0, NAN, NAN, NAN, NAN, 1))  # index 1: not ours
    mod.update(800_000)
    assert out.last_values["PWM_MAIN"][:2] == (1750.0, 1000.0)
    bus.publish(vehicle_command, cmd(187, NAN, 1.0, NAN, NAN, NAN, NAN, 0))
    mod.update(802_500)
    assert out.last_values["PWM_MAIN"][:2] == (1000.0, 2000.0)  # NaN → disarmed value
    bus.publish(actuator_armed, ActuatorArmed(900_000, armed=False))
    mod.update(900_000)
    assert out.last_values["PWM_MAIN"][:2] == (1000.0, 1000.0)
    mod.close()


def test_arming_with_a_refusing_real_output_warns(tmp_path):
    from fcu.msg.topics import mavlink_log

    chip = tmp_path / "pwmchip0"
    chip.mkdir()
    (chip / "npwm").write_text("2\n")
    (chip / "export").write_text("")
    for ch in (0, 1):
        d = chip / f"pwm{ch}"
        d.mkdir()
        for f in ("period", "duty_cycle", "enable"):
            (d / f).write_text("0\n")
    p = Parameters(PARAMS)
    p.set("PWM_MAIN_FUNC1", 101)
    bus = Bus()
    drv = open_output(f"pwm+sysfs://pwmchip0?channels=0,1&root={tmp_path}&watchdog_ms=50", p)
    mod = OutputModule(bus, p, [drv])
    logs = bus.subscribe(mavlink_log)
    mod.update(0)
    bus.publish(actuator_armed, ActuatorArmed(1, armed=True))
    bus.publish(actuator_motors, ActuatorMotors(1, control=(0.5,) + (NAN,) * 11))
    for t in range(1, 800):  # past the PWM arming ramp
        mod.update(t * 2500)
    texts = [m.text for m in iter(logs.update, None)]
    assert texts == [f"Output {drv.name} not enabled for arming (add arm=1)"]
    assert mod.mixers["PWM_MAIN"].values[0] == 1500.0
    assert drv.last_values["PWM_MAIN"][0] == 1000.0 and drv.stats.arm_refused >= 1
    mod.close()


def test_esc_log_rows():
    bus = Bus()
    buf = io.StringIO()
    log = EscLogModule(bus, buf, num_motors=2, motor_speeds=lambda: (0.25, 0.5))
    log.update(0)
    bus.publish(actuator_motors, ActuatorMotors(1, control=(0.5, NAN) + (NAN,) * 10))
    bus.publish(esc_status, EscStatus(1, esc_count=2, esc_online_flags=0b01,
                                      esc=(EscReport(1, esc_rpm=3000), EscReport())))
    log.update(100_000)
    log.close()
    rows = list(csv.reader(io.StringIO(buf.getvalue())))
    assert rows[0] == ["time_s", "cmd_1", "cmd_2", "sim_1", "sim_2", "rpm_1", "rpm_2", "online_1", "online_2"]
    assert rows[1] == ["0.000", "", "", "0.2500", "0.5000", "", "", "", ""]
    assert rows[2] == ["0.100", "0.5000", "nan", "0.2500", "0.5000", "3000", "0", "1", "0"]


def test_esc_log_to_file(tmp_path):
    bus = Bus()
    path = tmp_path / "esc.csv"
    log = EscLogModule(bus, path)
    log.update(0)
    log.close()
    log.close()
    assert path.read_text().splitlines()[0].startswith("time_s,cmd_1,cmd_2,cmd_3,cmd_4,sim_1")
