"""RC test fixtures (helpers live in rc_helpers.py)."""

from __future__ import annotations

import pytest
from rc_helpers import CALIBRATED, make_params

from fcu.params import Parameters


@pytest.fixture
def params() -> Parameters:
    """Store with a typical calibration: AETR on channels 1-4, 8 channels calibrated."""
    return make_params(**CALIBRATED)
