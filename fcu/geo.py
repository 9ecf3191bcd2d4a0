"""Local NED ↔ WGS84 projection around a reference point (PX4 ``src/lib/geo`` MapProjection).

PX4 maps between the local frame and latitude/longitude with an azimuthal equidistant projection
on a sphere of radius CONSTANTS_RADIUS_OF_EARTH: the distance and bearing from the reference
point are kept exactly, so a local (north, east) offset of d metres is a great-circle distance of
d metres. Altitude is not part of the projection (alt = ref_alt − z).
"""

from __future__ import annotations

import math

CONSTANTS_RADIUS_OF_EARTH = 6371000.0
"""m, mean Earth radius used by PX4's projection."""

_EPS = 1e-12


class MapProjection:
    """Azimuthal equidistant projection around (ref_lat_deg, ref_lon_deg).

    Args:
        ref_lat_deg: reference latitude, deg, −90..90.
        ref_lon_deg: reference longitude, deg.

    Raises ValueError for a non-finite or out-of-range reference.
    """

    __slots__ = ("ref_lat_deg", "ref_lon_deg", "_ref_lat", "_ref_lon", "_sin_ref", "_cos_ref")

    def __init__(self, ref_lat_deg: float, ref_lon_deg: float) -> None:
        if not (math.isfinite(ref_lat_deg) and math.isfinite(ref_lon_deg)) or abs(ref_lat_deg) > 90.0:
            raise ValueError(f"invalid reference ({ref_lat_deg!r}, {ref_lon_deg!r})")
        self.ref_lat_deg = float(ref_lat_deg)
        self.ref_lon_deg = float(ref_lon_deg)
        self._ref_lat = math.radians(ref_lat_deg)
        self._ref_lon = math.radians(ref_lon_deg)
        self._sin_ref = math.sin(self._ref_lat)
        self._cos_ref = math.cos(self._ref_lat)

    def project(self, lat_deg: float, lon_deg: float) -> tuple[float, float]:
        """(north_m, east_m) of a point, relative to the reference."""
        lat = math.radians(lat_deg)
        d_lon = math.radians(lon_deg) - self._ref_lon
        sin_lat = math.sin(lat)
        cos_lat = math.cos(lat)
        cos_d_lon = math.cos(d_lon)
        arg = self._sin_ref * sin_lat + self._cos_ref * cos_lat * cos_d_lon
        arg = 1.0 if arg > 1.0 else (-1.0 if arg < -1.0 else arg)
        c = math.acos(arg)
        k = 1.0 if abs(c) < _EPS else c / math.sin(c)
        k *= CONSTANTS_RADIUS_OF_EARTH
        north = k * (self._cos_ref * sin_lat - self._sin_ref * cos_lat * cos_d_lon)
        east = k * cos_lat * math.sin(d_lon)
        return north, east

    def reproject(self, north_m: float, east_m: float) -> tuple[float, float]:
        """(lat_deg, lon_deg) of a local offset; longitude is wrapped to −180..180."""
        x = north_m / CONSTANTS_RADIUS_OF_EARTH
        y = east_m / CONSTANTS_RADIUS_OF_EARTH
        c = math.sqrt(x * x + y * y)
        if c < _EPS:
            return self.ref_lat_deg, self.ref_lon_deg
        sin_c = math.sin(c)
        cos_c = math.cos(c)
        arg = cos_c * self._sin_ref + x * sin_c * self._cos_ref / c
        arg = 1.0 if arg > 1.0 else (-1.0 if arg < -1.0 else arg)
        lat = math.asin(arg)
        lon = self._ref_lon + math.atan2(y * sin_c, c * self._cos_ref * cos_c - x * self._sin_ref * sin_c)
        lon_deg = math.degrees(lon)
        if lon_deg > 180.0 or lon_deg < -180.0:
            lon_deg = (lon_deg + 180.0) % 360.0 - 180.0
        return math.degrees(lat), lon_deg
