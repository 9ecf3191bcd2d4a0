"""Module ``mavlink_mission``: PX4's mission protocol on every MAVLink link.

Registers MISSION_COUNT / ITEM / ITEM_INT / REQUEST / REQUEST_INT / REQUEST_LIST / ACK /
CLEAR_ALL / SET_CURRENT with the receiver (``MavlinkReceiver.add_handler``); answers go out on
the link the request came from. Each link gets a :class:`fcu.mission.protocol.MissionManager`;
all share one :class:`fcu.mission.store.MissionStore`. ``update`` (50 Hz) runs the retries and
timeouts and sends MISSION_CURRENT at 1 Hz on every link, as PX4's mission manager does.

Topics published: ``mavlink_log`` (PX4's mission texts), ``mission`` (at start and on every
plan change).
The navigator's other telemetry, ORBIT_EXECUTION_STATUS (from ``orbit_status``, 5 Hz while in
Orbit), is sent here too.

Topics read: ``vehicle_status`` (MISSION_CURRENT mission_mode), ``mission_result`` (the
navigator's progress: current item, MISSION_ITEM_REACHED, mission_state).

MISSION_ACK and MISSION_COUNT carry PX4's plan CRC32 in ``opaque_id`` and MISSION_CURRENT its
mission_id / fence_id / rally_points_id: these extension fields are newer than pymavlink's common
dialect, so the frames are packed here with the extension bytes appended (a receiver with an older
dialect simply ignores them).
"""

from __future__ import annotations

import logging
import struct
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink2

from fcu.bus import Bus
from fcu.mavlink.link import MavlinkLink
from fcu.mission.items import WireItem
from fcu.mission.protocol import (
    AckOut,
    CountOut,
    CurrentOut,
    ItemOut,
    MissionManager,
    Output,
    ReachedOut,
    RequestOut,
)
from fcu.mission.store import MissionStore
from fcu.msg import topics
from fcu.msg.commands import MavlinkLog
from fcu.msg.mission import Mission
from fcu.msg.status import NavState

log = logging.getLogger("fcu.mavlink")

ORBIT_STATUS_RATE_HZ = 5.0
_MISSION_ACTIVE_STATES = frozenset((NavState.AUTO_MISSION, NavState.AUTO_TAKEOFF, NavState.AUTO_LAND))

Message = mavlink2.MAVLink_message

_ACK = struct.Struct("<BBBBI")
"""MISSION_ACK: target_system, target_component, type, mission_type, opaque_id."""
_COUNT = struct.Struct("<HBBBI")
"""MISSION_COUNT: count, target_system, target_component, mission_type, opaque_id."""
_CURRENT = struct.Struct("<HHBBIII")
"""MISSION_CURRENT: seq, total, mission_state, mission_mode, mission_id, fence_id, rally_points_id."""


def _src(msg: Message) -> tuple[int, int]:
    return msg.get_srcSystem(), msg.get_srcComponent()


def _mission_type(msg: Message) -> int:
    return int(getattr(msg, "mission_type", 0) or 0)


