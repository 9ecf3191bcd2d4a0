"""Child processes for tests, started the same way however pytest itself was started.

A shell starts background jobs (``cmd &``, ``nohup``) and some CI runners start their children
with SIGINT (and SIGHUP) ignored; a child inherits that, and fcu-emu rightly keeps an ignored
signal ignored. Tests that stop a child with a signal must therefore start it with every
terminating signal at its default disposition: :func:`popen` does that.
"""

from __future__ import annotations

import signal
import subprocess
from typing import Any

from drivers.output.signals import TERMINATING_SIGNALS


def _default_signals() -> None:
    for sig in TERMINATING_SIGNALS:
        signal.signal(sig, signal.SIG_DFL)


def popen(args: Any, **kwargs: Any) -> subprocess.Popen:
    """``subprocess.Popen`` with the child's terminating signals at SIG_DFL."""
    return subprocess.Popen(args, preexec_fn=_default_signals, **kwargs)
