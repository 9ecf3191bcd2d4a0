"""AUTO_RTL (PX4 navigator ``rtl.cpp`` / ``rtl_direct.cpp``, RTL_TYPE 0 to home), simplified:
CLIMB to the return altitude at MPC_Z_V_AUTO_UP, RETURN to home at MPC_XY_CRUISE (nose toward
home), DESCEND to RTL_DESCEND_ALT above home at MPC_Z_V_AUTO_DN, LOITER for RTL_LAND_DELAY s
(−1 = stay), LAND as AUTO_LAND.

Return altitude (m above home): RTL_RETURN_ALT; within RTL_MIN_DIST of home with a cone
(RTL_CONE_ANG > 0) only as high as the cone needs (distance / tan(angle)), but at least
2 × NAV_ACC_RAD; within NAV_ACC_RAD of home 2 × distance; then limited to
[current altitude, RTL_RETURN_ALT].
Texts: "RTL: start return at N m (M m above destination)", "RTL: land at destination".
"""

from __future__ import annotations

import math
from enum import Enum

from fcu.msg.commands import Severity
from fcu.msg.offboard import TrajectorySetpoint
from fcu.navigation.tasks.base import NAN, FlightTask, TaskState, approach, home_z
from fcu.navigation.tasks.land import land_speed


class RtlPhase(Enum):
    CLIMB = 1
    RETURN = 2
    DESCEND = 3
    LOITER = 4
    LAND = 5


def return_height(dist_xy_m: float, current_height_m: float, param) -> float:
    """Height above home (m) to return at (PX4 ``RTL::computeReturnAltitude``, multicopter)."""
    max_ret = float(param("RTL_RETURN_ALT"))
    cone = float(param("RTL_CONE_ANG"))
    if cone <= 0.0:
        return max(current_height_m, max_ret)
    acc = float(param("NAV_ACC_RAD"))
    ret = max_ret
    if dist_xy_m <= acc:
        ret = 2.0 * dist_xy_m
    else:
        if dist_xy_m <= float(param("RTL_MIN_DIST")):
            ang = math.radians(min(max(cone, 1.0), 89.0))
            ret = min(dist_xy_m / math.tan(ang), ret)
        ret = max(ret, 2.0 * acc)
    if ret < current_height_m:
        return current_height_m
    return min(ret, max_ret)


class AutoRtl(FlightTask):
    def __init__(self) -> None:
        super().__init__()
        self.phase = RtlPhase.CLIMB
        self._sp = (0.0, 0.0, 0.0)
        self._home = (0.0, 0.0, 0.0)
        self._return_z = 0.0
        self._loiter_z = 0.0
        self._yaw = NAN
        self._last_us = 0
        self._loiter_start_us = 0

    def activate(self, now_us: int, state: TaskState) -> None:
        super().activate(now_us, state)
        lp, h = state.lpos, state.home
        hz = home_z(state)
        self._home = (h.x, h.y, hz) if h is not None and h.valid_lpos else (lp.x, lp.y, hz)
        dist = math.hypot(self._home[0] - lp.x, self._home[1] - lp.y)
        height = return_height(dist, hz - lp.z, state.param)
        self._return_z = hz - height
        self._loiter_z = hz - min(float(state.param("RTL_DESCEND_ALT")), height)
        self._sp = (lp.x, lp.y, lp.z)
        self._yaw = lp.heading
        self._last_us = now_us
        self.phase = RtlPhase.CLIMB
        amsl = (lp.ref_alt - self._return_z) if state.ref_valid else -self._return_z
        self.texts.append(
            (f"RTL: start return at {int(amsl)} m ({int(height)} m above destination)", Severity.INFO)
        )

    def update(self, now_us: int, state: TaskState) -> TrajectorySetpoint:
        p = state.param
        dt = max(0.0, (now_us - self._last_us) * 1e-6)
        self._last_us = now_us
        lp = state.lpos
        sx, sy, sz = self._sp
        hx, hy, hz = self._home
        alt_rad = float(p("NAV_MC_ALT_RAD"))
        vel = (NAN, NAN, NAN)
        if self.phase == RtlPhase.CLIMB:
            sz = approach(sz, self._return_z, float(p("MPC_Z_V_AUTO_UP")) * dt)
            if abs(lp.z - self._return_z) < alt_rad:
                self.phase = RtlPhase.RETURN
        elif self.phase == RtlPhase.RETURN:
            d = math.hypot(hx - sx, hy - sy)
            step = float(p("MPC_XY_CRUISE")) * dt
            if d > 2.0:
                self._yaw = math.atan2(hy - sy, hx - sx)
            if d > step:
                sx, sy = sx + (hx - sx) * step / d, sy + (hy - sy) * step / d
            else:
                sx, sy = hx, hy
            if (sx, sy) == (hx, hy) and math.hypot(hx - lp.x, hy - lp.y) < float(p("NAV_ACC_RAD")):
                self.phase = RtlPhase.DESCEND
        elif self.phase == RtlPhase.DESCEND:
            sz = approach(sz, self._loiter_z, float(p("MPC_Z_V_AUTO_DN")) * dt)
            if abs(lp.z - self._loiter_z) < alt_rad:
                self.phase, self._loiter_start_us = RtlPhase.LOITER, now_us
        elif self.phase == RtlPhase.LOITER:
            delay = float(p("RTL_LAND_DELAY"))
            if delay >= 0 and now_us - self._loiter_start_us >= delay * 1e6:
                self.phase = RtlPhase.LAND
                self.texts.append(("RTL: land at destination", Severity.INFO))
        if self.phase == RtlPhase.LAND:
            self._sp = (hx, hy, lp.z)
            return TrajectorySetpoint(
                timestamp_us=now_us,
                position_ned=(hx, hy, NAN),
                velocity_ned=(NAN, NAN, land_speed(hz - lp.z, p)),
                yaw=self._yaw,
            )
        self._sp = (sx, sy, sz)
        return TrajectorySetpoint(timestamp_us=now_us, position_ned=self._sp, velocity_ned=vel, yaw=self._yaw)
