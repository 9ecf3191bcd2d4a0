"""The world around the autopilot: clocks, vehicle dynamics, sensors, the run loop."""
