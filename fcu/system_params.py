"""System-wide parameters that belong to no single module."""

from fcu.params import param_bool, param_int

PARAMS = (
    param_int("SYS_AUTOSTART", 4001, 0, 9999999, description="Airframe (PX4 autostart ID)",
              reboot_required=True),
    param_int("SYS_HITL", 0, -1, 2, description="Hardware-in-the-loop mode", reboot_required=True),
    param_int("IMU_GYRO_RATEMAX", 400, 100, 2000, "Hz", "Rate loop (gyro publication) rate",
              values=((100, "100 Hz"), (250, "250 Hz"), (400, "400 Hz"), (800, "800 Hz"),
                      (1000, "1000 Hz"), (2000, "2000 Hz")), reboot_required=True),
    param_int("IMU_INTEG_RATE", 200, 100, 400, "Hz", "Attitude estimate (IMU integration) rate",
              values=((100, "100 Hz"), (200, "200 Hz"), (250, "250 Hz"), (400, "400 Hz")),
              reboot_required=True),
    param_bool("EMU_DOC_STRICT", False, "Enforce and report the Offboard doc's rules"),
    param_int("EMU_SEED", 0, 0, 2**31 - 1, description="Random seed of the simulation"),
    param_bool("SYS_FAILURE_EN", False, "Enable failure injection"),
)
