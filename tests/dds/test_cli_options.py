"""``--dds`` / ``--zenoh`` option handling: defaults, bad options, a missing optional extra."""

from __future__ import annotations

import argparse
import sys

import pytest

from drivers.dds.cli import add_ros2_options, open_ros2
from fcu.params import Parameters
from fcu.params.registry import fcu_definitions


def _args(*argv: str) -> argparse.Namespace:
    p = argparse.ArgumentParser()
    add_ros2_options(p)
    p.add_argument("--instance", type=int, default=0)
    return p.parse_args(list(argv))


def test_no_option_no_transport_no_module() -> None:
    ros2 = open_ros2(_args(), Parameters(fcu_definitions()))
    assert ros2.transports == [] and ros2.modules == [] and ros2.summary() == []
    ros2.close()


def test_unknown_option_is_refused_before_anything_opens() -> None:
    with pytest.raises(ValueError, match="--dds: unknown option"):
        open_ros2(_args("--dds", "domian=3"), Parameters(fcu_definitions()))
    with pytest.raises(ValueError, match="--zenoh: unknown option"):
        open_ros2(_args("--zenoh", "router=x"), Parameters(fcu_definitions()))


def test_missing_extra_is_a_clear_error(monkeypatch) -> None:
    for name in [m for m in sys.modules if m.startswith("cyclonedds.")] + ["cyclonedds"]:
        monkeypatch.setitem(sys.modules, name, None)  # import fails as if not installed
    for name in ("drivers.dds.cyclone", "drivers.dds.idl"):
        monkeypatch.delitem(sys.modules, name, raising=False)
    with pytest.raises(RuntimeError, match=r"pip install 'fcu-emu\[ros2\]'"):
        open_ros2(_args("--dds"), Parameters(fcu_definitions()))


def test_domain_option_sets_uxrce_dds_dom_id(monkeypatch) -> None:
    pytest.importorskip("cyclonedds")
    monkeypatch.delenv("CYCLONEDDS_URI", raising=False)
    params = Parameters(fcu_definitions())
    ros2 = open_ros2(_args("--dds", "domain=228&namespace=a"), params)
    try:
        assert params["UXRCE_DDS_DOM_ID"] == 228
        assert ros2.transports[0].description.startswith("DDS domain 228, topics rt/a/fmu/")
    finally:
        ros2.close()
