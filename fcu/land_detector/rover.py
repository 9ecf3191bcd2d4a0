"""PX4's rover land detector (``land_detector start rover``:
``src/modules/land_detector/RoverLandDetector.cpp``), for :class:`LandDetectorModule`'s
``detector=``.

A rover is "landed" exactly while it is disarmed: ground contact always, never maybe-landed
(the stage PX4 uses to auto-disarm multicopters, so a rover is never auto-disarmed for being
landed), never in free fall. ``at_rest`` (LandDetector base class): landed and no body rate
above 3 deg/s for 1 s.
"""

from __future__ import annotations

from fcu.land_detector.base import LandDetectorOutputs
from fcu.msg.estimate import VehicleLocalPosition
from fcu.params import Parameters


class RoverLandDetector(LandDetectorOutputs):
    """Same interface as :class:`fcu.land_detector.detector.MulticopterLandDetector`."""

    def __init__(self, params: Parameters | None = None) -> None:
        super().__init__(ground_contact=True, close_to_ground_or_skipped_check=True)
        self.params = params

    def update(self, now_us: int, armed: bool, local_position: VehicleLocalPosition | None,
               rates_frd: tuple[float, float, float] | None, throttle: float,
               climb_rate_enabled: bool, trajectory_vz: float | None = None) -> bool:
        """One detection cycle (arguments as the multicopter detector's; only ``armed`` and the
        rates matter); returns ``landed``."""
        self.landed = not armed
        self._note_rates(now_us, rates_frd)
        self._update_at_rest(now_us)
        return self.landed
