"""ORBIT (PX4 ``flight_mode_manager/tasks/Orbit/FlightTaskOrbit.cpp``, newest version).

Entered with MAV_CMD_DO_ORBIT (or the Orbit standard mode). On activation: radius 1 m, 1 m/s
clockwise, centre at the current position, yaw behaviour MC_ORBIT_YAW_MOD. A DO_ORBIT
(:meth:`Orbit.apply_command`) then sets, each only when finite: param1 radius (m; the sign is the
direction, > 0 clockwise), param2 tangential speed (m/s), param3 ORBIT_YAW_BEHAVIOUR, param5/6
centre lat/lon (deg), param7 altitude (m AMSL). Radius is clipped to [1, MC_ORBIT_RAD_MAX] and
speed to ±10 m/s, and the speed is lowered to √(2 m/s² · r) when v²/r would exceed 2 m/s²
(``_sanitizeParams``: a small radius matters more than a high speed).

Off the circle (radial error ≥ 1 m or height error ≥ NAV_MC_ALT_RAD) the task flies straight to
the closest circle point at MPC_XY_CRUISE, nose toward the centre. On the circle: horizontal
velocity = tangent · v + (r − d) · radial unit, acceleration −radial · v²/r (position free), the
altitude held at the centre's; yaw per behaviour — 0 front to centre (yawspeed v/r), 1 initial
heading, 2 uncontrolled, 3 front tangent to the circle (yawspeed v/r), 4 as the altitude task
(held) — slewed at MPC_YAWRAUTO_MAX. Each update publishes ``orbit_status`` (radius signed,
centre lat/lon, altitude AMSL of the setpoint) for ORBIT_EXECUTION_STATUS.
"""

from __future__ import annotations

import math

from fcu.geo import MapProjection
from fcu.msg.mission import OrbitStatus
from fcu.msg.offboard import TrajectorySetpoint
from fcu.navigation.tasks.base import NAN, FlightTask, TaskState, approach

RADIUS_MIN = 1.0
VELOCITY_MAX = 10.0
ACCELERATION_MAX = 2.0
HORIZONTAL_ACCEPTANCE_RADIUS = 1.0

YAW_FRONT_TO_CENTER, YAW_HOLD_INITIAL, YAW_UNCONTROLLED, YAW_FRONT_TANGENT, YAW_RC = 0, 1, 2, 3, 4


