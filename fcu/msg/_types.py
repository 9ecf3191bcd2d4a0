"""Shared type aliases for message fields."""

from __future__ import annotations

NAN = float("nan")

Vec3 = tuple[float, float, float]
"""Three floats; the field name or docstring gives frame and unit."""

Quat = tuple[float, float, float, float]
"""Hamilton quaternion (w, x, y, z)."""

NAN3: Vec3 = (NAN, NAN, NAN)
ZERO3: Vec3 = (0.0, 0.0, 0.0)
IDENTITY_Q: Quat = (1.0, 0.0, 0.0, 0.0)
