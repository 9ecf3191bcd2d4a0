"""Thin scheduled modules around the rc algorithms (bus in/out only).

- :class:`RcUpdateModule` ("rc_update"): ``input_rc`` -> ``rc_channels``,
  ``manual_control_input`` (data_source RC), ``manual_control_switches``. PX4 runs it on every
  input_rc publication; here it drains the input_rc queue each tick (run it at least as fast as
  the receiver publishes, e.g. 250 Hz).
- :class:`ManualControlModule` ("manual_control"): ``manual_control_input`` +
  ``manual_control_switches`` -> ``manual_control_setpoint`` + ``action_request`` (stick
  gestures, arm/kill/mode switches; :mod:`fcu.rc.actions`). PX4 runs it on each new sample of
  the chosen input or of the switches and at least every 200 ms (timeout detection); this
  module checks at ``rate_hz`` (>= 50 Hz) and processes when the chosen source (or, with none
  chosen yet, the last chosen source) delivered a new sample, when new switches arrived, or
  200 ms after the previous run. Only the newest unread sample per source is used (uORB
  per-instance latest value).

Parameters are read by name from the store and refreshed when ``params.generation`` changes.
COM_RC_IN_MODE / COM_RC_LOSS_T / COM_RC_STICK_OV are the commander's; if the store lacks them
PX4's defaults (3, 0.5 s, 30 %) are used; likewise COM_RC_ARM_HYST (1000 ms) and
COM_ARM_SWISBTN (0). The stick gesture is off while an arm switch is mapped (RC_MAP_ARM_SW > 0),
as PX4's manual_control switches MAN_ARM_GESTURE off then.
"""

from __future__ import annotations

from fcu.bus import Bus
from fcu.msg.manual import SOURCE_MAVLINK_0, SOURCE_RC, ManualControlSetpoint
from fcu.msg.topics import (
    input_rc,
    manual_control_input,
    manual_control_setpoint,
    manual_control_switches,
    rc_channels,
)
from fcu.rc.actions import ActionRequest, action_request
from fcu.rc.manual_control import ManualControl
from fcu.rc.rc_update import RcUpdate

RESCHEDULE_US = 200_000
_COM_DEFAULTS = {"COM_RC_IN_MODE": 3, "COM_RC_LOSS_T": 0.5, "COM_RC_STICK_OV": 30.0,
                 "COM_RC_ARM_HYST": 1000, "COM_ARM_SWISBTN": 0, "MAN_ARM_GESTURE": 1, "RC_MAP_ARM_SW": 0,
                 **{f"COM_FLTMODE{i}": -1 for i in range(1, 7)}}


def _param(params, name: str):
    try:
        return params[name]
    except KeyError:
        return _COM_DEFAULTS[name]


def instance_of(source: int) -> int:
    """uORB-like instance number for a data source (RC 0, MAVLink n -> 1 + n)."""
    return 0 if source == SOURCE_RC else 1 + source - SOURCE_MAVLINK_0


class RcUpdateModule:
    """PX4 ``rc_update`` as a module.

    Args:
        bus: topic bus; params: parameter store; rate_hz: tick rate.
    """

    name = "rc_update"

    def __init__(self, bus: Bus, params, rate_hz: float = 250.0) -> None:
        self.rate_hz = rate_hz
        self._bus = bus
        self._params = params
        self._gen = params.generation
        self.algo = RcUpdate(params)
        self._sub = bus.subscribe(input_rc)

    def update(self, now_us: int) -> None:
        if self._params.generation != self._gen:
            self._gen = self._params.generation
            self.algo.configure(self._params)
        bus = self._bus
        while (msg := self._sub.update()) is not None:
            out = self.algo.update(msg, now_us)
            bus.publish(rc_channels, out.rc_channels)
            if out.manual_control_input is not None:
                bus.publish(manual_control_input, out.manual_control_input)
            if out.switches is not None:
                bus.publish(manual_control_switches, out.switches)


class ManualControlModule:
    """PX4 ``manual_control`` (selection, timeout, sticks_moving) as a module.

    Args:
        bus: topic bus; params: parameter store; rate_hz: check rate (>= 50 Hz).
    """

    name = "manual_control"

    def __init__(self, bus: Bus, params, rate_hz: float = 100.0) -> None:
        if rate_hz < 50.0:
            raise ValueError("manual_control must run at >= 50 Hz")
        self.rate_hz = rate_hz
        self._bus = bus
        self._params = params
        self._gen = -1
        self.algo = ManualControl()
        self._sub = bus.subscribe(manual_control_input)
        self._switches_sub = bus.subscribe(manual_control_switches)
        self._pending: dict[int, ManualControlSetpoint] = {}
        self._last_run_us: int | None = None
        self._callback_source: int | None = None
        self._refresh()

    def _refresh(self) -> None:
        p = self._params
        self._gen = p.generation
        self.algo.configure(int(_param(p, "COM_RC_IN_MODE")), int(float(_param(p, "COM_RC_LOSS_T")) * 1e6),
                            float(_param(p, "COM_RC_STICK_OV")))
        gesture = bool(_param(p, "MAN_ARM_GESTURE")) and int(_param(p, "RC_MAP_ARM_SW")) <= 0
        self.algo.configure_switches(tuple(int(_param(p, f"COM_FLTMODE{i}")) for i in range(1, 7)), gesture,
                                     int(_param(p, "COM_RC_ARM_HYST")), bool(_param(p, "COM_ARM_SWISBTN")))

    def update(self, now_us: int) -> None:
        if self._params.generation != self._gen:
            self._refresh()
        pending = self._pending
        while (s := self._sub.update()) is not None:
            pending[s.data_source] = s
        switches = self._switches_sub.update()
        due = self._last_run_us is None or now_us - self._last_run_us >= RESCHEDULE_US
        if not due and switches is None and (self._callback_source is None
                                             or self._callback_source not in pending):
            return
        samples = [(instance_of(src), s) for src, s in pending.items()]
        pending.clear()
        algo = self.algo
        out = algo.process(now_us, samples, switches)
        self._last_run_us = now_us
        sp = self.algo.selector.setpoint
        if sp.valid:
            self._callback_source = sp.data_source
        if out is not None:
            self._bus.publish(manual_control_setpoint, out)
        if algo.actions:
            for action, source, mode in algo.actions:
                self._bus.publish(action_request, ActionRequest(now_us, action, source, mode))
            algo.actions.clear()
