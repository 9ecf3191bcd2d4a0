"""The Earth's magnetic field at the vehicle, for the magnetometer model and the heading fusion.

PX4 looks the field up in a 10° WMM grid (``src/lib/world_magnetic_model/geo_mag_declination``)
at the GPS position. This emulator uses one **documented approximation**: the field of PX4 SITL's
default home (47.397742° N, 8.545594° E), everywhere:

* declination +3.27° (east), inclination +63.15° (down), strength 0.482 gauss — the values PX4's
  WMM-2020 table gives there (bilinear interpolation of the grid, table epoch 2023.6).
* Error at that home: against WMM2025 for late 2026 about −0.5° in declination (it grows by
  ≈ +0.15°/year), < 0.5° in inclination, < 1 % in strength. At other homes the error is the
  difference between the real field there and these values (tens of degrees far away).

The sensor model and the estimator both use :func:`earth_field`, so in the built-in world the
estimated heading is unbiased wherever home is. An external simulator with its own field model
makes the estimated heading off by the difference of declinations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class EarthField:
    """declination_deg (east of true north), inclination_deg (below the horizon), strength
    gauss; :meth:`ned` gives the field vector in NED, gauss."""

    declination_deg: float
    inclination_deg: float
    strength_gauss: float

    def ned(self) -> tuple[float, float, float]:
        dec, inc = math.radians(self.declination_deg), math.radians(self.inclination_deg)
        h = self.strength_gauss * math.cos(inc)
        return h * math.cos(dec), h * math.sin(dec), self.strength_gauss * math.sin(inc)


SITL_HOME_FIELD = EarthField(3.27, 63.15, 0.482)
"""The field at PX4 SITL's default home (see the module docstring for its error)."""


def earth_field(lat_deg: float, lon_deg: float) -> EarthField:
    """The field at (lat_deg, lon_deg): :data:`SITL_HOME_FIELD` everywhere (the approximation)."""
    return SITL_HOME_FIELD
