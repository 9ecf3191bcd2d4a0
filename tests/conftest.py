"""Shared pytest configuration."""

from __future__ import annotations

import signal
from collections.abc import Iterator

import pytest

from drivers.output.signals import TERMINATING_SIGNALS, reset_shutdown


@pytest.fixture(autouse=True)
def _restore_signal_handlers() -> Iterator[None]:
    """An in-process ``fcu-emu`` run (``hil.cli.main``) installs handlers for every terminating
    signal; put pytest's own back after each test."""
    saved = {sig: signal.getsignal(sig) for sig in TERMINATING_SIGNALS}
    yield
    for sig, handler in saved.items():
        if handler is not None:
            signal.signal(sig, handler)
    reset_shutdown()
