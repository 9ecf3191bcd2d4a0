"""Commander: arming, navigation state (modes), failsafe, auto-disarm, vehicle commands.

Module: :class:`fcu.commander.commander.Commander` (``Commander(bus, params)``, "commander",
100 Hz). Parts: ``arm_state``, ``mode_requirements``, ``checks``, ``health_and_arming``,
``user_mode_intention``, ``failsafe``, ``auto_disarm``, ``command_handler``, ``control_mode``,
``home``.
"""

from fcu.commander.commander import Commander, CommanderCore, CommanderInputs, CommanderOutputs

__all__ = ["Commander", "CommanderCore", "CommanderInputs", "CommanderOutputs"]
