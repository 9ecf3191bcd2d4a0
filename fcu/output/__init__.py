"""PX4's output stage: output functions, per-channel limits, NaN → disarmed, arming ramp,
kill/lockdown, termination failsafe values (``src/lib/mixer_module``)."""

from fcu.output.command import OutputCommand
from fcu.output.mixer import ArmState, ChannelConfig, OutputMixer, default_config
from fcu.output.module import OutputModule

__all__ = ["ArmState", "ChannelConfig", "OutputCommand", "OutputMixer", "OutputModule", "default_config"]
