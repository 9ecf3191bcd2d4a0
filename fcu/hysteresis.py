"""PX4's ``systemlib::Hysteresis``: a boolean that changes only after a request has held."""

from __future__ import annotations


class Hysteresis:
    """PX4 ``systemlib::Hysteresis``: the state follows a requested change only after the
    request has held for ``time_from_false_us`` (to true) / ``time_from_true_us`` (to false)."""

    __slots__ = ("state", "time_from_false_us", "time_from_true_us", "_requested", "_since_us")

    def __init__(self, state: bool, time_from_false_us: int = 0, time_from_true_us: int = 0) -> None:
        self.state = state
        self.time_from_false_us = time_from_false_us
        self.time_from_true_us = time_from_true_us
        self._requested = state
        self._since_us = 0

    def set_state_and_update(self, new_state: bool, now_us: int) -> bool:
        if new_state != self.state:
            if new_state != self._requested:
                self._requested = new_state
                self._since_us = now_us
        else:
            self._requested = self.state
        if self._requested != self.state:
            hold = self.time_from_true_us if self.state else self.time_from_false_us
            if now_us - self._since_us >= hold:
                self.state = self._requested
        return self.state
