from __future__ import annotations

import pytest

from tests.scenario.harness import Scenario


@pytest.fixture
def scenario():
    s = Scenario()
    yield s
    s.close()
