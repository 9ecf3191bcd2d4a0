"""GCS connection (PX4 ``checks/rcAndDataLinkCheck.cpp``): arming needs a GCS link only when the
GCS-loss failsafe is enabled (NAV_DLL_ACT > 0)."""

from __future__ import annotations

from fcu.commander.checks.base import ALL_MODES, CheckContext, Failure

NO_GCS = Failure("No connection to the ground control station", arming_modes=ALL_MODES)


class DataLinkCheck:
    def check(self, ctx: CheckContext) -> list[Failure]:
        ctx.flags.gcs_connection_lost = ctx.inputs.gcs_connection_lost
        if ctx.inputs.gcs_connection_lost and int(ctx.param("NAV_DLL_ACT")) > 0:
            return [NO_GCS]
        return []
