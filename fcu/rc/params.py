"""rc_update parameters (PX4 ``src/modules/rc_update/params.yaml``) and COM_FLTMODE1..6.

COM_RC_IN_MODE, COM_RC_LOSS_T and COM_RC_STICK_OV belong to the commander
(``fcu/commander/params.py``) and are only read here.

RCn_DZ: PX4 removed these in PR #25502 (Aug 2025, "remove 1% deadzone for RC channels 1-8");
they are declared with their last PX4 definition (10 µs on channels 1-8, 0 on 9-18, as in
v1.14-v1.16). Set them to 0 to match PX4 main.
"""

from __future__ import annotations

from fcu.params import ParamDef, param_bool, param_float, param_int

_CHANNEL_VALUES = ((0, "Unassigned"),) + tuple((i, f"Channel {i}") for i in range(1, 19))
_FLTMODE_VALUES = ((-1, "Unassigned"), (0, "Manual"), (1, "Altitude"), (2, "Position"), (3, "Mission"),
                   (4, "Hold"), (5, "Return"), (6, "Acro"), (7, "Offboard"), (8, "Stabilized"),
                   (10, "Takeoff"), (11, "Land"), (12, "Follow Me"), (13, "Precision Land"))


def _channel_params(n: int) -> tuple[ParamDef, ...]:
    return (
        param_float(f"RC{n}_MIN", 1000.0, 800.0, 1500.0, "us", f"RC channel {n} minimum"),
        param_float(f"RC{n}_TRIM", 1500.0, 800.0, 2200.0, "us", f"RC channel {n} trim"),
        param_float(f"RC{n}_MAX", 2000.0, 1500.0, 2200.0, "us", f"RC channel {n} maximum"),
        param_int(f"RC{n}_REV", 1, -1, 1, "", f"RC channel {n} reverse",
                  values=((-1, "Reverse"), (1, "Normal"))),
        param_float(f"RC{n}_DZ", 10.0 if n <= 8 else 0.0, 0.0, 100.0, "us", f"RC channel {n} dead zone"),
    )


def _map(name: str, text: str) -> ParamDef:
    return param_int(name, 0, 0, 18, "", text, values=_CHANNEL_VALUES)


def _threshold(name: str, text: str) -> ParamDef:
    return param_float(name, 0.75, -1.0, 1.0, "", text)


PARAMS: tuple[ParamDef, ...] = (
    *(p for n in range(1, 19) for p in _channel_params(n)),
    param_int("RC_CHAN_CNT", 0, 0, 18, "", "RC channel count (set by RC calibration)"),
    _map("RC_MAP_ROLL", "Roll control channel mapping"),
    _map("RC_MAP_PITCH", "Pitch control channel mapping"),
    _map("RC_MAP_YAW", "Yaw control channel mapping"),
    _map("RC_MAP_THROTTLE", "Throttle control channel mapping"),
    _map("RC_MAP_FAILSAFE", "Failsafe channel mapping (0: throttle channel)"),
    _map("RC_MAP_FLTMODE", "Single channel flight mode selection"),
    _map("RC_MAP_RETURN_SW", "Return switch channel"),
    _map("RC_MAP_LOITER_SW", "Loiter switch channel"),
    _map("RC_MAP_OFFB_SW", "Offboard switch channel"),
    _map("RC_MAP_KILL_SW", "Emergency Kill switch channel"),
    _map("RC_MAP_ARM_SW", "Arm switch channel"),
    _map("RC_MAP_TRANS_SW", "VTOL transition switch channel mapping"),
    _map("RC_MAP_GEAR_SW", "Landing gear switch channel"),
    _map("RC_MAP_FLAPS", "Flaps channel"),
    *(_map(f"RC_MAP_AUX{i}", f"AUX{i} Passthrough RC channel") for i in range(1, 7)),
    param_int("RC_FAILS_THR", 0, 0, 2200, "us", "Failsafe channel PWM threshold"),
    _threshold("RC_RETURN_TH", "Threshold for selecting return to launch mode"),
    _threshold("RC_LOITER_TH", "Threshold for selecting loiter mode"),
    _threshold("RC_OFFB_TH", "Threshold for selecting offboard mode"),
    _threshold("RC_KILLSWITCH_TH", "Threshold for the kill switch"),
    _threshold("RC_ARMSWITCH_TH", "Threshold for the arm switch"),
    _threshold("RC_TRANS_TH", "Threshold for the VTOL transition switch"),
    _threshold("RC_GEAR_TH", "Threshold for the landing gear switch"),
    *(param_int(f"COM_FLTMODE{i}", -1, -1, 13, "", f"Mode slot {i}", values=_FLTMODE_VALUES)
      for i in range(1, 7)),
    param_bool("MAN_ARM_GESTURE", True, "Enable arm/disarm stick gesture"),
)
