"""Estimate validity (PX4 ``checks/estimatorCheck.cpp``, simplified): sets the *_invalid flags
from the estimator topics' validity bits and age. Reports nothing itself: the mode check turns
the flags into failures for the modes that need them."""

from __future__ import annotations

from fcu.commander.checks.base import CheckContext, Failure

ESTIMATE_TIMEOUT_US = 1_000_000
"""An estimate older than this is treated as invalid."""


class EstimateCheck:
    def check(self, ctx: CheckContext) -> list[Failure]:
        f, i, now = ctx.flags, ctx.inputs, ctx.now_us

        def fresh(msg) -> bool:
            return msg is not None and now - msg.timestamp_us <= ESTIMATE_TIMEOUT_US

        av, att, lpos, gpos = i.angular_velocity, i.attitude, i.local_position, i.global_position
        f.angular_velocity_invalid = not (fresh(av) and av.valid)
        f.attitude_invalid = not (fresh(att) and att.valid)
        lpos_ok = fresh(lpos)
        f.local_position_invalid = not (lpos_ok and lpos.xy_valid)
        f.local_position_invalid_relaxed = f.local_position_invalid
        f.local_velocity_invalid = not (lpos_ok and lpos.v_xy_valid)
        f.local_altitude_invalid = not (lpos_ok and lpos.z_valid)
        f.global_position_invalid = not (fresh(gpos) and gpos.lat_lon_valid and gpos.alt_valid)
        f.home_position_invalid = not (i.home is not None and i.home.valid_hpos)
        return []
