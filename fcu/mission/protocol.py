"""PX4's MAVLink mission protocol state machine (``MavlinkMissionManager``), one per link.

Pure: events go in as method calls with ``now_us``, what PX4 would send comes out in
:attr:`MissionManager.outbox` (acks, counts, requests, items, MISSION_CURRENT) and texts in
:attr:`MissionManager.texts` (PX4 publishes them as mavlink_log, i.e. on every link).

Behaviour (PX4 ``mavlink_mission.cpp``):

- Upload: MISSION_COUNT → the vehicle requests item 0, 1, … (MISSION_REQUEST_INT when the
  link is in int mode, else MISSION_REQUEST: a link starts in float mode and switches to int
  mode on the first MISSION_ITEM_INT / MISSION_REQUEST_INT it gets, and on a MISSION_ACK
  UNSUPPORTED during an upload it toggles and asks again) → after the last item
  MISSION_ACK ACCEPTED. Items with another seq than the expected one are ignored (the request
  is repeated every 250 ms); 5 s without a message aborts ("Operation timeout"). Count 0
  clears the type; count above capacity → NO_SPACE; unknown mission types have capacity 0.
  An invalid item ends the transfer with PX4's code (UNSUPPORTED_FRAME, UNSUPPORTED,
  INVALID_PARAM1); a fence/rally command in a mission, a polygon vertex count < 3 or an item of
  another mission type → ERROR. Only one upload at a time over all links (ERROR otherwise).
- Download: MISSION_REQUEST_LIST → MISSION_COUNT; each MISSION_REQUEST(_INT) for the next (or
  the same again) seq → the item; any other seq → MISSION_ACK ERROR; the client's final
  MISSION_ACK ends it. Works in every flight mode, armed or not.
- MISSION_CLEAR_ALL (type 0/1/2/255) → ACCEPTED; MISSION_SET_CURRENT; MISSION_CURRENT at 1 Hz.

A new mission's current item is the one marked ``current`` or else 0 (PX4's navigator moves an
unset current item to 0 right after the upload). The navigator's progress comes back through
``mission_result`` (:meth:`MissionManager.update`): the current item, MISSION_ITEM_REACHED and
MISSION_CURRENT's mission_state (NO_MISSION, NOT_STARTED, ACTIVE, PAUSED, COMPLETE).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

from fcu.mission.items import (
    CMD_DO_LAND_START,
    CMD_NAV_LAND,
    CMD_NAV_RALLY_POINT,
    CMD_NAV_VTOL_LAND,
    FENCE_COMMANDS,
    MAV_MISSION_ACCEPTED,
    MAV_MISSION_ERROR,
    MAV_MISSION_INVALID,
    MAV_MISSION_NO_SPACE,
    MAV_MISSION_OPERATION_CANCELLED,
    MAV_MISSION_UNSUPPORTED,
    MISSION_TYPE_FENCE,
    MISSION_TYPE_MISSION,
    MISSION_TYPE_RALLY,
    POLYGON_COMMANDS,
    StoredItem,
    WireItem,
    as_fence_point,
    format_item,
    parse_item,
)
from fcu.mission.store import MissionStore, crc32part

PROTOCOL_TIMEOUT_US = 5_000_000
"""MAVLINK_MISSION_PROTOCOL_TIMEOUT_DEFAULT: a transfer without traffic for this long is dropped."""
RETRY_TIMEOUT_US = 250_000
"""MAVLINK_MISSION_RETRY_TIMEOUT_DEFAULT: an unanswered item request is repeated after this."""
MISSION_CURRENT_INTERVAL_US = 1_000_000

COMP_ID_ALL = 0
COMP_ID_MISSIONPLANNER = 190
UINT16_MAX = 0xFFFF

SEVERITY_CRITICAL = 2
SEVERITY_INFO = 6

# MISSION_STATE / MISSION_MODE (MISSION_CURRENT extensions)
MISSION_STATE_NO_MISSION = 1
MISSION_STATE_NOT_STARTED = 2
MISSION_STATE_ACTIVE = 3
MISSION_STATE_PAUSED = 4
MISSION_STATE_COMPLETE = 5
MISSION_MODE_ACTIVE = 1
MISSION_MODE_SUSPENDED = 2


class WpmState(IntEnum):
    IDLE = 0
    SENDLIST = 1
    GETLIST = 2


@dataclass(frozen=True, slots=True)
class AckOut:
    target_system: int
    target_component: int
    type: int
    mission_type: int
    opaque_id: int = 0


@dataclass(frozen=True, slots=True)
class CountOut:
    target_system: int
    target_component: int
    count: int
    mission_type: int
    opaque_id: int = 0


@dataclass(frozen=True, slots=True)
class RequestOut:
    """MISSION_REQUEST_INT when ``is_int`` else MISSION_REQUEST."""

    target_system: int
    target_component: int
    seq: int
    mission_type: int
    is_int: bool


@dataclass(frozen=True, slots=True)
class ItemOut:
    """MISSION_ITEM_INT when ``item.is_int`` else MISSION_ITEM."""

    target_system: int
    target_component: int
    item: WireItem


@dataclass(frozen=True, slots=True)
class CurrentOut:
    seq: int
    total: int
    mission_state: int
    mission_mode: int
    mission_id: int
    fence_id: int
    rally_points_id: int


@dataclass(frozen=True, slots=True)
class ReachedOut:
    """MISSION_ITEM_REACHED."""

    seq: int


Output = AckOut | CountOut | RequestOut | ItemOut | CurrentOut | ReachedOut


class MissionManager:
    """One link's mission protocol endpoint.

    Args:
        store: the vehicle's plan storage (shared by all links).
        sysid, compid: this vehicle's ids (messages must target sysid and compid, 0 or 190);
            update the attributes when MAV_SYS_ID/MAV_COMP_ID change.
    """

    def __init__(self, store: MissionStore, sysid: int = 1, compid: int = 1) -> None:
        self.store = store
        self.sysid = sysid
        self.compid = compid
        self.state = WpmState.IDLE
        self.mission_type = MISSION_TYPE_MISSION
        self.int_mode = False
        self.time_last_recv_us = 0
        self.time_last_sent_us = 0
        self.transfer_seq = 0
        self.transfer_count = 0
        self.transfer_partner = (0, 0)
        self.transfer_current_seq = -1
        self.transfer_crc32 = 0
        self._transfer_items: list[StoredItem] = []
        self._transfer_land_start = -1
        self._transfer_land = -1
        self._next_current_us = 0
        self._last_current: tuple[int, int] | None = None
        self._last_reached: tuple[int, int] = (0, -1)
        self.outbox: list[Output] = []
        self.texts: list[tuple[str, int]] = []

    # --- helpers ---------------------------------------------------------------------------

    def _targets_us(self, target_system: int, target_component: int) -> bool:
        return target_system == self.sysid and target_component in (self.compid, COMP_ID_MISSIONPLANNER,
                                                                    COMP_ID_ALL)

    def _ack(self, dest: tuple[int, int], result: int, opaque_id: int = 0) -> None:
        self.outbox.append(AckOut(dest[0], dest[1], result, self.mission_type, opaque_id))

    def _text(self, text: str, severity: int = SEVERITY_CRITICAL) -> None:
        self.texts.append((text, severity))

    def _idle(self) -> None:
        self.state = WpmState.IDLE

    def _count(self) -> int:
        return self.store.count(self.mission_type)

    def _send_request(self, seq: int, now_us: int) -> None:
        if seq < self.store.max_count(self.mission_type):
            self.time_last_sent_us = now_us
            p = self.transfer_partner
            self.outbox.append(RequestOut(p[0], p[1], seq, self.mission_type, self.int_mode))
        else:
            self._text("ERROR: Waypoint index exceeds list capacity")

    def _send_item(self, seq: int, now_us: int) -> None:
        it = self.store.item(self.mission_type, seq)
        p = self.transfer_partner
        if it is None:
            self._ack(p, MAV_MISSION_ERROR)
            return
        self.time_last_sent_us = now_us
        current = self.mission_type == MISSION_TYPE_MISSION and self.store.current_seq == seq
        w = format_item(it, seq, self.int_mode, self.mission_type, current)
        self.outbox.append(ItemOut(p[0], p[1], w))

    # --- messages --------------------------------------------------------------------------

    def on_mission_count(self, src: tuple[int, int], target_system: int, target_component: int, count: int,
                         mission_type: int, now_us: int) -> None:
        if not self._targets_us(target_system, target_component):
            return
        store = self.store
        if self.state == WpmState.IDLE:
            self.time_last_recv_us = now_us
            if store.transfer_in_progress:
                self._ack(src, MAV_MISSION_ERROR)
                return
            store.transfer_in_progress = True
            self.transfer_partner = src
            self.mission_type = mission_type
            self.transfer_crc32 = 0
            if count > store.max_count(mission_type):
                self._ack(src, MAV_MISSION_NO_SPACE)
                store.transfer_in_progress = False
                return
            if count == 0:
                store.clear(mission_type)
                self._ack(src, MAV_MISSION_ACCEPTED)
                store.transfer_in_progress = False
                return
            if mission_type not in (MISSION_TYPE_MISSION, MISSION_TYPE_FENCE, MISSION_TYPE_RALLY):
                store.transfer_in_progress = False
                self._ack(src, MAV_MISSION_INVALID)
                return
            self.state = WpmState.GETLIST
            self.transfer_seq = 0
            self.transfer_count = count
            self.transfer_current_seq = -1
            self._transfer_items = []
            self._transfer_land_start = -1
            self._transfer_land = -1
        elif self.state == WpmState.GETLIST:
            self.time_last_recv_us = now_us
            if src != self.transfer_partner:
                self._ack(src, MAV_MISSION_ERROR)
                return
            if self.transfer_seq != 0:
                self._text("WPM: REJ. CMD: Busy")
                self._ack(self.transfer_partner, MAV_MISSION_ERROR)
                return
        else:
            self._text("WPM: IGN MISSION_COUNT: Busy")
            self._ack(src, MAV_MISSION_ERROR)
            return
        self._send_request(self.transfer_seq, now_us)

    def on_mission_item(self, src: tuple[int, int], target_system: int, target_component: int, w: WireItem,
                        now_us: int) -> None:
        """MISSION_ITEM (``w.is_int`` False) or MISSION_ITEM_INT (True)."""
        self.int_mode = w.is_int
        if not self._targets_us(target_system, target_component):
            return
        if src != self.transfer_partner:
            self._text("REJ. MIS ITEM: partner id mismatch")
            return
        partner = self.transfer_partner
        if w.mission_type != self.mission_type:
            self._ack(partner, MAV_MISSION_ERROR)
            return
        if self.state == WpmState.GETLIST:
            self.time_last_recv_us = now_us
            if w.seq != self.transfer_seq:
                return
        elif self.state == WpmState.IDLE:
            if self.transfer_seq == w.seq + 1:
                self._ack(partner, MAV_MISSION_ACCEPTED, self.transfer_crc32)
            else:
                self._text("IGN MISSION_ITEM: No transfer")
                self._ack(partner, MAV_MISSION_ERROR)
            return
        else:
            self._text("IGN MISSION_ITEM: Busy")
            self._ack(partner, MAV_MISSION_ERROR)
            return
        store = self.store
        result, it = parse_item(w, self.int_mode)
        if result != MAV_MISSION_ACCEPTED or it is None:
            self._text("IGN MISSION_ITEM: Invalid item")
            self._ack(partner, result)
            self._idle()
            store.transfer_in_progress = False
            return
        self.transfer_crc32 = crc32part(w.crc_bytes(), self.transfer_crc32)
        failed = False
        if self.mission_type == MISSION_TYPE_MISSION:
            if it.nav_cmd in FENCE_COMMANDS or it.nav_cmd == CMD_NAV_RALLY_POINT:
                failed = True
            else:
                self._transfer_items.append(it)
                if it.nav_cmd == CMD_DO_LAND_START and self._transfer_land_start == -1:
                    self._transfer_land_start = w.seq
                if it.nav_cmd in (CMD_NAV_LAND, CMD_NAV_VTOL_LAND) and self._transfer_land == -1:
                    self._transfer_land = w.seq
                    if self._transfer_land_start == -1:
                        self._transfer_land_start = self._transfer_land
        elif self.mission_type == MISSION_TYPE_FENCE:
            if it.nav_cmd in POLYGON_COMMANDS and it.u16 < 3:
                failed = True
            else:
                self._transfer_items.append(as_fence_point(it))
        else:
            self._transfer_items.append(it)
        if failed:
            self._ack(partner, MAV_MISSION_ERROR)
            self._idle()
            store.transfer_in_progress = False
            return
        if w.current:
            self.transfer_current_seq = w.seq
        self.transfer_seq = w.seq + 1
        if self.transfer_seq == self.transfer_count:
            if self.transfer_crc32 != store.crc32(self.mission_type) or \
                    store.count(self.mission_type) != self.transfer_count:
                store.replace(self.mission_type, self._transfer_items, self.transfer_crc32,
                              max(self.transfer_current_seq, 0), self._transfer_land_start,
                              self._transfer_land)
            self._transfer_items = []
            self._idle()
            self._ack(partner, MAV_MISSION_ACCEPTED, self.transfer_crc32)
            store.transfer_in_progress = False
        else:
            self._send_request(self.transfer_seq, now_us)

    def on_mission_request_list(self, src: tuple[int, int], target_system: int, target_component: int,
                                mission_type: int, now_us: int) -> None:
        if not self._targets_us(target_system, target_component):
            return
        if self.transfer_seq == self._count():
            self._idle()
        again = (self.state == WpmState.SENDLIST and mission_type == self.mission_type
                 and src == self.transfer_partner)
        if self.state == WpmState.IDLE or again:
            self.time_last_recv_us = now_us
            self.state = WpmState.SENDLIST
            self.mission_type = mission_type
            self.transfer_seq = 0
            self.transfer_count = self._count()
            self.transfer_partner = src
            self.time_last_sent_us = now_us
            self.outbox.append(CountOut(src[0], src[1], self.transfer_count, mission_type,
                                        self.store.crc32(mission_type)))
        else:
            self._text("Mission download request ignored, already active", SEVERITY_INFO)

    def on_mission_request(self, src: tuple[int, int], target_system: int, target_component: int, seq: int,
                           mission_type: int, is_int: bool, now_us: int) -> None:
        """MISSION_REQUEST (``is_int`` False) or MISSION_REQUEST_INT (True)."""
        self.int_mode = is_int
        if not self._targets_us(target_system, target_component):
            return
        if src != self.transfer_partner:
            self._text("WPM: REJ. CMD: partner id mismatch")
            return
        if self.state == WpmState.SENDLIST:
            if mission_type != self.mission_type:
                return
            self.time_last_recv_us = now_us
            if seq == self.transfer_seq and self.transfer_seq < self.transfer_count:
                self.transfer_seq += 1
            elif seq != self.transfer_seq - 1:
                self._idle()
                self._ack(self.transfer_partner, MAV_MISSION_ERROR)
                self._text("WPM: REJ. CMD: Req. WP was unexpected")
                return
            if seq < self._count():
                self._send_item(seq, now_us)
            else:
                self._idle()
                self._ack(self.transfer_partner, MAV_MISSION_ERROR)
                self._text("WPM: REJ. CMD: Req. WP was unexpected")
        elif self.state == WpmState.GETLIST:
            self._text("WPM: REJ. CMD: Busy")

    def on_mission_ack(self, src: tuple[int, int], target_system: int, target_component: int, ack_type: int,
                       mission_type: int, now_us: int) -> None:
        if not self._targets_us(target_system, target_component):
            return
        if src != self.transfer_partner:
            self._text("REJ. WP CMD: partner id mismatch")
            return
        if self.state == WpmState.SENDLIST and mission_type == self.mission_type:
            self.time_last_recv_us = now_us
            self._idle()
        elif self.state == WpmState.GETLIST:
            if ack_type == MAV_MISSION_UNSUPPORTED:
                self.int_mode = not self.int_mode
                self._send_request(self.transfer_seq, now_us)
            elif ack_type == MAV_MISSION_OPERATION_CANCELLED:
                self._idle()
                self.store.transfer_in_progress = False

    def on_mission_clear_all(self, src: tuple[int, int], target_system: int, target_component: int,
                             mission_type: int, now_us: int) -> None:
        if not self._targets_us(target_system, target_component):
            return
        if self.state != WpmState.IDLE:
            self._text("WPM: IGN CLEAR CMD: Busy")
            return
        self.time_last_recv_us = now_us
        self.mission_type = mission_type
        self.store.clear(mission_type)
        self._ack(src, MAV_MISSION_ACCEPTED)

    def on_mission_set_current(self, target_system: int, target_component: int, seq: int,
                               now_us: int) -> None:
        if not self._targets_us(target_system, target_component):
            return
        if self.state != WpmState.IDLE:
            self._text("WPM: IGN WP CURR CMD: Busy")
            return
        self.time_last_recv_us = now_us
        if not self.store.set_current(seq):
            self._text("WPM: WP CURR CMD: Not in list")

    # --- time ------------------------------------------------------------------------------

    def update(self, now_us: int, mission_active: bool = False, send_current: bool = True,
               result=None, in_mission: bool = False) -> None:
        """Periodic part (PX4 ``send()``): MISSION_CURRENT at 1 Hz and at once when the current
        item changes, MISSION_ITEM_REACHED when the navigator reaches an item, request retries,
        timeouts.

        ``mission_active``: nav_state is AUTO_MISSION/TAKEOFF/LAND (MISSION_CURRENT mode field);
        ``in_mission``: nav_state is AUTO_MISSION; ``result``: the navigator's latest
        ``mission_result`` (:class:`fcu.msg.mission.MissionResult`) or None.
        """
        store = self.store
        count = store.count(MISSION_TYPE_MISSION)
        crc = store.crc32(MISSION_TYPE_MISSION)
        ours = result is not None and result.mission_id == crc and result.seq_total == count
        if ours and result.seq_reached >= 0 and (crc, result.seq_reached) != self._last_reached:
            self._last_reached = (crc, result.seq_reached)
            self.outbox.append(ReachedOut(result.seq_reached))
        if ours:
            store.track_current(result.seq_current)
        if count == 0:
            state = MISSION_STATE_NO_MISSION
        elif ours and result.complete:
            state = MISSION_STATE_COMPLETE
        elif in_mission:
            state = MISSION_STATE_ACTIVE
        elif ours and result.started:
            state = MISSION_STATE_PAUSED
        else:
            state = MISSION_STATE_NOT_STARTED
        key = (store.current_seq, state)
        if send_current and (now_us >= self._next_current_us or key != self._last_current):
            self._next_current_us = now_us + MISSION_CURRENT_INTERVAL_US
            self._last_current = key
            self.outbox.append(CurrentOut(
                store.current_seq & 0xFFFF, count if count > 0 else UINT16_MAX, state,
                MISSION_MODE_ACTIVE if mission_active else MISSION_MODE_SUSPENDED,
                crc, store.crc32(MISSION_TYPE_FENCE), store.crc32(MISSION_TYPE_RALLY)))
        if (self.state == WpmState.GETLIST and self.time_last_sent_us > 0
                and now_us - self.time_last_sent_us > RETRY_TIMEOUT_US):
            self._send_request(self.transfer_seq, now_us)
        elif (self.state != WpmState.IDLE and self.time_last_recv_us > 0
              and now_us - self.time_last_recv_us > PROTOCOL_TIMEOUT_US):
            self._text("Operation timeout")
            self._idle()
            store.transfer_in_progress = False
        elif self.state == WpmState.IDLE:
            self.time_last_sent_us = 0
            self.time_last_recv_us = 0

    def take_outbox(self) -> list[Output]:
        out, self.outbox = self.outbox, []
        return out

    def take_texts(self) -> list[tuple[str, int]]:
        out, self.texts = self.texts, []
        return out
