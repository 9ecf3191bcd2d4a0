"""Fixed-wing takeoff helpers of fw_pos_control (PX4 v1.15 ``runway_takeoff/RunwayTakeoff`` and
``launchdetection/LaunchDetector``): pure state machines, times in µs, angles in rad."""

from __future__ import annotations

import math
from enum import IntEnum


class RunwayTakeoffState(IntEnum):
    """PX4 ``RunwayTakeoffState``."""

    THROTTLE_RAMP = 0
    CLAMPED_TO_RUNWAY = 1
    CLIMBOUT = 2
    FLY = 3


def _interpolate(start: float, end: float, start_us: int, duration_s: float, now_us: int) -> float:
    k = (now_us - start_us) * 1e-6 / duration_s if duration_s > 0.0 else 1.0
    k = 0.0 if k < 0.0 else (1.0 if k > 1.0 else k)
    return k * end + (1.0 - k) * start


class RunwayTakeoff:
    """Runway takeoff (RWTO_*): throttle ramp over RWTO_RAMP_TIME, ground roll clamped to the
    runway at pitch RWTO_PSP until the rotation airspeed (RWTO_ROT_AIRSPD, else 0.9 × takeoff
    airspeed), climb-out with the pitch limits ramped in over RWTO_ROT_TIME, then FLY above the
    clearance altitude. Set the RWTO_* values as attributes (PX4 names lower-cased)."""

    def __init__(self) -> None:
        self.rwto_max_thr = 1.0
        self.rwto_psp_deg = 0.0
        self.rwto_ramp_time = 2.0
        self.rwto_rot_airspd = -1.0
        self.rwto_rot_time = 1.0
        self.state = RunwayTakeoffState.THROTTLE_RAMP
        self.initialized = False
        self.initial_yaw = 0.0
        self.start_pos_ne = (0.0, 0.0)
        self.time_initialized_us = 0
        self.takeoff_time_us = 0
        self.texts: list[str] = []
        """Event texts PX4 sends on state changes, collected for the module to publish."""

    def init(self, now_us: int, yaw: float, start_pos_ne: tuple[float, float]) -> None:
        self.initial_yaw = yaw
        self.start_pos_ne = start_pos_ne
        self.state = RunwayTakeoffState.THROTTLE_RAMP
        self.initialized = True
        self.time_initialized_us = now_us
        self.takeoff_time_us = 0

    def reset(self) -> None:
        self.initialized = False
        self.state = RunwayTakeoffState.THROTTLE_RAMP
        self.takeoff_time_us = 0

    def force_fly(self) -> None:
        self.state = RunwayTakeoffState.FLY

    def update(self, now_us: int, takeoff_airspeed: float, calibrated_airspeed: float,
               height_m: float, clearance_height_m: float) -> None:
        """Advance the state: heights are above the takeoff point (m), airspeeds CAS m/s."""
        s = self.state
        if s == RunwayTakeoffState.THROTTLE_RAMP:
            if (now_us - self.time_initialized_us) > self.rwto_ramp_time * 1e6:
                self.state = RunwayTakeoffState.CLAMPED_TO_RUNWAY
        elif s == RunwayTakeoffState.CLAMPED_TO_RUNWAY:
            rot = (min(self.rwto_rot_airspd, takeoff_airspeed) if self.rwto_rot_airspd > 1e-6
                   else 0.9 * takeoff_airspeed)
            if calibrated_airspeed > rot:
                self.takeoff_time_us = now_us
                self.state = RunwayTakeoffState.CLIMBOUT
                self.texts.append("Takeoff airspeed reached, climbout")
        elif s == RunwayTakeoffState.CLIMBOUT and height_m > clearance_height_m:
            self.state = RunwayTakeoffState.FLY
            self.texts.append("Reached clearance altitude")

    def control_yaw(self) -> bool:
        """Steer with the wheel/rudder (yaw) until the climb-out starts."""
        return self.state < RunwayTakeoffState.CLIMBOUT

    def roll(self, navigation_roll: float) -> float:
        return 0.0 if self.state < RunwayTakeoffState.CLIMBOUT else navigation_roll

    def yaw(self, navigation_yaw: float) -> float:
        return self.initial_yaw if self.state < RunwayTakeoffState.CLIMBOUT else navigation_yaw

    def pitch(self, tecs_pitch: float) -> float:
        if self.state <= RunwayTakeoffState.CLAMPED_TO_RUNWAY:
            return math.radians(self.rwto_psp_deg)
        return tecs_pitch

    def throttle(self, idle: float, tecs_throttle: float, now_us: int) -> float:
        s = self.state
        if s == RunwayTakeoffState.THROTTLE_RAMP:
            return _interpolate(idle, self.rwto_max_thr, self.time_initialized_us, self.rwto_ramp_time,
                                now_us)
        if s in (RunwayTakeoffState.CLAMPED_TO_RUNWAY, RunwayTakeoffState.CLIMBOUT):
            return self.rwto_max_thr
        return tecs_throttle

    def min_pitch(self, climbout_min: float, normal_min: float, now_us: int) -> float:
        taxi = math.radians(self.rwto_psp_deg - 0.01)
        if self.state < RunwayTakeoffState.CLIMBOUT:
            return taxi
        if self.state < RunwayTakeoffState.FLY:
            return _interpolate(taxi, climbout_min, self.takeoff_time_us, self.rwto_rot_time, now_us)
        return normal_min

    def max_pitch(self, normal_max: float, now_us: int) -> float:
        taxi = math.radians(self.rwto_psp_deg + 0.01)
        if self.state < RunwayTakeoffState.CLIMBOUT:
            return taxi
        if self.state < RunwayTakeoffState.FLY:
            return _interpolate(taxi, normal_max, self.takeoff_time_us, self.rwto_rot_time, now_us)
        return normal_max

    def reset_integrators(self) -> bool:
        return self.state < RunwayTakeoffState.CLIMBOUT


