"""Fixtures for the controller/allocator unit tests: a bus and the controllers' parameters."""

from __future__ import annotations

import pytest

from fcu.allocation.params import PARAMS as CA_PARAMS
from fcu.bus import Bus
from fcu.control.mc.params import PARAMS as MC_PARAMS
from fcu.params import Parameters


@pytest.fixture
def params() -> Parameters:
    return Parameters(MC_PARAMS + CA_PARAMS)


@pytest.fixture
def bus() -> Bus:
    return Bus()