def _wrap_pi(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def sanitize(radius: float, velocity: float, radius_max: float) -> tuple[float, float]:
    """PX4 ``FlightTaskOrbit::_sanitizeParams``: a feasible (radius m, signed velocity m/s)."""
    radius = min(max(radius, RADIUS_MIN), max(radius_max, RADIUS_MIN))
    velocity = min(max(velocity, -VELOCITY_MAX), VELOCITY_MAX)
    if velocity * velocity >= ACCELERATION_MAX * radius:
        velocity = math.copysign(math.sqrt(ACCELERATION_MAX * radius), velocity)
    return radius, velocity


class Orbit(FlightTask):
    """The orbit task; ``status`` is the latest ``orbit_status`` (None before the first update
    or without a global reference)."""

    def __init__(self) -> None:
        super().__init__()
        self.radius = RADIUS_MIN
        self.velocity = 1.0
        self.center = (0.0, 0.0, 0.0)
        self.yaw_behaviour = YAW_FRONT_TO_CENTER
        self.in_approach = True
        self.status: OrbitStatus | None = None
        self._initial_heading = 0.0
        self._yaw_sp = NAN
        self._sp = (0.0, 0.0, 0.0)
        self._last_us = 0
        self._radius_max = 1000.0
        self._ref: tuple[float, float, float] | None = None

    def activate(self, now_us: int, state: TaskState) -> None:
        super().activate(now_us, state)
        lp = state.lpos
        self._radius_max = float(state.param("MC_ORBIT_RAD_MAX"))
        self.radius, self.velocity = sanitize(RADIUS_MIN, 1.0, self._radius_max)
        self.center = (lp.x, lp.y, lp.z)
        self.yaw_behaviour = int(state.param("MC_ORBIT_YAW_MOD"))
        self._initial_heading = self._yaw_sp = lp.heading
        self._sp = (lp.x, lp.y, lp.z)
        self._last_us = now_us
        self.in_approach = True
        self._ref = (lp.ref_lat, lp.ref_lon, lp.ref_alt) if lp.xy_global and lp.z_global else None

    def apply_command(self, params: tuple[float, ...], state: TaskState) -> bool:
        """DO_ORBIT param1..7 (see the module text); False when a centre or altitude was given
        without a global reference (PX4 then reports the command as failed to apply)."""
        p1, p2, p3, _p4, p5, p6, p7 = params
        ok = True
        clockwise = self.velocity > 0
        radius, speed = self.radius, abs(self.velocity)
        if math.isfinite(p1):
            clockwise, radius = p1 > 0, abs(p1)
        if math.isfinite(p2):
            speed = p2
        self.radius, self.velocity = sanitize(radius, speed if clockwise else -speed, self._radius_max)
        if math.isfinite(p3) and 0 <= p3 <= YAW_RC:
            self.yaw_behaviour = int(p3)
        self._initial_heading = state.lpos.heading
        cx, cy, cz = self.center
        if math.isfinite(p5) and math.isfinite(p6):
            if self._ref is not None:
                cx, cy = MapProjection(self._ref[0], self._ref[1]).project(p5, p6)
            else:
                ok = False
        if math.isfinite(p7):
            if self._ref is not None:
                cz = self._ref[2] - p7
            else:
                ok = False
        self.center = (cx, cy, cz)
        if not self._on_circle(state):
            self.in_approach = True
            lp = state.lpos
            self._sp = (lp.x, lp.y, lp.z)
        return ok

    def _on_circle(self, state: TaskState) -> bool:
        lp = state.lpos
        d = math.hypot(lp.x - self.center[0], lp.y - self.center[1])
        return abs(d - self.radius) < HORIZONTAL_ACCEPTANCE_RADIUS and \
            abs(lp.z - self.center[2]) < float(state.param("NAV_MC_ALT_RAD"))

    def update(self, now_us: int, state: TaskState) -> TrajectorySetpoint:
        dt = max(0.0, min(0.1, (now_us - self._last_us) * 1e-6))
        self._last_us = now_us
        lp, p = state.lpos, state.param
        on = self._on_circle(state)
        if on and self.in_approach:
            self.in_approach = False
        elif not on and not self.in_approach:
            self.in_approach = True
            self._sp = (lp.x, lp.y, lp.z)
        cx, cy, cz = self.center
        rx, ry = lp.x - cx, lp.y - cy
        d = math.hypot(rx, ry)
        ux, uy = (rx / d, ry / d) if d > 1e-6 else (0.0, 0.0)
        yawspeed = NAN
        if self.in_approach:
            tx, ty = lp.x - ux * (d - self.radius), lp.y - uy * (d - self.radius)
            sx, sy, sz = self._sp
            step = float(p("MPC_XY_CRUISE")) * dt
            e = math.hypot(tx - sx, ty - sy)
            sx, sy = (sx + (tx - sx) * step / e, sy + (ty - sy) * step / e) if e > step else (tx, ty)
            vz = float(p("MPC_Z_V_AUTO_UP") if cz < sz else p("MPC_Z_V_AUTO_DN"))
            self._sp = (sx, sy, approach(sz, cz, vz * dt))
            target_yaw = math.atan2(-ry, -rx) if d > 1e-6 else self._yaw_sp
            sp = TrajectorySetpoint(timestamp_us=now_us, position_ned=self._sp)
        else:
            v, r = self.velocity, self.radius
            vx, vy = -uy * v + (r - d) * ux, ux * v + (r - d) * uy
            a = v * v / r
            self._sp = (lp.x, lp.y, cz)
            sp = TrajectorySetpoint(timestamp_us=now_us, position_ned=(NAN, NAN, cz),
                                    velocity_ned=(vx, vy, 0.0), acceleration_ned=(-ux * a, -uy * a, NAN))
            b = self.yaw_behaviour
            if b == YAW_HOLD_INITIAL:
                target_yaw = self._initial_heading
            elif b == YAW_UNCONTROLLED:
                target_yaw = NAN
            elif b == YAW_FRONT_TANGENT:
                s = 1.0 if v > 0 else -1.0
                target_yaw, yawspeed = math.atan2(s * rx, -s * ry), v / r
            elif b == YAW_RC:
                target_yaw = self._yaw_sp
            else:
                target_yaw, yawspeed = math.atan2(-ry, -rx), v / r
        if math.isfinite(target_yaw):
            cur = self._yaw_sp if math.isfinite(self._yaw_sp) else lp.heading
            step = math.radians(float(p("MPC_YAWRAUTO_MAX"))) * dt
            err = _wrap_pi(target_yaw - cur)
            self._yaw_sp = _wrap_pi(cur + max(-step, min(step, err)))
        else:
            self._yaw_sp = NAN
        sp.yaw, sp.yawspeed = self._yaw_sp, yawspeed
        self._publish_status(now_us)
        return sp

    def _publish_status(self, now_us: int) -> None:
        if self._ref is None:
            self.status = None
            return
        lat, lon = MapProjection(self._ref[0], self._ref[1]).reproject(self.center[0], self.center[1])
        self.status = OrbitStatus(
            timestamp_us=now_us, radius=math.copysign(self.radius, self.velocity or 1.0),
            frame=0, x=lat, y=lon, z=self._ref[2] - self._sp[2], yaw_behaviour=self.yaw_behaviour)
