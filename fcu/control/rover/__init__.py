"""Rover controllers (PX4 rc.rover_apps: rover_differential, rover_ackermann, rover_mecanum)."""
