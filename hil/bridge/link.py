"""The link to one external simulator: connection, MAVLink framing, handshake, time, replies.

One :class:`SimulatorLink` is shared by the three parts of a bridged run:

* :class:`hil.clock.SimulatorClock` (lockstep) calls :meth:`SimulatorLink.next_sensor` to move
  time to the next HIL_SENSOR and :meth:`SimulatorLink.send_replies` before it waits;
* :class:`hil.bridge.module.SimulatorSense` (a world sense module) publishes what
  :meth:`SimulatorLink.take_inbox` hands it;
* :class:`hil.bridge.module.SimulatorAct` (the world act module) sets the reply's controls
  (:meth:`SimulatorLink.set_outputs`) and, without lockstep, sends the replies itself.

**Handshake** (``SimulatorMavlink.cpp``): on every new connection PX4 first sends a HEARTBEAT
(autopilot 12 = PX4, base_mode 128 when armed) "to initiate the simulator to start sending
sensor data", then asks for HIL_STATE_QUATERNION every 5000 µs (COMMAND_LONG
MAV_CMD_SET_MESSAGE_INTERVAL). Both are sent here, with MAV_SYS_ID / MAV_COMP_ID 1/1.

**Time.** Only HIL_SENSOR with ``id`` 0 carries time (PX4 sets its clock from it). The first
one of a connection maps to the emulator's current time (``offset = now − time_usec``), so the
run's time stays monotonic across reconnects and whatever epoch the simulator uses. A sample
older than the previous one is dropped (counted in :attr:`LinkStats.time_backwards`; after
:data:`REBASE_AFTER` in a row the simulator is taken to have restarted its clock and time is
re-based); a jump forward of more than :data:`MAX_STEP_US` is re-based to one nominal step
(:attr:`LinkStats.time_jumps`). Every HIL_SENSOR, used or not, is owed one reply.

Bad bytes are skipped by pymavlink's robust parser (counted in :attr:`LinkStats.bad_frames`).
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink2

from fcu.mavlink.wire import spec
from hil.bridge.protocol import (
    HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP,
    HIL_STATE_QUATERNION_ID,
    HIL_STATE_QUATERNION_INTERVAL_US,
    MAV_AUTOPILOT_PX4,
    MAV_CMD_SET_MESSAGE_INTERVAL,
    MAV_MODE_FLAG_SAFETY_ARMED,
    NUM_CONTROLS,
    mode_flags,
)
from hil.bridge.transport import SimulatorConnection, open_connection
from hil.bridge.url import SimulatorURL

MAX_STEP_US = 1_000_000
"""A HIL_SENSOR more than this after the previous one is a time discontinuity (re-based)."""
REBASE_AFTER = 25
"""Consecutive backwards samples after which the simulator's clock counts as restarted."""
NOMINAL_STEP_US = 4000
"""Step assumed across a re-base before two samples have been seen (PX4 SITL's 250 Hz IMU)."""

_HIL_ACTUATOR_CONTROLS = spec("HIL_ACTUATOR_CONTROLS")
_HIL_SENSOR_ID = 107


@dataclass(slots=True)
class LinkStats:
    """Counters of a simulator link (all since the link was opened).

    Attributes:
        connections: simulators that connected (reconnects included).
        sensors: HIL_SENSOR (id 0) messages received; replies: HIL_ACTUATOR_CONTROLS sent.
        messages: every MAVLink message received; bad_frames: bytes/frames pymavlink rejected.
        time_backwards, time_jumps: HIL_SENSOR samples dropped / re-based (see module doc).
        losses: times the simulator was declared lost.
    """

    connections: int = 0
    sensors: int = 0
    replies: int = 0
    messages: int = 0
    bad_frames: int = 0
    time_backwards: int = 0
    time_jumps: int = 0
    losses: int = 0


