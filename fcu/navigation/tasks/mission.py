"""AUTO_MISSION (PX4 navigator ``mission.cpp`` / ``mission_base.cpp`` / ``mission_block.cpp``,
multicopter), flying the stored mission item by item.

Item handling (``is_mission_item_reached`` and the item setup of ``MissionBlock``):

* NAV_TAKEOFF: climb vertically (MPC_TKO_SPEED) to the item altitude, at least MIS_TAKEOFF_ALT
  above home; reached within NAV_MC_ALT_RAD.
* NAV_WAYPOINT, NAV_LOITER_TIME, NAV_LOITER_UNLIM, NAV_LOITER_TO_ALT: fly to the point
  (MPC_XY_CRUISE or a DO_CHANGE_SPEED, MPC_Z_V_AUTO_UP/DN), nose toward it; reached within the
  item's acceptance radius (param2 > 0, else NAV_ACC_RAD) and NAV_MC_ALT_RAD, then the hold time
  (waypoint param1, loiter time param1); LOITER_UNLIM is never left.
* NAV_LAND: fly to the point at the current altitude, then descend (MPC_Z_V_AUTO_DN to
  MPC_LAND_ALT1, MPC_LAND_SPEED below MPC_LAND_ALT2); reached when the land detector lands.
* NAV_DELAY: hold param1 s where it is.
* NAV_RETURN_TO_LAUNCH: the navigator asks the commander for Return (an internal
  VEHICLE_CMD_NAV_RETURN_TO_LAUNCH, PX4 ``issue_command``); the mission is then complete.
* DO_JUMP: resolved when the next item is chosen (PX4 ``getNonJumpItem``): while the jump's
  count is below its repeat count the count increases and the target is taken, else the item
  after it; at most 10 jumps in a row; a target outside the mission ends the mission. A DO_JUMP is
  never the current item and never "reached".
* DO_CHANGE_SPEED: param2 > 0 sets the cruise speed (m/s), otherwise the default again.
* DO_SET_HOME: issued to the commander (param1 = 1: here, else the item's position).
* other DO_ commands the feasibility check lets through: reached at once, no action.

A waypoint while landed is preceded by a vertical takeoff to its altitude (PX4's mission takeoff
work item). After the last item: "Mission finished, landed" / "Mission finished, loitering",
``finished`` (the commander switches to Hold in the air) and the jump counters reset. A
mission entered again after it was completed while landed restarts at item 0. Entering Mission
again after a pause (Hold) continues with the current item from where the vehicle is.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from fcu.geo import MapProjection
from fcu.mission.items import (
    CMD_NAV_LAND,
    CMD_NAV_LOITER_TIME,
    CMD_NAV_LOITER_UNLIM,
    CMD_NAV_RETURN_TO_LAUNCH,
    CMD_NAV_TAKEOFF,
    CMD_NAV_WAYPOINT,
    FRAME_MISSION,
    StoredItem,
)
from fcu.msg.commands import Severity
from fcu.msg.offboard import TrajectorySetpoint
from fcu.navigation.mission_feasibility import (
    CMD_DO_CHANGE_SPEED,
    CMD_DO_SET_HOME,
    CMD_NAV_DELAY,
    POSITION_COMMANDS,
)
from fcu.navigation.mission_jumps import MissionSequence, resolve_jumps
from fcu.navigation.tasks.base import NAN, FlightTask, TaskState, approach, home_z
from fcu.navigation.tasks.land import land_speed

TAKEOFF, GOTO, HOLD, LAND, WAIT, END = "takeoff", "goto", "hold", "land", "wait", "end"


class AutoMission(FlightTask, MissionSequence):
    """The mission task. The flight mode manager loads plans with :meth:`load` and moves the
    current item with :meth:`set_current`; progress is in ``current``, ``reached``,
    ``started``, ``complete``; ``commands`` collects (command, params) the navigator issues to
    the commander (Return, set home)."""

    def __init__(self) -> None:
        super().__init__()
        self._init_sequence()
        self._cruise = NAN
        self._phase = END
        self._item: StoredItem | None = None
        self._target = (0.0, 0.0, 0.0)
        self._sp = (0.0, 0.0, 0.0)
        self._yaw = NAN
        self._hold_us = 0
        self._hold_start_us = -1
        self._last_us = 0

    # --- plan ----------------------------------------------------------------------------
    def load(self, items: Sequence[StoredItem], mission_id: int, current_seq: int) -> None:
        """A new mission: start at ``current_seq`` with fresh jump counters (and the default cruise)."""
        super().load(items, mission_id, current_seq)
        self._cruise = NAN

    # --- life cycle ----------------------------------------------------------------------
    def activate(self, now_us: int, state: TaskState) -> None:
        super().activate(now_us, state)
        lp = state.lpos
        self._sp = (lp.x, lp.y, lp.z)
        self._yaw = lp.heading
        self._last_us = now_us
        if self.complete and state.landed:
            self.current, self.reached, self.complete = 0, -1, False
            self._jumps = [0] * len(self.items)
        self.started = True
        self._entered = False

    def update(self, now_us: int, state: TaskState) -> TrajectorySetpoint:
        dt = max(0.0, min(0.1, (now_us - self._last_us) * 1e-6))
        self._last_us = now_us
        if not self._entered:
            self._entered = True
            if self.complete or not self.items:
                self._phase = END
            else:
                self._enter(self.current, now_us, state)
        elif self._phase in (GOTO, TAKEOFF, HOLD, LAND, WAIT) and self._item_done(now_us, state):
            self._advance(now_us, state)
        return self._setpoint(now_us, dt, state)

    # --- items ---------------------------------------------------------------------------
    def _enter(self, idx: int, now_us: int, state: TaskState) -> None:
        resolved = resolve_jumps(self.items, self._jumps, idx)
        if resolved is None:
            self._finish(state)
            return
        self.current = resolved
        it = self._item = self.items[resolved]
        lp, p = state.lpos, state.param
        self._hold_start_us = -1
        self._hold_us = 0
        cmd = it.nav_cmd
        if cmd in POSITION_COMMANDS:
            tx, ty, tz = self._local(it, state)
            if cmd == CMD_NAV_TAKEOFF:
                tx, ty = lp.x, lp.y
            if cmd in (CMD_NAV_TAKEOFF,) or state.landed and cmd != CMD_NAV_LAND:
                min_z = home_z(state) - float(p("MIS_TAKEOFF_ALT"))
                self._takeoff_z = min(tz, min_z) if math.isfinite(tz) else min_z
                self._phase = TAKEOFF
            else:
                self._phase = GOTO
            if cmd == CMD_NAV_LAND:
                tz = lp.z
            self._target = (tx, ty, tz)
            if cmd == CMD_NAV_WAYPOINT:
                self._hold_us = int(max(0.0, it.params[0]) * 1e6)
            elif cmd == CMD_NAV_LOITER_TIME:
                self._hold_us = int(max(0.0, it.params[0]) * 1e6)
            return
        if self._phase == END:
            self._target = (lp.x, lp.y, lp.z)
        if cmd == CMD_NAV_DELAY:
            self._phase, self._hold_us = WAIT, int(max(0.0, it.params[0]) * 1e6)
            self._hold_start_us = now_us
            return
        if cmd == CMD_DO_CHANGE_SPEED:
            speed = it.params[1]
            self._cruise = speed if math.isfinite(speed) and speed > 0 else NAN
        elif cmd == CMD_DO_SET_HOME:
            x, y, z = (it.params[4], it.params[5], it.params[6]) if it.frame == FRAME_MISSION else \
                (it.lat, it.lon, it.altitude)
            self.commands.append((CMD_DO_SET_HOME, (it.params[0], NAN, NAN, NAN, x, y, z)))
        self._phase = WAIT
        self._hold_us = 0
        self._hold_start_us = now_us

    def _local(self, it: StoredItem, state: TaskState) -> tuple[float, float, float]:
        lp = state.lpos
        x, y = MapProjection(lp.ref_lat, lp.ref_lon).project(it.lat, it.lon)
        home = state.home
        if it.altitude_is_relative:
            alt = it.altitude + (home.alt if home is not None and home.valid_alt else lp.ref_alt)
        else:
            alt = it.altitude
        return x, y, -(alt - lp.ref_alt)

    def _item_done(self, now_us: int, state: TaskState) -> bool:
        it, lp, p = self._item, state.lpos, state.param
        if it is None:
            return False
        alt_rad = float(p("NAV_MC_ALT_RAD"))
        if self._phase == TAKEOFF:
            if abs(lp.z - self._takeoff_z) >= alt_rad:
                return False
            if it.nav_cmd == CMD_NAV_TAKEOFF:
                return True
            self._phase = GOTO
            return False
        if self._phase == GOTO:
            tx, ty, tz = self._target
            acc = it.params[1] if it.nav_cmd == CMD_NAV_WAYPOINT and it.params[1] > 0 else \
                float(p("NAV_ACC_RAD"))
            if math.hypot(tx - lp.x, ty - lp.y) > acc or abs(tz - lp.z) > alt_rad:
                return False
            if it.nav_cmd == CMD_NAV_LAND:
                self._phase = LAND
                return False
            if it.nav_cmd == CMD_NAV_LOITER_UNLIM:
                self._phase = HOLD
                self._hold_us = -1
                return False
            self._phase, self._hold_start_us = HOLD, now_us
        if self._phase == LAND:
            return state.landed
        if self._phase in (HOLD, WAIT):
            if self._hold_us < 0:
                return False
            return now_us - self._hold_start_us >= self._hold_us
        return False

    def _advance(self, now_us: int, state: TaskState) -> None:
        self.reached = self.current
        if self._item is not None and self._item.nav_cmd == CMD_NAV_RETURN_TO_LAUNCH:
            self.commands.append((CMD_NAV_RETURN_TO_LAUNCH, ()))
            self.complete = True
            self._phase = END
            return
        if self.current + 1 >= len(self.items):
            self._finish(state)
            return
        self._enter(self.current + 1, now_us, state)

    def _finish(self, state: TaskState) -> None:
        text = "Mission finished, landed" if state.landed else "Mission finished, loitering"
        self.texts.append((text, Severity.INFO))
        self._jumps = [0] * len(self.items)
        self.complete = self.finished = True
        self._phase = END
        lp = state.lpos
        self._target = (lp.x, lp.y, lp.z) if not state.landed else self._sp

    # --- setpoints -----------------------------------------------------------------------
    def _setpoint(self, now_us: int, dt: float, state: TaskState) -> TrajectorySetpoint:
        p, lp = state.param, state.lpos
        sx, sy, sz = self._sp
        tx, ty, tz = self._target
        if self._phase == LAND:
            self._sp = (tx, ty, lp.z)
            return TrajectorySetpoint(timestamp_us=now_us, position_ned=(tx, ty, NAN),
                                      velocity_ned=(NAN, NAN, land_speed(home_z(state) - lp.z, p)),
                                      yaw=self._yaw)
        if self._phase == TAKEOFF:
            speed = float(p("MPC_TKO_SPEED"))
            sz = approach(sz, self._takeoff_z, speed * dt)
            sz = max(sz, lp.z - max(0.5, 0.5 * speed))
            self._sp = (sx, sy, sz)
            return TrajectorySetpoint(timestamp_us=now_us, position_ned=self._sp,
                                      velocity_ned=(NAN, NAN, -speed if sz > self._takeoff_z else 0.0),
                                      yaw=self._yaw)
        cruise = self._cruise if math.isfinite(self._cruise) else float(p("MPC_XY_CRUISE"))
        d = math.hypot(tx - sx, ty - sy)
        step = cruise * dt
        if math.hypot(tx - lp.x, ty - lp.y) > 2.0:
            self._yaw = math.atan2(ty - lp.y, tx - lp.x)
        elif self._item is not None and self._phase == HOLD and math.isfinite(self._item.yaw) \
                and self._item.nav_cmd in (CMD_NAV_WAYPOINT, CMD_NAV_LOITER_TIME, CMD_NAV_LOITER_UNLIM):
            self._yaw = self._item.yaw
        if d > step:
            sx, sy = sx + (tx - sx) * step / d, sy + (ty - sy) * step / d
        else:
            sx, sy = tx, ty
        vz = float(p("MPC_Z_V_AUTO_UP") if tz < sz else p("MPC_Z_V_AUTO_DN"))
        sz = approach(sz, tz, vz * dt)
        self._sp = (sx, sy, sz)
        return TrajectorySetpoint(timestamp_us=now_us, position_ned=self._sp, yaw=self._yaw)
