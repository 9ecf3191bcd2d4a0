"""The example rig configs in config/rigs/ use declared parameters with legal values."""

from __future__ import annotations

from pathlib import Path

import pytest

from fcu.output.params import PARAMS
from fcu.params.store import Parameters

RIGS = sorted((Path(__file__).resolve().parents[3] / "config" / "rigs").glob("*.params"))


def test_rigs_exist():
    assert len(RIGS) >= 3


@pytest.mark.parametrize("path", RIGS, ids=lambda p: p.name)
def test_rig_config_applies(path):
    p = Parameters(PARAMS)
    n = 0
    for line in path.read_text().splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        words = line.split()
        assert words[:2] == ["param", "set-default"] and len(words) == 4, line
        value = float(words[3]) if "." in words[3] else int(words[3])
        p.set_default(words[2], value)
        n += 1
    assert n > 0
    funcs = [p[f"{g}_FUNC{i}"] for g in ("PWM_MAIN", "UAVCAN_EC") for i in range(1, 9)]
    assert 101 in funcs  # every rig drives at least Motor1
