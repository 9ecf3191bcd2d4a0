"""PX4 ``msg/HoverThrustEstimate.msg`` (topic ``hover_thrust_estimate``)."""

from __future__ import annotations

from dataclasses import dataclass

_NAN = float("nan")


@dataclass(slots=True)
class HoverThrustEstimate:
    """The hover-thrust estimator's state (``mc_hover_thrust_estimator``).

    Attributes:
        timestamp_sample_us: the thrust setpoint's timestamp the estimate was fused with.
        hover_thrust: normalised collective thrust that holds altitude, [0.1, 0.9]; NaN when
            invalidated.
        hover_thrust_var: its variance (normalised thrust²).
        accel_innov / accel_innov_var: vertical-acceleration innovation (m/s², up) and its
            variance; accel_innov_test_ratio: innovation² / (gate² · variance), < 1 = fused.
        accel_noise_var: the learned measurement noise variance, (m/s²)².
        valid: the estimate may be used (variance < 0.001 and consistent for 2 s).
    """

    timestamp_us: int
    timestamp_sample_us: int = 0
    hover_thrust: float = _NAN
    hover_thrust_var: float = _NAN
    accel_innov: float = _NAN
    accel_innov_var: float = _NAN
    accel_innov_test_ratio: float = _NAN
    accel_noise_var: float = _NAN
    valid: bool = False
