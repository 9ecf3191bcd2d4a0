"""Output parameters: per-channel function/min/max/disarmed/failsafe for each output group
(PX4 ``src/drivers/pwm_out/module.yaml``, ``src/drivers/uavcan/module.yaml``,
``src/lib/mixer_module/motor_params.yaml``), plus the DroneCAN node settings."""

from __future__ import annotations

from fcu.params import ParamDef, param_float, param_int

NUM_CHANNELS = 8
"""Channels per group that have parameters (PX4: 8 for PWM_MAIN / UAVCAN_EC / UAVCAN_SV)."""

FUNCTION_VALUES: tuple[tuple[int, str], ...] = (
    (0, "Disabled"), (1, "Constant Min"), (2, "Constant Max"),
    *((100 + i, f"Motor {i}") for i in range(1, 13)),
    *((200 + i, f"Servo {i}") for i in range(1, 16)),
    *((300 + i, f"Offboard Actuator Set {i}") for i in range(1, 7)),
    (400, "Landing Gear"), (401, "Parachute"),
    (402, "RC Roll"), (403, "RC Pitch"), (404, "RC Throttle"), (405, "RC Yaw"), (406, "RC Flaps"),
    *((406 + i, f"RC AUX {i}") for i in range(1, 7)),
    (420, "Gimbal Roll"), (421, "Gimbal Pitch"), (422, "Gimbal Yaw"), (430, "Gripper"),
    (440, "Landing Gear Wheel"),
)


def _group(prefix: str, label: str, dis: int | None, mn: tuple[int, int, int], mx: tuple[int, int, int],
           fail_max: int, unit: str) -> list[ParamDef]:
    out: list[ParamDef] = []
    for n in range(1, NUM_CHANNELS + 1):
        out.append(param_int(f"{prefix}_FUNC{n}", 0, description=f"{label} {n} output function",
                             values=FUNCTION_VALUES))
        if dis is not None:
            out.append(param_int(f"{prefix}_DIS{n}", dis, min(mn[1], dis), fail_max, unit,
                                 f"{label} {n} disarmed value"))
        out.append(param_int(f"{prefix}_MIN{n}", mn[0], mn[1], mn[2], unit, f"{label} {n} minimum value"))
        out.append(param_int(f"{prefix}_MAX{n}", mx[0], mx[1], mx[2], unit, f"{label} {n} maximum value"))
        out.append(param_int(f"{prefix}_FAIL{n}", -1, -1, fail_max, unit,
                             f"{label} {n} failsafe value (-1: function default)"))
    out.append(param_int(f"{prefix}_REV", 0, 0, 255, description=f"Reverse {label} output range (bitmask)"))
    return out


PARAMS: tuple[ParamDef, ...] = (
    *_group("PWM_MAIN", "PWM main", 1000, (1000, 800, 1400), (2000, 1600, 2200), 2200, "us"),
    param_int("PWM_MAIN_TIM0", 400, -5, 2000, "Hz", "Output protocol/rate of PWM main timer 0",
              values=((-5, "DShot150"), (-4, "DShot300"), (-3, "DShot600"), (-1, "OneShot"),
                      (50, "PWM 50 Hz"), (100, "PWM 100 Hz"), (200, "PWM 200 Hz"), (400, "PWM 400 Hz")),
              reboot_required=True),
    *_group("UAVCAN_EC", "DroneCAN ESC", None, (1, 0, 8191), (8191, 0, 8191), 8191, ""),
    *_group("UAVCAN_SV", "DroneCAN servo", 500, (0, 0, 1000), (1000, 0, 1000), 1000, ""),
    param_int("UAVCAN_ENABLE", 0, 0, 3, description="DroneCAN mode",
              values=((0, "Disabled"), (1, "Sensors Manual Config"), (2, "Sensors Automatic Config"),
                      (3, "Sensors and Actuators (ESCs) Automatic Config")), reboot_required=True),
    param_int("UAVCAN_NODE_ID", 1, 1, 125, description="DroneCAN Node ID", reboot_required=True),
    param_int("UAVCAN_BITRATE", 1000000, 20000, 1000000, "bit/s", "DroneCAN CAN bus bitrate",
              reboot_required=True),
    param_int("COM_MOT_TEST_EN", 1, 0, 1, description="Enable Actuator Testing (MAV_CMD_ACTUATOR_TEST, "
              "MAV_CMD_DO_MOTOR_TEST); PX4 declares it in commander_params"),
    param_float("THR_MDL_FAC", 0.0, 0.0, 1.0, "", "Thrust to motor control signal model parameter"),
)
