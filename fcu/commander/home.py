"""Home position (PX4 ``commander/HomePosition.cpp``, simplified).

Home is set from the current estimate: automatically while disarmed and landed once the
position is valid, on arming and on takeoff (COM_HOME_EN = 1), or manually (DO_SET_HOME).
"""

from __future__ import annotations

import math

from fcu.geo import MapProjection
from fcu.msg.estimate import VehicleGlobalPosition, VehicleLocalPosition
from fcu.msg.status import HomePosition


class HomePositionManager:
    def __init__(self) -> None:
        self.home: HomePosition | None = None
        self.changed = False

    @property
    def valid(self) -> bool:
        return self.home is not None and self.home.valid_hpos

    def set_from_estimate(
        self, now_us: int, lpos: VehicleLocalPosition | None, gpos: VehicleGlobalPosition | None
    ) -> bool:
        """Home := current position; False (nothing changed) if the estimate is not valid."""
        if lpos is None or not (lpos.xy_valid and lpos.z_valid):
            return False
        hpos = gpos is not None and gpos.lat_lon_valid and gpos.alt_valid
        self.home = HomePosition(
            timestamp_us=now_us,
            lat=gpos.lat if hpos else 0.0,
            lon=gpos.lon if hpos else 0.0,
            alt=gpos.alt if hpos else 0.0,
            x=lpos.x,
            y=lpos.y,
            z=lpos.z,
            yaw=lpos.heading,
            valid_alt=hpos,
            valid_hpos=hpos,
            valid_lpos=True,
        )
        self.changed = True
        return True

    def set_manually(
        self, now_us: int, lat: float, lon: float, alt: float, yaw: float, lpos: VehicleLocalPosition | None
    ) -> bool:
        """DO_SET_HOME with coordinates: lat/lon deg, alt m AMSL, yaw rad (NaN = keep 0)."""
        if lpos is None or lpos.ref_timestamp_us == 0 and not lpos.xy_global:
            return False
        x, y = project_global_to_local(lpos.ref_lat, lpos.ref_lon, lat, lon)
        self.home = HomePosition(
            timestamp_us=now_us,
            lat=lat,
            lon=lon,
            alt=alt,
            x=x,
            y=y,
            z=-(alt - lpos.ref_alt),
            yaw=yaw if math.isfinite(yaw) else 0.0,
            valid_alt=True,
            valid_hpos=True,
            valid_lpos=True,
            manual_home=True,
        )
        self.changed = True
        return True

    def auto_update(
        self,
        now_us: int,
        enabled: bool,
        disarmed_and_landed: bool,
        lpos: VehicleLocalPosition | None,
        gpos: VehicleGlobalPosition | None,
    ) -> None:
        """Set home once while on the ground and disarmed, as soon as the position is good."""
        if enabled and disarmed_and_landed and not self.valid:
            self.set_from_estimate(now_us, lpos, gpos)


def project_global_to_local(ref_lat: float, ref_lon: float, lat: float, lon: float) -> tuple[float, float]:
    """(north, east) m of lat/lon (deg) around the local reference (deg)."""
    return MapProjection(ref_lat, ref_lon).project(lat, lon)
