"""AUTO_TAKEOFF (PX4 navigator ``takeoff.cpp`` + ``FlightTaskAuto``).

Target altitude: NAV_TAKEOFF param7 (m AMSL) when finite, but at least MIS_TAKEOFF_ALT above the
current altitude ("Using minimum takeoff altitude: X m"); without param7 the minimum is used
(INFO text); never below the current altitude ("Already higher than takeoff altitude"). The
setpoint climbs at MPC_TKO_SPEED from the entry position, never more than max(0.5 m, 0.5 s ×
MPC_TKO_SPEED) ahead of the vehicle (the position controller's smooth takeoff holds the vehicle on
the ground at first; PX4's trajectory generator starts from the vehicle state likewise);
``finished`` once within NAV_MC_ALT_RAD of the target — the commander then switches to Hold (PX4:
``mission_result.finished`` → ``Commander::checkForMissionUpdate``).
"""

from __future__ import annotations

import math

from fcu.msg.commands import Severity
from fcu.msg.offboard import TrajectorySetpoint
from fcu.navigation.tasks.base import NAN, FlightTask, TaskState, approach


class AutoTakeoff(FlightTask):
    def __init__(self) -> None:
        super().__init__()
        self.requested_alt_amsl = NAN
        self.target_z = 0.0
        self._xy = (0.0, 0.0)
        self._z_sp = 0.0
        self._yaw = NAN
        self._last_us = 0

    def activate(self, now_us: int, state: TaskState) -> None:
        super().activate(now_us, state)
        lp, p = state.lpos, state.param
        self._xy, self._z_sp, self._yaw, self._last_us = (lp.x, lp.y), lp.z, lp.heading, now_us
        min_alt = float(p("MIS_TAKEOFF_ALT"))
        min_z = lp.z - min_alt
        home_ok = state.home is not None and state.home.valid_alt
        if math.isfinite(self.requested_alt_amsl) and home_ok:
            z = -(self.requested_alt_amsl - lp.ref_alt)
            if z > min_z:
                if z > min_z + 0.1:
                    self.texts.append((f"Using minimum takeoff altitude: {min_alt:.2f} m", Severity.CRITICAL))
                z = min_z
        else:
            z = min_z
            self.texts.append((f"Using minimum takeoff altitude: {min_alt:.2f} m", Severity.INFO))
        if z > lp.z:
            z = lp.z
            self.texts.append(("Already higher than takeoff altitude", Severity.CRITICAL))
        self.target_z = z
        self.requested_alt_amsl = NAN

    def handover(self) -> tuple[float, float, float] | None:
        return (self._xy[0], self._xy[1], self.target_z) if self.finished else None

    def update(self, now_us: int, state: TaskState) -> TrajectorySetpoint:
        dt = max(0.0, (now_us - self._last_us) * 1e-6)
        self._last_us = now_us
        speed = float(state.param("MPC_TKO_SPEED"))
        self._z_sp = approach(self._z_sp, self.target_z, speed * dt)
        lead = max(0.5, 0.5 * speed)
        self._z_sp = max(self._z_sp, state.lpos.z - lead)
        climbing = self._z_sp > self.target_z
        if abs(state.lpos.z - self.target_z) < float(state.param("NAV_MC_ALT_RAD")):
            self.finished = True
        return TrajectorySetpoint(
            timestamp_us=now_us,
            position_ned=(self._xy[0], self._xy[1], self._z_sp),
            velocity_ned=(NAN, NAN, -speed if climbing else 0.0),
            yaw=self._yaw,
        )
