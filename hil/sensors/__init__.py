"""Sensors of the simulated vehicle: ground truth now; IMU/GPS/baro/mag models later."""

from hil.sensors.groundtruth import GroundTruthModule

__all__ = ["GroundTruthModule"]
