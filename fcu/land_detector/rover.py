"""PX4's rover land detector (``land_detector start rover``:
``src/modules/land_detector/RoverLandDetector.cpp``), for :class:`LandDetectorModule`'s
``detector=``.

A rover is "landed" exactly while it is disarmed: ground contact always, never maybe-landed
(the stage PX4 uses to auto-disarm multicopters, so a rover is never auto-disarmed for being
landed), never in free fall. ``at_rest`` (LandDetector base class): landed and no body rate
above 3 deg/s for 1 s.
"""

from __future__ import annotations

import math

from fcu.msg.estimate import VehicleLocalPosition
from fcu.params import Parameters

AT_REST_GYRO_MAX = math.radians(3.0)
AT_REST_TIME_US = 1_000_000


class RoverLandDetector:
    """Same interface as :class:`fcu.land_detector.detector.MulticopterLandDetector`."""

    def __init__(self, params: Parameters | None = None) -> None:
        self.params = params
        self.landed = True
        self.maybe_landed = False
        self.ground_contact = True
        self.freefall = False
        self.in_ground_effect = False
        self.at_rest = True
        self.in_descend = False
        self.has_low_throttle = False
        self.vertical_movement = False
        self.horizontal_movement = False
        self.rotational_movement = False
        self.close_to_ground_or_skipped_check = True
        self._last_move_us = 0

    def update(self, now_us: int, armed: bool, local_position: VehicleLocalPosition | None,
               rates_frd: tuple[float, float, float] | None, throttle: float,
               climb_rate_enabled: bool, trajectory_vz: float | None = None) -> bool:
        """One detection cycle (arguments as the multicopter detector's; only ``armed`` and the
        rates matter); returns ``landed``."""
        self.landed = not armed
        if rates_frd is not None:
            wx, wy, wz = rates_frd
            if wx * wx + wy * wy + wz * wz > AT_REST_GYRO_MAX * AT_REST_GYRO_MAX:
                self._last_move_us = now_us
        self.at_rest = self.landed and now_us - self._last_move_us > AT_REST_TIME_US
        return self.landed
