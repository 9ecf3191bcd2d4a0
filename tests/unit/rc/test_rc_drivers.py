"""Receiver drivers: registry errors, virtual twins, loss reporting, failing ports."""

from __future__ import annotations

import math
import os

import pytest

from drivers.rc import registry
from drivers.rc.base import RcInputModule
from drivers.rc.registry import open_rc_input
from drivers.rc.serial_rx import CrsfSerialInput, RcPortError, SbusSerialInput
from drivers.rc.virtual import VirtualCrsfInput, VirtualSbusInput
from drivers.url import BadDriverOption, MissingDependency, UnknownScheme
from fcu.bus import Bus
from fcu.msg.rc import RC_INPUT_SOURCE_PX4FMU_CRSF, RC_INPUT_SOURCE_PX4FMU_SBUS
from fcu.msg.topics import input_rc


def test_unknown_scheme() -> None:
    with pytest.raises(UnknownScheme):
        open_rc_input("ppm:///dev/gpio")


def test_missing_dependency(monkeypatch) -> None:
    monkeypatch.setitem(registry.RC_DRIVERS, "fake", "drivers.rc._does_not_exist:Nope")
    with pytest.raises(MissingDependency):
        open_rc_input("fake://x")


@pytest.mark.parametrize("url", ["virtual+sbus://?speed=3", "virtual+crsf://?period_ms=0",
                                 "virtual+sbus://?channels=1500,abc", "crsf:///dev/null?baud=x",
                                 "sbus:///dev/null?inverted=maybe", "sbus://"])
def test_bad_options(url: str) -> None:
    with pytest.raises(BadDriverOption):
        open_rc_input(url)


def test_missing_port_is_a_clear_error() -> None:
    with pytest.raises(RcPortError):
        open_rc_input("sbus:///dev/does-not-exist-rc")


def test_virtual_urls() -> None:
    s = open_rc_input("virtual+sbus://?period_ms=14&channels=1100,1200,1300,1400")
    assert isinstance(s, VirtualSbusInput) and s.period_us == 14_000
    m = s.poll(0)
    assert m.values[:4] == (1100, 1200, 1300, 1400) and m.input_source == RC_INPUT_SOURCE_PX4FMU_SBUS
    assert m.rssi == 255 and m.channel_count == 18 and not m.rc_lost
    c = open_rc_input("virtual+crsf://")
    assert isinstance(c, VirtualCrsfInput)
    m = c.poll(0)
    assert m.input_source == RC_INPUT_SOURCE_PX4FMU_CRSF and m.channel_count == 16 and m.rssi == -1
    assert m.rssi_dbm == -60.0 and m.link_quality == 100 and not m.rc_lost


def test_sbus_twin_flags_and_silence() -> None:
    s = VirtualSbusInput()
    s.set_flags(failsafe=True)
    assert s.poll(0).rc_failsafe
    s.stop()
    assert all(s.poll(t) is None for t in range(7_000, 500_000, 7_000))  # PX4 rc_input stays silent


def test_crsf_twin_loss_after_50ms_and_link_stats_after_100ms() -> None:
    c = VirtualCrsfInput()
    c.set_link(-75, 80)
    for t in range(0, 100_000, 4_000):
        m = c.poll(t)
    assert m.rssi_dbm == -75.0 and m.link_quality == 80
    c.stop()
    t_stop = 96_000
    states = {t: c.poll(t) for t in range(100_000, 300_000, 4_000)}
    lost_at = min(t for t, m in states.items() if m.rc_lost)
    assert 50_000 < lost_at - t_stop <= 54_000 and states[lost_at].rc_failsafe
    invalid_at = min(t for t, m in states.items() if m.link_quality == -1)
    assert 100_000 < invalid_at - t_stop <= 104_000 and math.isnan(states[invalid_at].rssi_dbm)


def test_garbage_injected_into_twin_is_survived() -> None:
    c = VirtualCrsfInput(channels_us=[1234] * 16)
    c.inject(b"\xc8\x18\x16" + bytes(range(40)))
    m = c.poll(0)
    assert m.values[0] == 1234 or c.parser.frames == 0
    msgs = [c.poll(t) for t in range(4_000, 40_000, 4_000)]
    assert msgs[-1].values[0] == 1234 and not msgs[-1].rc_lost


def test_read_errors_never_raise() -> None:
    class Broken(VirtualSbusInput):
        def _read(self, now_us: int) -> bytes:
            raise OSError("port vanished")

    b = Broken()
    assert b.poll(0) is None and b.poll(1) is None
    assert b.read_errors == 2


def test_vanished_pty_is_counted_not_raised() -> None:
    master, slave = os.openpty()
    rx = CrsfSerialInput(os.ttyname(slave))
    os.close(slave)
    os.close(master)
    for t in range(0, 3_000_000, 250_000):
        m = rx.poll(t)
        assert m is not None and m.rc_lost
    assert rx.read_errors >= 1
    rx.close()


def test_sbus_serial_settings_on_pty() -> None:
    master, slave = os.openpty()
    try:
        rx = SbusSerialInput(os.ttyname(slave), inverted=True)
        ser = rx._ser
        assert (ser.baudrate, ser.parity, ser.stopbits, ser.bytesize) == (100_000, "E", 2, 8)
        rx.close()
    finally:
        os.close(slave)
        os.close(master)


def test_rc_input_module_publishes() -> None:
    bus = Bus()
    mod = RcInputModule(bus, VirtualSbusInput())
    assert mod.name == "rc_input" and RcInputModule(bus, VirtualCrsfInput()).name == "crsf_rc"
    mod.update(0)
    assert bus.latest(input_rc) is not None