class MavlinkMissionProtocol:
    """The mission protocol glue.

    Args:
        receiver: the ``mavlink_rx`` module (``MavlinkReceiver``): messages are registered with
            it, its ``bus``/``sysid``/``compid`` are used.
        store: the plan storage (a new empty one by default; pass one to share or persist it).
        send_mission_current: send MISSION_CURRENT at 1 Hz on every link (PX4 does).
        mission_file: keep the plans in this file (PX4's dataman file): loaded now if it exists
            (a bad file is reported and ignored, as dataman starts empty then), saved atomically
            after every change.
    """

    name = "mavlink_mission"
    rate_hz = 50.0

    def __init__(self, receiver, store: MissionStore | None = None,
                 send_mission_current: bool = True, mission_file: Path | str | None = None) -> None:
        self.receiver = receiver
        self.bus: Bus = receiver.bus
        self.store = store if store is not None else MissionStore()
        self.mission_file = Path(mission_file) if mission_file is not None else None
        if self.mission_file is not None and self.mission_file.exists():
            try:
                self.store.load(self.mission_file)
            except (ValueError, OSError) as exc:
                log.warning("mission storage ignored: %s", exc)
        self.send_mission_current = send_mission_current
        self._managers: dict[int, tuple[MavlinkLink, MissionManager]] = {}
        self._store_gen = self.store.generation
        self._published = False
        self._result = self.bus.subscribe(topics.mission_result)
        self._orbit = self.bus.subscribe(topics.orbit_status)
        self._next_orbit_us = 0
        for link in receiver.links:
            self.manager(link)
        handlers = {
            "MISSION_COUNT": self._on_count,
            "MISSION_ITEM": self._on_item,
            "MISSION_ITEM_INT": self._on_item,
            "MISSION_REQUEST": self._on_request,
            "MISSION_REQUEST_INT": self._on_request,
            "MISSION_REQUEST_LIST": self._on_request_list,
            "MISSION_ACK": self._on_ack,
            "MISSION_CLEAR_ALL": self._on_clear_all,
            "MISSION_SET_CURRENT": self._on_set_current,
        }
        for mtype, fn in handlers.items():
            receiver.add_handler(mtype, fn)

    def manager(self, link: MavlinkLink) -> MissionManager:
        """The link's protocol manager (created on first use)."""
        entry = self._managers.get(id(link))
        if entry is None or entry[0] is not link:
            entry = (link, MissionManager(self.store, self.receiver.sysid, self.receiver.compid))
            self._managers[id(link)] = entry
        m = entry[1]
        m.sysid, m.compid = self.receiver.sysid, self.receiver.compid
        return m

    # --- handlers --------------------------------------------------------------------------

    def _on_count(self, link: MavlinkLink, msg: Message, now_us: int) -> None:
        self.manager(link).on_mission_count(_src(msg), msg.target_system, msg.target_component, msg.count,
                                            _mission_type(msg), now_us)
        self._flush(link, now_us)

    def _on_item(self, link: MavlinkLink, msg: Message, now_us: int) -> None:
        is_int = msg.get_type() == "MISSION_ITEM_INT"
        w = WireItem(msg.seq, msg.frame, msg.command, msg.current, msg.autocontinue, msg.param1, msg.param2,
                     msg.param3, msg.param4, msg.x, msg.y, msg.z, _mission_type(msg), is_int)
        self.manager(link).on_mission_item(_src(msg), msg.target_system, msg.target_component, w, now_us)
        self._flush(link, now_us)

    def _on_request(self, link: MavlinkLink, msg: Message, now_us: int) -> None:
        self.manager(link).on_mission_request(_src(msg), msg.target_system, msg.target_component, msg.seq,
                                              _mission_type(msg), msg.get_type() == "MISSION_REQUEST_INT",
                                              now_us)
        self._flush(link, now_us)

    def _on_request_list(self, link: MavlinkLink, msg: Message, now_us: int) -> None:
        self.manager(link).on_mission_request_list(_src(msg), msg.target_system, msg.target_component,
                                                   _mission_type(msg), now_us)
        self._flush(link, now_us)

    def _on_ack(self, link: MavlinkLink, msg: Message, now_us: int) -> None:
        self.manager(link).on_mission_ack(_src(msg), msg.target_system, msg.target_component, msg.type,
                                          _mission_type(msg), now_us)
        self._flush(link, now_us)

    def _on_clear_all(self, link: MavlinkLink, msg: Message, now_us: int) -> None:
        self.manager(link).on_mission_clear_all(_src(msg), msg.target_system, msg.target_component,
                                                _mission_type(msg), now_us)
        self._flush(link, now_us)

    def _on_set_current(self, link: MavlinkLink, msg: Message, now_us: int) -> None:
        self.manager(link).on_mission_set_current(msg.target_system, msg.target_component, msg.seq, now_us)
        self._flush(link, now_us)

    # --- loop ------------------------------------------------------------------------------

    def update(self, now_us: int) -> None:
        st = self.bus.latest(topics.vehicle_status)
        active = st is not None and st.nav_state in _MISSION_ACTIVE_STATES
        in_mission = st is not None and st.nav_state == NavState.AUTO_MISSION
        result = self._result.get()
        for link in self.receiver.links:
            self.manager(link).update(now_us, active, self.send_mission_current, result, in_mission)
            self._flush(link, now_us)
        self._send_orbit_status(now_us, st)

    def _send_orbit_status(self, now_us: int, status) -> None:
        """ORBIT_EXECUTION_STATUS at ORBIT_STATUS_RATE_HZ while the Orbit task publishes
        ``orbit_status`` (PX4's stream: 2 Hz normal / 5 Hz onboard, sent on new data)."""
        orbit = self._orbit.get()
        if orbit is None or status is None or status.nav_state != NavState.ORBIT:
            return
        if now_us < self._next_orbit_us or now_us - orbit.timestamp_us > 500_000:
            return
        self._next_orbit_us = now_us + int(1e6 / ORBIT_STATUS_RATE_HZ)
        for link in self.receiver.links:
            link.send(link.mav.orbit_execution_status_encode(
                orbit.timestamp_us, orbit.radius, orbit.frame, int(round(orbit.x * 1e7)),
                int(round(orbit.y * 1e7)), orbit.z))

    def _flush(self, link: MavlinkLink, now_us: int) -> None:
        m = self.manager(link)
        outbox = m.take_outbox()
        for out in outbox:
            frame = self._frame(link.mav, out)
            if frame is not None:
                link.send_frame(frame)
            else:
                link.send(self._encode(link.mav, out))
        if outbox:
            flush = getattr(link, "flush", None)
            if flush is not None:
                flush()
        for text, severity in m.take_texts():
            self.bus.publish(topics.mavlink_log, MavlinkLog(now_us, text, severity))
        if self.store.generation != self._store_gen or not self._published:
            changed = self.store.generation != self._store_gen
            self._store_gen = self.store.generation
            self._published = True
            self.publish_mission(now_us)
            if changed and self.mission_file is not None:
                try:
                    self.store.save(self.mission_file)
                except OSError as exc:
                    log.error("mission storage: cannot write %s: %s", self.mission_file, exc)

    def publish_mission(self, now_us: int) -> None:
        s = self.store
        self.bus.publish(topics.mission, Mission(
            now_us, s.count(0), s.current_seq, s.land_start_index, s.land_index, s.crc32(0), s.crc32(1),
            s.crc32(2), s.count(1), s.count(2), tuple(s.items(0)), tuple(s.items(1))))

    @staticmethod
    def _frame(mav: mavlink2.MAVLink, out: Output) -> bytes | None:
        """A packed frame with the extension fields pymavlink lacks (None: use pymavlink)."""
        if isinstance(out, AckOut):
            msg = mavlink2.MAVLink_mission_ack_message(out.target_system, out.target_component, out.type,
                                                       out.mission_type)
            payload = _ACK.pack(out.target_system, out.target_component, out.type, out.mission_type,
                                out.opaque_id)
        elif isinstance(out, CountOut):
            msg = mavlink2.MAVLink_mission_count_message(out.target_system, out.target_component, out.count,
                                                         out.mission_type)
            payload = _COUNT.pack(out.count, out.target_system, out.target_component, out.mission_type,
                                  out.opaque_id)
        elif isinstance(out, CurrentOut):
            msg = mavlink2.MAVLink_mission_current_message(out.seq, out.total, out.mission_state,
                                                           out.mission_mode)
            payload = _CURRENT.pack(out.seq, out.total, out.mission_state, out.mission_mode, out.mission_id,
                                    out.fence_id, out.rally_points_id)
        else:
            return None
        buf = msg._pack(mav, msg.crc_extra, payload)
        mav.seq = (mav.seq + 1) & 0xFF
        return buf

    @staticmethod
    def _encode(mav: mavlink2.MAVLink, out: Output) -> Message:
        if isinstance(out, AckOut):
            return mav.mission_ack_encode(out.target_system, out.target_component, out.type, out.mission_type)
        if isinstance(out, CountOut):
            return mav.mission_count_encode(out.target_system, out.target_component, out.count,
                                            out.mission_type)
        if isinstance(out, RequestOut):
            enc = mav.mission_request_int_encode if out.is_int else mav.mission_request_encode
            return enc(out.target_system, out.target_component, out.seq, out.mission_type)
        if isinstance(out, ItemOut):
            w = out.item
            enc = mav.mission_item_int_encode if w.is_int else mav.mission_item_encode
            return enc(out.target_system, out.target_component, w.seq, w.frame, w.command, w.current,
                       w.autocontinue, w.param1, w.param2, w.param3, w.param4, w.x, w.y, w.z, w.mission_type)
        if isinstance(out, CurrentOut):
            return mav.mission_current_encode(out.seq, out.total, out.mission_state, out.mission_mode)
        if isinstance(out, ReachedOut):
            return mav.mission_item_reached_encode(out.seq)
        raise TypeError(f"unknown mission output {out!r}")
