"""Navigation: flight tasks per nav state and the flight_mode_manager module
(:class:`fcu.navigation.flight_mode_manager.FlightModeManager`, ``(bus, params, rate_hz=50.0)``)."""
