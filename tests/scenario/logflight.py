"""A short lockstep flight that writes one ULog (shared by the logger, download and plot tests).

Arm, take off, Offboard to (4, 2, -4) with a joystick (MANUAL_CONTROL) and RC override
(RC_CHANNELS_OVERRIDE) on the link, change a parameter in the air, land: the log starts at arming
and ends a second after the auto-disarm.
"""

from __future__ import annotations

from pathlib import Path

from fcu.msg import NavState
from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario

MAV_CMD_NAV_TAKEOFF = 22
MAV_CMD_NAV_LAND = 21
CHANGED_PARAM = ("MPC_XY_VEL_MAX", 7.5)


def fly_and_log(run_dir: Path) -> tuple[Scenario, Path]:
    """Fly; return the (closed) scenario (its STATUSTEXTs in ``final_texts``) and the log's path."""
    s = Scenario(VehicleConfig(log_dir=run_dir))
    s.heartbeat_period_s = 1.0
    mav = s.client.mav
    target = [None]

    def fly(seconds: float, until=None) -> bool:
        for _ in range(round(seconds * 10)):
            s.send(mav.rc_channels_override_encode(1, 1, *([1500] * 4), *([65535] * 4)))
            s.send(mav.manual_control_encode(1, 0, 0, 500, 0, 0))
            if target[0] is not None:
                s.send(s.position_sp(*target[0]))
            if s.run(0.1, until):
                return True
        return False

    try:
        fly(0.5)
        assert [a.result for a in s.arm()] == [0]
        assert [a.result for a in s.command(MAV_CMD_NAV_TAKEOFF)] == [0]
        assert fly(20.0, until=lambda: s.status.nav_state == NavState.AUTO_LOITER and s.pos.z < -2.3)
        target[0] = (4.0, 2.0, -4.0)
        fly(1.0)
        assert [a.result for a in s.set_mode(6)] == [0]
        fly(6.0)
        name, value = CHANGED_PARAM
        s.send(mav.param_set_encode(1, 1, name.encode(), value, 9))
        fly(1.0)
        target[0] = None
        assert [a.result for a in s.command(MAV_CMD_NAV_LAND)] == [0]
        assert fly(30.0, until=lambda: not s.status.armed)
        fly(1.5)
    finally:
        s.final_texts = s.statustexts()
        s.close()
    logger = s.vehicle.logger
    assert logger is not None and len(logger.files) == 1, logger.files if logger else None
    return s, logger.files[0]
