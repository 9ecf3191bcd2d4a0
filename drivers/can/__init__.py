"""DroneCAN over python-can: ESC RawCommand / servo ArrayCommand out, esc.Status in."""
