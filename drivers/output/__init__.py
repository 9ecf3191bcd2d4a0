"""Actuator output drivers chosen by URL (see :mod:`drivers.output.registry`)."""

from drivers.output.base import (
    DriverStats,
    OutputCommand,
    OutputDriver,
    close_all_outputs,
)
from drivers.output.registry import OUTPUT_DRIVERS, open_output
from drivers.output.signals import SignalExit, install_signal_handlers

__all__ = ["OUTPUT_DRIVERS", "DriverStats", "OutputCommand", "OutputDriver", "close_all_outputs",
           "SignalExit", "install_signal_handlers", "open_output"]
