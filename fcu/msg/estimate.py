"""State estimate messages (PX4 ``msg/VehicleLocalPosition.msg`` etc.).

The same dataclasses carry the simulator's truth on PX4's ``*_groundtruth`` topics.
"""

from __future__ import annotations

from dataclasses import dataclass

from fcu.msg._types import IDENTITY_Q, ZERO3, Quat, Vec3


@dataclass(slots=True)
class VehicleLocalPosition:
    """Local position estimate (topic ``vehicle_local_position``).

    x, y, z m and vx, vy, vz m/s and ax, ay, az m/s² in local NED around the reference point
    (ref_lat/ref_lon deg, ref_alt m AMSL); heading rad. The *_valid flags say what may be used.
    dist_bottom m above ground (valid when dist_bottom_valid).
    """

    timestamp_us: int
    timestamp_sample_us: int = 0
    xy_valid: bool = False
    z_valid: bool = False
    v_xy_valid: bool = False
    v_z_valid: bool = False
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    vz: float = 0.0
    ax: float = 0.0
    ay: float = 0.0
    az: float = 0.0
    heading: float = 0.0
    heading_good_for_control: bool = False
    xy_global: bool = False
    z_global: bool = False
    ref_timestamp_us: int = 0
    ref_lat: float = 0.0
    ref_lon: float = 0.0
    ref_alt: float = 0.0
    dist_bottom: float = 0.0
    dist_bottom_valid: bool = False
    eph: float = 0.0
    epv: float = 0.0


@dataclass(slots=True)
class VehicleGlobalPosition:
    """Global position estimate (topic ``vehicle_global_position``): lat/lon deg (WGS84),
    alt m AMSL, eph/epv m standard deviations."""

    timestamp_us: int
    timestamp_sample_us: int = 0
    lat: float = 0.0
    lon: float = 0.0
    alt: float = 0.0
    alt_ellipsoid: float = 0.0
    eph: float = 0.0
    epv: float = 0.0
    lat_lon_valid: bool = False
    alt_valid: bool = False


@dataclass(slots=True)
class VehicleAttitude:
    """Attitude estimate (topic ``vehicle_attitude``): q rotates body FRD → NED (w, x, y, z)."""

    timestamp_us: int
    timestamp_sample_us: int = 0
    q: Quat = IDENTITY_Q
    valid: bool = True


@dataclass(slots=True)
class VehicleAngularVelocity:
    """Body rates (topic ``vehicle_angular_velocity``): xyz rad/s about body FRD axes,
    xyz_derivative rad/s²."""

    timestamp_us: int
    timestamp_sample_us: int = 0
    xyz: Vec3 = ZERO3
    xyz_derivative: Vec3 = ZERO3
    valid: bool = True


@dataclass(slots=True)
class BatteryStatus:
    """Battery (topic ``battery_status``): voltage_v V, current_a A, remaining 0..1."""

    timestamp_us: int
    connected: bool = True
    voltage_v: float = 16.2
    current_a: float = 0.0
    remaining: float = 1.0
    cell_count: int = 4
    warning: int = 0
