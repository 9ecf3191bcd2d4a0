"""Smooth-takeoff state machine of the position controller (PX4 ``mc_pos_control/Takeoff``)."""

from __future__ import annotations

from enum import IntEnum

from fcu.control.mc.control_math import ONE_G


class TakeoffState(IntEnum):
    """PX4 ``takeoff_status.takeoff_state`` values."""

    DISARMED = 0
    SPOOLUP = 1
    READY_FOR_TAKEOFF = 2
    RAMPUP = 3
    FLIGHT = 4


_DISARMED = TakeoffState.DISARMED
_SPOOLUP = TakeoffState.SPOOLUP
_READY = TakeoffState.READY_FOR_TAKEOFF
_RAMPUP = TakeoffState.RAMPUP
_FLIGHT = TakeoffState.FLIGHT


class TakeoffHandling:
    """disarmed → spoolup (COM_SPOOLUP_TIME after arming) → ready_for_takeoff → rampup (when a
    climb is wanted) → flight (ramp done) → ready_for_takeoff again when landed.

    During the ramp (MPC_TKO_RAMP_T) the upward velocity limit moves from −g/MPC_Z_VEL_P_ACC
    (a downward "limit" that keeps thrust at the minimum) to the desired climb speed, so thrust
    rises smoothly from zero.
    """

    __slots__ = ("state", "spoolup_time_s", "ramp_time_s", "_ramp_vz_init", "_ramp_progress",
                 "_armed_since_us")

    def __init__(self) -> None:
        self.state = TakeoffState.DISARMED
        self.spoolup_time_s = 1.0
        self.ramp_time_s = 3.0
        self._ramp_vz_init = -ONE_G / 4.0
        self._ramp_progress = 0.0
        self._armed_since_us: int | None = None

    def generate_initial_ramp_value(self, velocity_p_gain: float) -> None:
        self._ramp_vz_init = -ONE_G / max(velocity_p_gain, 0.01)

    def update_state(self, armed: bool, landed: bool, want_takeoff: bool, skip_takeoff: bool,
                     now_us: int) -> TakeoffState:
        if armed:
            if self._armed_since_us is None:
                self._armed_since_us = now_us
        else:
            self._armed_since_us = None
        spooled_up = armed and (now_us - self._armed_since_us) * 1e-6 >= self.spoolup_time_s

        s = self.state
        if s == _DISARMED and armed:
            s = _SPOOLUP
        if s == _SPOOLUP and spooled_up:
            s = _READY
        if s == _READY and want_takeoff:
            s = _RAMPUP
            self._ramp_progress = 0.0
        if s == _RAMPUP and self._ramp_progress >= 1.0:
            s = _FLIGHT
        if s == _FLIGHT and landed:
            s = _READY
        if armed and skip_takeoff:
            s = _FLIGHT
        if not armed:
            s = _DISARMED
        self.state = s
        return s

    def update_ramp(self, dt_s: float, takeoff_desired_vz: float) -> float:
        """The upward velocity limit (m/s, positive = up) to apply this cycle."""
        limit = takeoff_desired_vz
        state = self.state
        if state < _RAMPUP:
            limit = self._ramp_vz_init
        if state == _RAMPUP:
            if self.ramp_time_s > dt_s:
                self._ramp_progress += dt_s / self.ramp_time_s
            else:
                self._ramp_progress = 1.0
            if self._ramp_progress < 1.0:
                limit = self._ramp_vz_init + self._ramp_progress * (takeoff_desired_vz - self._ramp_vz_init)
        return limit
