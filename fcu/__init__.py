"""The autopilot: PX4's modules in Python. Nothing here touches hardware or the wall clock."""
