"""Actuator output drivers chosen by URL (see :mod:`drivers.output.registry`)."""

from drivers.output.base import (
    DriverStats,
    OutputCommand,
    OutputDriver,
    close_all_outputs,
    install_signal_handlers,
)
from drivers.output.registry import OUTPUT_DRIVERS, open_output

__all__ = ["OUTPUT_DRIVERS", "DriverStats", "OutputCommand", "OutputDriver", "close_all_outputs",
           "install_signal_handlers", "open_output"]
