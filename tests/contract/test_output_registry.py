"""Driver selection by URL: unknown scheme vs missing dependency vs bad options."""

from __future__ import annotations

import importlib.util

import pytest

from drivers.output import OUTPUT_DRIVERS, open_output
from drivers.output.sim import SimOutput
from drivers.output.virtual import VirtualOutput
from drivers.url import BadDriverOption, DriverError, MissingDependency, UnknownScheme
from fcu.output.params import PARAMS
from fcu.params.store import Parameters
from tests.contract.fakes import FakeSMBus, make_sysfs_pwm


def test_unknown_scheme_lists_known_ones():
    with pytest.raises(UnknownScheme) as e:
        open_output("dshot://pwmchip0")
    assert "pwm+sysfs" in str(e.value) and e.value.scheme == "dshot"
    with pytest.raises(UnknownScheme):
        open_output("dronecan+nosuchiface://can0")


def test_not_a_url():
    with pytest.raises(DriverError):
        open_output("can0")


@pytest.mark.skipif(importlib.util.find_spec("pigpio") is not None, reason="pigpio is installed here")
def test_missing_optional_dependency_is_not_unknown_scheme():
    with pytest.raises(MissingDependency) as e:
        open_output("pigpio://localhost")
    assert not isinstance(e.value, UnknownScheme)
    assert "pigpio" in str(e.value)


@pytest.mark.parametrize("url", [
    "virtual://x?bogus=1",
    "virtual://x?group=PWM_AUX",
    "virtual://x?watchdog_ms=500",
    "dronecan+virtual://x?node_id=200",
    "dronecan+virtual://x?rate=1000",
    "dronecan+virtual://x?arm=maybe",
    "pwm+sysfs://pwmchip0?channels=a,b",
    "pwm+sysfs://pwmchip0?channels=0,0",
    "pwm+sysfs://gpio4",
    "pca9685+i2c://1/0x40?rate=2000",
    "pca9685+i2c://one/0x40",
    "pca9685+i2c://1/0x99",
    "sim://?x=1",
])
def test_bad_options(url, tmp_path):
    with pytest.raises(BadDriverOption):
        open_output(url, smbus=FakeSMBus())


def test_pwm_rate_from_param_and_oneshot_refused(tmp_path):
    p = Parameters(PARAMS)
    p.set("PWM_MAIN_TIM0", 50)
    fake = FakeSMBus()
    with open_output("pca9685+i2c://1/0x40", params=p, smbus=fake) as d:
        assert d.prescale == 121  # round(25e6 / (4096·50)) − 1
    p.set("PWM_MAIN_TIM0", -1)
    with pytest.raises(BadDriverOption, match="OneShot"):
        open_output("pca9685+i2c://1/0x40", params=p, smbus=FakeSMBus())


def test_missing_sysfs_chip_is_a_clear_error(tmp_path):
    with pytest.raises(DriverError, match="not found"):
        open_output(f"pwm+sysfs://pwmchip3?root={tmp_path}")


def test_sysfs_export_that_never_appears_times_out(tmp_path):
    make_sysfs_pwm(tmp_path, precreate=1)
    with pytest.raises(DriverError, match="did not appear"):
        open_output(f"pwm+sysfs://pwmchip0?channels=0,1&root={tmp_path}&export_timeout=0.05")
    assert (tmp_path / "pwmchip0" / "export").read_text() == "1"


def test_every_table_entry_names_an_importable_or_optional_class():
    for scheme, target in OUTPUT_DRIVERS.items():
        mod = target.partition(":")[0]
        if mod.endswith("pigpio_output") and importlib.util.find_spec("pigpio") is None:
            continue
        m = importlib.import_module(mod)
        assert hasattr(m, target.partition(":")[2]), scheme


def test_virtual_and_sim_open():
    with open_output("virtual://a?group=UAVCAN_EC,UAVCAN_SV&watchdog=0") as v:
        assert isinstance(v, VirtualOutput) and v.groups == ("UAVCAN_EC", "UAVCAN_SV")
        assert v.opened and v._thread is None
    assert v.released
    s = open_output("sim://")
    assert isinstance(s, SimOutput) and not s.real
    s.close()
