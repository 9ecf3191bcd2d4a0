"""Fixtures of the MAVLink endpoint tests (helpers live in mavlink_harness.py)."""

import pytest
from mavlink_harness import Harness


@pytest.fixture
def h():
    harness = Harness()
    yield harness
    harness.close()
