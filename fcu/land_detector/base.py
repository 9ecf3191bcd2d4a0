"""What every land detector shares (PX4 ``land_detector/LandDetector``, the base class): the
``vehicle_land_detected`` outputs and the at-rest timer (landed and no body rate above
``AT_REST_GYRO_MAX`` for ``AT_REST_TIME_US``)."""

from __future__ import annotations

import math

AT_REST_GYRO_MAX = math.radians(3.0)
"""rad/s: a body rate above this restarts the at-rest timer."""
AT_REST_TIME_US = 1_000_000
"""µs without such a rate (while landed) before ``at_rest``."""


class LandDetectorOutputs:
    """Base of the detectors: ``landed`` (starts True), ``maybe_landed``, ``ground_contact``,
    ``freefall``, ``in_ground_effect``, ``at_rest`` and the diagnostic flags ``in_descend``,
    ``has_low_throttle``, ``vertical_movement``, ``horizontal_movement``,
    ``rotational_movement``, ``close_to_ground_or_skipped_check``; the keyword arguments are the
    start values that differ between vehicle types."""

    def __init__(self, *, maybe_landed: bool = False, ground_contact: bool = False,
                 in_ground_effect: bool = False, close_to_ground_or_skipped_check: bool = False) -> None:
        self.landed = True
        self.maybe_landed = maybe_landed
        self.ground_contact = ground_contact
        self.freefall = False
        self.in_ground_effect = in_ground_effect
        self.at_rest = True
        self.in_descend = False
        self.has_low_throttle = False
        self.vertical_movement = False
        self.horizontal_movement = False
        self.rotational_movement = False
        self.close_to_ground_or_skipped_check = close_to_ground_or_skipped_check
        self._last_move_us = 0

    def _note_rates(self, now_us: int, rates_frd: tuple[float, float, float] | None) -> None:
        """Restart the at-rest timer at ``now_us`` (µs) if a body rate (rad/s, FRD) exceeds
        ``AT_REST_GYRO_MAX`` (None: no rates this cycle)."""
        if rates_frd is not None:
            wx, wy, wz = rates_frd
            if wx * wx + wy * wy + wz * wz > AT_REST_GYRO_MAX * AT_REST_GYRO_MAX:
                self._last_move_us = now_us

    def _update_at_rest(self, now_us: int) -> None:
        """``at_rest``: landed and the timer older than ``AT_REST_TIME_US``."""
        self.at_rest = self.landed and now_us - self._last_move_us > AT_REST_TIME_US
