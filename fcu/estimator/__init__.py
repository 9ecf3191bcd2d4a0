"""estimator: ground truth from hil/ with noise, validity flags and fault injection (ekf2)."""

from fcu.estimator.estimator import FAULT_KINDS, Estimator
from fcu.estimator.module import EstimatorModule

__all__ = ["FAULT_KINDS", "Estimator", "EstimatorModule"]
