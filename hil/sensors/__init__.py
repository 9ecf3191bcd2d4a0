"""Sensors of the simulated vehicle: ground truth, the battery, and the IMU / magnetometer /
barometer / GNSS models that publish PX4's ``sensor_*`` topics."""

from __future__ import annotations

from collections.abc import Iterable

from hil.sensors.groundtruth import GroundTruthModule

SENSOR_NAMES = ("accel", "gyro", "mag", "baro", "gps")


def inject_sensor_failure(modules: Iterable[object], sensor: str, mode: str) -> None:
    """Make ``sensor`` ("accel" | "gyro" | "mag" | "baro" | "gps") of the sensor model among
    ``modules`` (e.g. ``vehicle.world.sense_modules``) go ``mode`` ("off": nothing published,
    "stuck": the last sample again, "ok"). Raises KeyError when no module has that sensor,
    ValueError for an unknown mode."""
    for m in modules:
        inject = getattr(m, "inject_failure", None)
        if inject is None:
            continue
        try:
            inject(sensor, mode)
        except KeyError:
            continue
        return
    raise KeyError(f"no sensor model for {sensor!r} (known sensors: {', '.join(SENSOR_NAMES)})")


__all__ = ["SENSOR_NAMES", "GroundTruthModule", "inject_sensor_failure"]
