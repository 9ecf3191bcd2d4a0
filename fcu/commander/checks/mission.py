"""Mission and geofence checks (PX4 ``checks/missionCheck.cpp`` and ``checks/geofenceCheck.cpp``).

* ``auto_mission_missing`` = no ``mission_result`` or it is not ``valid`` (the navigator's
  feasibility result); Mission then can neither be armed in nor run ("No valid mission
  available", via the mode check).
* ``geofence_breached`` = a fence is triggered (``geofence_result``) and GF_ACTION is not 0;
  each triggered fence prevents arming in every mode with PX4's message ("Geofence: exceeding
  maximum distance to Home", "... maximum altitude above Home", "Geofence: approaching or outside
  geofence"); GF_ACTION = 3 (Return) without home: "Preflight Fail: Geofence RTL requires valid
  home".
"""

from __future__ import annotations

from fcu.commander.checks.base import ALL_MODES, CheckContext, Failure
from fcu.msg.commands import Severity

GF_ACTION_NONE, GF_ACTION_RTL = 0, 3

_MAX_DIST = Failure("Geofence: exceeding maximum distance to Home", arming_modes=ALL_MODES,
                    severity=Severity.CRITICAL)
_MAX_ALT = Failure("Geofence: exceeding maximum altitude above Home", arming_modes=ALL_MODES,
                   severity=Severity.CRITICAL)
_CUSTOM = Failure("Geofence: approaching or outside geofence", arming_modes=ALL_MODES,
                  severity=Severity.CRITICAL)
_NO_HOME = Failure("Preflight Fail: Geofence RTL requires valid home", arming_modes=ALL_MODES,
                   severity=Severity.CRITICAL)


class MissionCheck:
    def check(self, ctx: CheckContext) -> list[Failure]:
        mr = ctx.inputs.mission_result
        ctx.flags.auto_mission_missing = mr is None or not mr.valid
        return []


class GeofenceCheck:
    def check(self, ctx: CheckContext) -> list[Failure]:
        gf = ctx.inputs.geofence_result
        out: list[Failure] = []
        if gf is None:
            return out
        triggered = gf.geofence_max_dist_triggered or gf.geofence_max_alt_triggered or \
            gf.geofence_custom_fence_triggered
        active = gf.geofence_action != GF_ACTION_NONE and triggered
        ctx.flags.geofence_breached = active
        if active:
            if gf.geofence_max_dist_triggered:
                out.append(_MAX_DIST)
            if gf.geofence_max_alt_triggered:
                out.append(_MAX_ALT)
            if gf.geofence_custom_fence_triggered:
                out.append(_CUSTOM)
        if gf.geofence_action == GF_ACTION_RTL and ctx.inputs.home is None:
            out.append(_NO_HOME)
        return out
