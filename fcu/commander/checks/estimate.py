"""Estimate validity (PX4 ``checks/estimatorCheck.cpp``, simplified): sets the *_invalid flags
from the estimator topics' validity bits and age. Reports nothing itself: the mode check turns
the flags into failures for the modes that need them."""

from __future__ import annotations

from fcu.commander.checks.base import CheckContext, Failure

ESTIMATE_TIMEOUT_US = 1_000_000
"""An estimate older than this is treated as invalid."""


class EstimateCheck:
    def check(self, ctx: CheckContext) -> list[Failure]:
        f, i = ctx.flags, ctx.inputs
        oldest = ctx.now_us - ESTIMATE_TIMEOUT_US
        av, att, lpos, gpos = i.angular_velocity, i.attitude, i.local_position, i.global_position
        f.angular_velocity_invalid = not (av is not None and av.timestamp_us >= oldest and av.valid)
        f.attitude_invalid = not (att is not None and att.timestamp_us >= oldest and att.valid)
        if lpos is not None and lpos.timestamp_us >= oldest:
            f.local_position_invalid = not lpos.xy_valid
            f.local_velocity_invalid = not lpos.v_xy_valid
            f.local_altitude_invalid = not lpos.z_valid
        else:
            f.local_position_invalid = f.local_velocity_invalid = f.local_altitude_invalid = True
        f.local_position_invalid_relaxed = f.local_position_invalid
        f.global_position_invalid = not (
            gpos is not None and gpos.timestamp_us >= oldest and gpos.lat_lon_valid and gpos.alt_valid
        )
        f.home_position_invalid = not (i.home is not None and i.home.valid_hpos)
        return []
