"""Signals end a run with every real output disarmed.

Any signal whose default action ends or stops the process (SIGTERM, SIGINT, SIGHUP when an SSH
session closes, SIGQUIT, SIGUSR1/2, SIGALRM, SIGXCPU, SIGXFSZ, SIGVTALRM, SIGPROF, SIGPWR, and
the job-control stops SIGTSTP/SIGTTIN/SIGTTOU — a stopped controller cannot keep its outputs
safe) is handled the same way:

1. in the handler itself, before anything else: every open output driver writes its disarmed
   values and closes (:func:`drivers.output.base.close_all_outputs`);
2. :class:`SignalExit` is raised in the main thread, so the run unwinds through its ``finally``
   blocks (links, logs and parameter files are closed) and the process exits with the
   conventional status 128 + signal number;
3. once shutdown has begun (:func:`begin_shutdown`), further signals — a second Ctrl-C — only
   repeat step 1 (idempotent) and never interrupt the remaining close steps.

A signal that was ignored when the process started (SIGHUP under ``nohup``, SIGINT in a
background job) stays ignored, as a well-behaved Unix program does. SIGKILL and SIGSTOP cannot
be handled by any process: against those only the hardware's own command timeout helps.
"""

from __future__ import annotations

import signal
from collections.abc import Callable, Iterable

_NAMES = ("SIGTERM", "SIGINT", "SIGHUP", "SIGQUIT", "SIGUSR1", "SIGUSR2", "SIGALRM", "SIGXCPU",
          "SIGXFSZ", "SIGVTALRM", "SIGPROF", "SIGPWR", "SIGTSTP", "SIGTTIN", "SIGTTOU")
TERMINATING_SIGNALS: tuple[signal.Signals, ...] = tuple(
    getattr(signal, n) for n in _NAMES if hasattr(signal, n))
"""Signals handled by :func:`install_signal_handlers` (those this platform has)."""


class SignalExit(SystemExit):
    """Raised in the main thread by the handler of a terminating signal.

    Attributes:
        signum: the signal; ``code`` is 128 + signum (the shell convention).
    """

    def __init__(self, signum: int) -> None:
        super().__init__(128 + signum)
        self.signum = signum

    def __str__(self) -> str:
        return f"ended by {signal.Signals(self.signum).name}"


_state = {"shutting_down": False}


def begin_shutdown() -> None:
    """From now on signals only disarm outputs again; they no longer raise."""
    _state["shutting_down"] = True


def reset_shutdown() -> None:
    """Back to the running state (for a process that starts another run, e.g. tests)."""
    _state["shutting_down"] = False


def ignore_late_signals(signals: Iterable[int] | None = None) -> None:
    """After the run has closed everything: ignore further terminating signals, so a late
    Ctrl-C during interpreter shutdown (when Python puts default handlers back) cannot turn the
    exit status 128 + N into a death by signal. Only for the process's very end."""
    for sig in TERMINATING_SIGNALS if signals is None else signals:
        signal.signal(sig, signal.SIG_IGN)


def install_signal_handlers(signals: Iterable[int] | None = None,
                            disarm: Callable[[], None] | None = None) -> list[int]:
    """Install the handler above for ``signals`` (default :data:`TERMINATING_SIGNALS`).

    ``disarm`` is step 1 (default: close every open output driver). Call from the main thread
    (Python's rule for signal handlers). Returns the signals now handled (ignored ones are left
    alone).
    """
    if disarm is None:
        from drivers.output.base import close_all_outputs

        disarm = close_all_outputs

    def handler(signum: int, _frame: object) -> None:
        disarm()
        if not _state["shutting_down"]:
            begin_shutdown()
            raise SignalExit(signum)

    handled = []
    for sig in TERMINATING_SIGNALS if signals is None else signals:
        if signal.getsignal(sig) == signal.SIG_IGN:
            continue
        signal.signal(sig, handler)
        handled.append(int(sig))
    return handled
