"""Raw sensor messages (PX4 ``msg/SensorAccel.msg``, ``SensorGyro``, ``SensorMag``,
``SensorBaro``, ``SensorGps``, ``DifferentialPressure``, ``DistanceSensor``,
``SensorOpticalFlow``), with PX4's field names and units.

Publishers: the built-in world's sensor models (``hil/sensors``) and the external-simulator
bridge (``hil/bridge``, from HIL_SENSOR / HIL_GPS / HIL_OPTICAL_FLOW / DISTANCE_SENSOR). The
estimator reads them the same way whichever published them. Body-frame vectors are FRD.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(slots=True)
class SensorAccel:
    """Accelerometer (topic ``sensor_accel``): x, y, z m/s² specific force in body FRD (at rest
    level: (0, 0, −g)); temperature °C (NaN = unknown)."""

    timestamp_us: int
    timestamp_sample_us: int = 0
    device_id: int = 0
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    temperature: float = float("nan")
    error_count: int = 0


@dataclass(slots=True)
class SensorGyro:
    """Gyroscope (topic ``sensor_gyro``): x, y, z rad/s about body FRD; temperature °C."""

    timestamp_us: int
    timestamp_sample_us: int = 0
    device_id: int = 0
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    temperature: float = float("nan")
    error_count: int = 0


@dataclass(slots=True)
class SensorMag:
    """Magnetometer (topic ``sensor_mag``): x, y, z gauss, Earth field in body FRD;
    temperature °C."""

    timestamp_us: int
    timestamp_sample_us: int = 0
    device_id: int = 0
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    temperature: float = float("nan")
    error_count: int = 0


@dataclass(slots=True)
class SensorBaro:
    """Barometer (topic ``sensor_baro``): pressure Pa (static), temperature °C."""

    timestamp_us: int
    timestamp_sample_us: int = 0
    device_id: int = 0
    pressure: float = 101325.0
    temperature: float = 15.0
    error_count: int = 0


@dataclass(slots=True)
class SensorGps:
    """GNSS receiver solution (topic ``sensor_gps``; PX4 ≥ 1.14 field names).

    latitude_deg / longitude_deg WGS84 deg; altitude_msl_m / altitude_ellipsoid_m m;
    fix_type 0-1 none, 2 2D, 3 3D, 4 DGPS, 5 RTK float, 6 RTK fixed; eph / epv m (1σ horizontal
    / vertical); hdop / vdop; vel_n_m_s / vel_e_m_s / vel_d_m_s NED m/s, vel_m_s ground speed,
    cog_rad course over ground (−π..π, 0 = north), s_variance_m_s speed accuracy m/s;
    satellites_used; time_utc_usec µs since the Unix epoch (0 = unknown).
    """

    timestamp_us: int
    timestamp_sample_us: int = 0
    device_id: int = 0
    latitude_deg: float = 0.0
    longitude_deg: float = 0.0
    altitude_msl_m: float = 0.0
    altitude_ellipsoid_m: float = 0.0
    fix_type: int = 0
    eph: float = float("nan")
    epv: float = float("nan")
    hdop: float = float("nan")
    vdop: float = float("nan")
    vel_m_s: float = 0.0
    vel_n_m_s: float = 0.0
    vel_e_m_s: float = 0.0
    vel_d_m_s: float = 0.0
    cog_rad: float = 0.0
    vel_ned_valid: bool = False
    s_variance_m_s: float = float("nan")
    satellites_used: int = 0
    time_utc_usec: int = 0


@dataclass(slots=True)
class DifferentialPressure:
    """Airspeed sensor (topic ``differential_pressure``): differential_pressure_pa Pa,
    temperature °C."""

    timestamp_us: int
    timestamp_sample_us: int = 0
    device_id: int = 0
    differential_pressure_pa: float = 0.0
    temperature: float = float("nan")
    error_count: int = 0


@dataclass(slots=True)
class DistanceSensor:
    """Range finder (topic ``distance_sensor``): current_distance m between min_distance and
    max_distance m; orientation as MAV_SENSOR_ORIENTATION (25 = downward); signal_quality
    0-100 (−1 unknown)."""

    timestamp_us: int
    device_id: int = 0
    min_distance: float = 0.0
    max_distance: float = 0.0
    current_distance: float = 0.0
    variance: float = 0.0
    signal_quality: int = -1
    orientation: int = 25


@dataclass(slots=True)
class SensorOpticalFlow:
    """Optical flow (topic ``sensor_optical_flow``): pixel_flow rad integrated about body
    x, y over integration_timespan_us; delta_angle rad from the sensor's gyro; quality 0-255;
    distance_m m (NaN unknown)."""

    timestamp_us: int
    timestamp_sample_us: int = 0
    device_id: int = 0
    pixel_flow: tuple[float, float] = (0.0, 0.0)
    delta_angle: tuple[float, float, float] = (0.0, 0.0, 0.0)
    integration_timespan_us: int = 0
    quality: int = 0
    distance_m: float = float("nan")
