"""land_detector: PX4's multicopter land detector (ground_contact → maybe_landed → landed)."""

from fcu.land_detector.detector import Hysteresis, MulticopterLandDetector
from fcu.land_detector.module import LandDetectorModule

__all__ = ["Hysteresis", "LandDetectorModule", "MulticopterLandDetector"]