STATE_WAITING_FOR_LAUNCH = 0
STATE_LAUNCH_DETECTED_DISABLED_MOTOR = 1
STATE_FLYING = 2
"""PX4 ``launch_detection_status.launch_detection_state``."""

LAUNCH_INFO_DELAY_S = 4.0


class LaunchDetector:
    """Hand/catapult launch detection (FW_LAUN_*): body-x acceleration above FW_LAUN_AC_THLD
    (m/s²) for longer than FW_LAUN_AC_T (s) → launched; the motor stays at idle for
    FW_LAUN_MOT_DEL (s), then FLYING."""

    def __init__(self) -> None:
        self.ac_thld = 30.0
        self.ac_t = 0.05
        self.mot_del = 0.0
        self.state = STATE_WAITING_FOR_LAUNCH
        self._accel_s = 0.0
        self._motor_s = 0.0
        self._info_s = 0.0
        self.texts: list[str] = []

    def reset(self) -> None:
        self._info_s = self._accel_s = self._motor_s = 0.0
        self.state = STATE_WAITING_FOR_LAUNCH

    def force_fly(self) -> None:
        self.state = STATE_FLYING

    def update(self, dt_s: float, accel_x: float) -> None:
        if self.state == STATE_WAITING_FOR_LAUNCH:
            self._info_s += dt_s
            if self._info_s >= LAUNCH_INFO_DELAY_S:
                self.texts.append("Launch detection running")
                self._info_s = 0.0
            if accel_x > self.ac_thld:
                self._accel_s += dt_s
                if self._accel_s > self.ac_t:
                    if self.mot_del > 0.0:
                        self.state = STATE_LAUNCH_DETECTED_DISABLED_MOTOR
                        self.texts.append(f"Launch detected: enablecontrol, waiting {self.mot_del:.1f}s "
                                          "until full throttle")
                    else:
                        self.state = STATE_FLYING
                        self.texts.append("Launch detected: enable motors (no motor delay)")
            else:
                self._accel_s = 0.0
        elif self.state == STATE_LAUNCH_DETECTED_DISABLED_MOTOR:
            self._motor_s += dt_s
            if self._motor_s > self.mot_del:
                self.texts.append("Launch detected: enable motors")
                self.state = STATE_FLYING
