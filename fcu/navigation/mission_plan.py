"""The mission plan as the navigator side sees it, shared by the multicopter flight mode manager
and the fixed-wing/rover navigator: the ``mission`` topic taken into the mission sequencer, the
feasibility run (PX4 ``Navigator`` → ``MissionFeasibilityChecker`` whenever the plan, home or
landed change) and the ``mission_result`` publication (on change only)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Protocol

from fcu.bus import Bus
from fcu.mission.items import StoredItem
from fcu.msg import topics as t
from fcu.msg.commands import MavlinkLog, Severity, VehicleCommand
from fcu.msg.mission import Mission, MissionResult
from fcu.navigation.geofence import Geofence
from fcu.navigation.mission_feasibility import check_mission

ExtraCheck = Callable[[Sequence[StoredItem]], tuple[bool, list[str]]]
"""A vehicle-specific check run after the common ones pass: items → (valid, texts)."""


class Sequencer(Protocol):
    """What :class:`MissionPlan` needs of a mission sequencer (``AutoMission``, ``NavMission``)."""

    items: list[StoredItem]
    mission_id: int
    current: int
    reached: int
    started: bool
    complete: bool

    def load(self, items: Sequence[StoredItem], mission_id: int, current_seq: int) -> None: ...

    def set_current(self, seq: int, reset_jumps: bool = False) -> bool: ...


class MissionPlan:
    """Constructor: ``(bus)``; subscribes to ``mission``. ``plan`` is the last ``Mission`` sample
    (None before the first), ``valid`` the feasibility verdict, ``instance`` counts the plans
    loaded (``mission_result.instance_count``), ``fence`` the plan's geofence."""

    def __init__(self, bus: Bus) -> None:
        self._bus = bus
        self._sub = bus.subscribe(t.mission)
        self.plan: Mission | None = None
        self.fence = Geofence()
        self.valid = False
        self.instance = 0
        self._feasibility_key: tuple = ()
        self._result_key: tuple = ()

    def read(self, mission: Sequencer) -> None:
        """Take a new ``mission`` sample: a new plan (id or count changed) is loaded into
        ``mission`` and counted; a changed current item moves ``mission`` there."""
        plan = self._sub.get() if self._sub.updated() else None
        if plan is None:
            return
        old = self.plan
        self.plan = plan
        if old is None or old.mission_id != plan.mission_id or old.count != plan.count:
            mission.load(plan.items, plan.mission_id, plan.current_seq)
            self.instance += 1
            self._feasibility_key = ()
        elif plan.current_seq != mission.current:
            mission.set_current(plan.current_seq)

    def check(self, now_us: int, home_alt: float, landed: bool, position: tuple[float, float] | None,
              param: Callable[[str], float | int], extra: ExtraCheck | None = None) -> None:
        """Run the feasibility checks when the plan, the geofence, home's altitude (m AMSL, NaN:
        no home) or ``landed`` changed since the last run; ``position`` (lat, lon deg) is the
        vehicle's, None without a fix. The texts go out as CRITICAL ``mavlink_log`` on the first
        run for a plan (not when only home or landed changed)."""
        plan = self.plan
        if plan is None:
            return
        key = (plan.mission_id, plan.count, plan.geofence_id,
               round(home_alt, 1) if math.isfinite(home_alt) else None, landed)
        if key == self._feasibility_key:
            return
        first = not self._feasibility_key or self._feasibility_key[:3] != key[:3]
        self._feasibility_key = key
        fence = self.fence
        fence.load(plan.fence)
        self.valid, texts = check_mission(plan.items, home_alt=home_alt, landed=landed, position=position,
                                          param=param, fence_check=None if fence.empty else
                                          lambda lat, lon, alt: fence.inside(lat, lon))
        if self.valid and extra is not None:
            self.valid, more = extra(plan.items)
            texts += more
        if first and plan.count > 0:
            for text in texts:
                self._bus.publish(t.mavlink_log, MavlinkLog(timestamp_us=now_us, text=text,
                                                            severity=Severity.CRITICAL))

    def publish_result(self, now_us: int, mission: Sequencer, finished: bool) -> None:
        """``mission_result`` from ``mission``'s progress, published only when it changed."""
        m, plan = mission, self.plan
        key = (finished, self.valid, self.instance, len(m.items), m.current, m.reached, m.mission_id,
               m.started, m.complete)
        if key == self._result_key:
            return
        self._result_key = key
        self._bus.publish(t.mission_result, MissionResult(
            timestamp_us=now_us, finished=finished, valid=self.valid and plan is not None and plan.count > 0,
            instance_count=self.instance, seq_total=len(m.items), seq_current=m.current,
            seq_reached=m.reached, mission_id=m.mission_id, started=m.started, complete=m.complete))


def issue_command(bus: Bus, now_us: int, command: int, params: tuple[float, ...], sysid: int,
                  compid: int) -> None:
    """An internal ``vehicle_command`` (to the commander) from this system/component to itself;
    ``params`` are param1… (missing ones NaN)."""
    p = list(params) + [math.nan] * (7 - len(params))
    bus.publish(t.vehicle_command, VehicleCommand(
        now_us, command, *p, target_system=sysid, target_component=compid, source_system=sysid,
        source_component=compid, from_external=False))