class SimulatorLink:
    """See the module docstring.

    Args:
        url: the parsed ``--simulator`` URL (lockstep, timeout).
        connection: an already open connection; default ``open_connection`` for the URL
            (raises OSError if a port cannot be bound).
        sysid, compid: our MAVLink ids (PX4: MAV_SYS_ID, MAV_COMP_ID).

    Attributes:
        lockstep, timeout_s: from the URL.
        connection_generation: changes whenever a new simulator connection began (the sense
            module then forgets the old one's last samples).
        started: a HIL_SENSOR has set the time at least once.
        lost: the simulator stopped sending (set by the clock or the sense module, cleared by
            the next HIL_SENSOR).
        events: (severity, text) for the operator, drained by the sense module.
    """

    def __init__(self, url: SimulatorURL, connection: SimulatorConnection | None = None,
                 sysid: int = 1, compid: int = 1) -> None:
        self.url = url
        self.lockstep = url.lockstep
        self.timeout_s = url.timeout_s
        if connection is None:
            connection = open_connection(url.scheme, url.address, url.raw)
        self.connection = connection
        self.description = self.connection.description
        self.mav = mavlink2.MAVLink(None, srcSystem=sysid, srcComponent=compid)
        self.mav.robust_parsing = True
        self.stats = LinkStats()
        self.connection_generation = 0
        self.started = False
        self.lost = False
        self.events: deque[tuple[int, str]] = deque(maxlen=64)
        self.inbox: deque[tuple[object, int]] = deque()
        self._parsed: deque = deque()
        self._seen_generation = 0
        self._offset_us = 0
        self._rebase = True
        self._last_mapped_us = 0
        self._last_time_usec = 0
        self._step_us = NOMINAL_STEP_US
        self._backwards_run = 0
        self._pending_replies = 0
        self._controls: tuple[float, ...] = (0.0,) * NUM_CONTROLS
        self._mode = mode_flags(False)
        self.last_sensor_wall = 0.0
        """time.monotonic() of the last HIL_SENSOR (0 = none yet)."""
        self.wait_failure = ""
        """Why the last :meth:`next_sensor` returned None."""

    # -- receiving ------------------------------------------------------------------------
    def _receive(self) -> bool:
        """Read and parse what arrived; True if anything did."""
        data = self.connection.read()
        gen = self.connection.generation
        if gen != self._seen_generation:
            self._seen_generation = gen
            self._new_connection()
        if not data:
            return False
        try:
            msgs = self.mav.parse_buffer(data) or []
        except Exception:  # noqa: BLE001 - a frame pymavlink cannot decode is garbage to us
            self.stats.bad_frames += 1
            return True
        for m in msgs:
            if m.get_type() == "BAD_DATA":
                self.stats.bad_frames += 1
            else:
                self.stats.messages += 1
                self._parsed.append(m)
        return True

    def _new_connection(self) -> None:
        self.stats.connections += 1
        self.connection_generation += 1
        self._rebase = True
        self._backwards_run = 0
        self._parsed.clear()
        self._pending_replies = 0
        self.mav = mavlink2.MAVLink(None, srcSystem=self.mav.srcSystem, srcComponent=self.mav.srcComponent)
        self.mav.robust_parsing = True
        self.events.append((6, f"Simulator connected ({self.description})"))
        self._send_handshake()

    def _send_handshake(self) -> None:
        armed = bool(self._mode & MAV_MODE_FLAG_SAFETY_ARMED)
        hb = self.mav.heartbeat_encode(0, MAV_AUTOPILOT_PX4, 128 if armed else 0, 0, 0)
        cmd = self.mav.command_long_encode(0, 0, MAV_CMD_SET_MESSAGE_INTERVAL, 0,
                                           HIL_STATE_QUATERNION_ID, HIL_STATE_QUATERNION_INTERVAL_US,
                                           0, 0, 0, 0, 0)
        self.connection.write(hb.pack(self.mav) + cmd.pack(self.mav))

    def _map_time(self, time_usec: int, now_us: int) -> int | None:
        """The sample's time on the emulator's clock, or None to drop it (see module doc)."""
        if self._rebase:
            self._rebase = False
            self._offset_us = max(now_us, self._last_mapped_us) - time_usec
            self._last_time_usec = time_usec
            self._last_mapped_us = time_usec + self._offset_us
            return self._last_mapped_us
        t = time_usec + self._offset_us
        step = t - self._last_mapped_us
        if step < 0:
            self.stats.time_backwards += 1
            self._backwards_run += 1
            if self._backwards_run == 1:
                self.events.append((4, f"Simulator time went back {-step} us: sample dropped"))
            if self._backwards_run < REBASE_AFTER:
                return None
            self.events.append((4, "Simulator time restarted: re-based"))
            step = self._step_us
        elif step > MAX_STEP_US:
            self.stats.time_jumps += 1
            self.events.append((4, f"Simulator time jumped {step / 1e6:.3f} s: re-based to one step"))
            step = self._step_us
        elif step > 0:
            self._step_us = step
        if step != t - self._last_mapped_us:
            self._offset_us = self._last_mapped_us + step - time_usec
        self._backwards_run = 0
        self._last_time_usec = time_usec
        self._last_mapped_us += step
        return self._last_mapped_us

    def _take_one(self, now_us: int) -> int | None:
        """Move parsed messages to the inbox up to and including the next time-setting
        HIL_SENSOR; returns its mapped time (None if no such sensor was parsed yet, or it was
        dropped). Messages get the sample time of the last accepted HIL_SENSOR."""
        parsed = self._parsed
        while parsed:
            m = parsed.popleft()
            if m.get_msgId() == _HIL_SENSOR_ID and getattr(m, "id", 0) == 0:
                self.stats.sensors += 1
                self._pending_replies += 1
                self.last_sensor_wall = time.monotonic()
                if self.lost:
                    self.lost = False
                    self.events.append((6, "Simulator back: HIL_SENSOR received"))
                t = self._map_time(int(m.time_usec), now_us)
                if t is None:
                    continue
                if not self.started:
                    self.started = True
                self.inbox.append((m, t))
                return t
            self.inbox.append((m, self._last_mapped_us))
        return None

    def next_sensor(self, now_us: int, timeout_s: float) -> int | None:
        """Block (at most ``timeout_s`` wall) for the next usable HIL_SENSOR id 0; return its
        time on the emulator's clock, or None on timeout. Everything before it goes to the
        inbox; what arrived after it stays queued for the next call."""
        t = self._take_one(now_us)
        if t is not None:
            return t
        deadline = time.monotonic() + timeout_s
        was_connected = self.connection.connected
        self.wait_failure = f"no HIL_SENSOR for {timeout_s:g} s"
        while True:
            if self._receive():
                t = self._take_one(now_us)
                if t is not None:
                    return t
                continue
            if was_connected and not self.connection.connected:
                self.wait_failure = "the simulator closed the connection"
                return None
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            self.connection.wait(left)

    def poll(self, now_us: int) -> int:
        """Non-blocking: receive and queue everything (real-time mode); returns the number of
        HIL_SENSOR messages taken. Sample times are the simulator's, mapped as in lockstep."""
        self._receive()
        n = 0
        while self._parsed:
            before = self.stats.sensors
            self._take_one(now_us)
            n += self.stats.sensors - before
        return n

    def take_inbox(self) -> list[tuple[object, int]]:
        """The received messages (pymavlink objects) with their sample times, oldest first."""
        out = list(self.inbox)
        self.inbox.clear()
        return out

    def mark_lost(self, why: str | None = None) -> None:
        """Declare the simulator lost (once until the next HIL_SENSOR); ``why`` defaults to
        the reason the last :meth:`next_sensor` gave up."""
        why = why or self.wait_failure or "no HIL_SENSOR"
        if not self.lost:
            self.lost = True
            self.stats.losses += 1
            self.events.append((2, f"Simulator lost: {why}"))

    # -- replying -------------------------------------------------------------------------
    def set_outputs(self, controls: tuple[float, ...], armed: bool) -> None:
        """The controls and armed state the next replies carry."""
        self._controls = controls
        self._mode = mode_flags(armed)

    @property
    def pending_replies(self) -> int:
        return self._pending_replies

    def send_replies(self) -> int:
        """Send one HIL_ACTUATOR_CONTROLS per HIL_SENSOR not yet answered; returns how many.
        ``time_usec`` is the last HIL_SENSOR's (the simulator's time base, as PX4's clock)."""
        n = self._pending_replies
        if n == 0:
            return 0
        self._pending_replies = 0
        flags = HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP if self.lockstep else 0
        spec_ = _HIL_ACTUATOR_CONTROLS
        payload = spec_.pack(self._last_time_usec, flags, *self._controls, self._mode)
        data = b"".join(spec_.frame(self.mav, payload) for _ in range(n))
        if self.connection.write(data):
            self.stats.replies += n
        return n

    def close(self) -> None:
        self.connection.close()
