"""Manual control: RC calibration/mapping (rc_update), source selection (manual_control),
MAVLink joystick conversion. Pure classes plus thin modules in :mod:`fcu.rc.modules`."""
