"""``mavlink_tx``: sends every link's streams at their rates, plus the event-driven traffic.

Per link and tick: AUTOPILOT_VERSION once at start on serial links, HEARTBEAT (fixed 1 Hz),
the due streams (:mod:`fcu.mavlink.streams`), the paced PARAM_VALUE list transfer.
On every link: STATUSTEXT for each ``mavlink_log``, COMMAND_ACK for each
``vehicle_command_ack`` (target = the command's sender), PARAM_VALUE for parameters changed
since the last tick (``Parameters.take_changed``), except on the link whose PARAM_SET already
echoed it. The streamer must be the only caller of ``take_changed``.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

from pymavlink.dialects.v20 import common as mavlink2

from fcu.bus import Bus
from fcu.mavlink import param_protocol as pp
from fcu.mavlink.link import MavlinkLink
from fcu.mavlink.receiver import send_param
from fcu.mavlink.streams import UNLIMITED, StreamEncoder
from fcu.msg import topics
from fcu.params import Parameters

log = logging.getLogger("fcu.mavlink")

HEARTBEAT_INTERVAL_US = 1_000_000
PARAMS_PER_10MS_FAST = 20
PARAMS_PER_10MS_SERIAL = 3
VEHICLE_CMD_PX4_INTERNAL_START = 65000
STATUSTEXT_LEN = 50


class MavlinkStreamer:
    """Module ``mavlink_tx`` (400 Hz). Args as :class:`fcu.mavlink.receiver.MavlinkReceiver`."""

    name = "mavlink_tx"
    rate_hz = 400.0

    def __init__(self, bus: Bus, params: Parameters, links: Sequence[MavlinkLink]) -> None:
        self.bus = bus
        self.params = params
        self.links = list(links)
        self.encoder = StreamEncoder(bus, params, mavlink2.MAVLink(None))
        self._log_sub = bus.subscribe(topics.mavlink_log)
        self._ack_sub = bus.subscribe(topics.vehicle_command_ack)
        self._param_gen = -1
        self._statustext_id = 0

    def _refresh_params(self) -> None:
        p = self.params
        if p.generation == self._param_gen:
            return
        self._param_gen = p.generation
        sysid, compid = int(p["MAV_SYS_ID"]), int(p["MAV_COMP_ID"])
        for link in self.links:
            link.mav.srcSystem = sysid
            link.mav.srcComponent = compid

    def update(self, now_us: int) -> None:
        self._refresh_params()
        links = self.links
        if self._log_sub.updated():
            while (entry := self._log_sub.update()) is not None:
                for link in links:
                    self._send_statustext(link, entry.severity, entry.text)
        if self._ack_sub.updated():
            while (ack := self._ack_sub.update()) is not None:
                if ack.command >= VEHICLE_CMD_PX4_INTERNAL_START:
                    continue
                for link in links:
                    link.send(link.mav.command_ack_encode(
                        ack.command, int(ack.result), int(ack.result_param1) & 0xFF, int(ack.result_param2),
                        ack.target_system & 0xFF, ack.target_component & 0xFF))
        if self.params.changed:
            for name in self.params.take_changed():
                for link in links:
                    if name in link.param_echoed:
                        link.param_echoed.discard(name)
                    else:
                        send_param(link, self.params, name)
        for link in links:
            if not link.version_sent:
                link.version_sent = True
                link.send(self.encoder.autopilot_version(link.mav.srcSystem))
            if now_us >= link.heartbeat_next_us:
                nxt = link.heartbeat_next_us + HEARTBEAT_INTERVAL_US
                link.heartbeat_next_us = nxt if nxt > now_us else now_us + HEARTBEAT_INTERVAL_US
                self._send(link, "HEARTBEAT", now_us)
            if now_us >= link.next_due_us:
                self._streams(link, now_us)
            if link.params.index is not None:
                self._param_transfer(link, now_us)

    def _send(self, link: MavlinkLink, name: str, now_us: int) -> bool:
        try:
            msg = self.encoder.encode(name, now_us)
            if msg is None:
                return False
            link.send(msg)
        except Exception:
            link.stats.tx_encode_errors += 1
            log.exception("%s: encoding %s", link.name, name)
            return False
        return True

    def _streams(self, link: MavlinkLink, now_us: int) -> None:
        bus = self.bus
        next_due = now_us + HEARTBEAT_INTERVAL_US
        for slot in link.slots.values():
            rate = slot.rate_hz
            if rate == 0.0:
                continue
            if rate == UNLIMITED:
                gen = bus.generation(slot.stream.on_update) if slot.stream.on_update is not None else -2
                if gen != slot.last_generation and self._send(link, slot.stream.name, now_us):
                    slot.last_generation = gen
                next_due = now_us
                continue
            if now_us >= slot.next_due_us:
                topic = slot.stream.on_update
                if topic is None:
                    self._send(link, slot.stream.name, now_us)
                else:
                    gen = bus.generation(topic)
                    if gen != slot.last_generation and self._send(link, slot.stream.name, now_us):
                        slot.last_generation = gen
                nd = slot.next_due_us + slot.interval_us
                slot.next_due_us = nd if nd > now_us else now_us + slot.interval_us
            if slot.next_due_us < next_due:
                next_due = slot.next_due_us
        link.next_due_us = next_due

    def _send_statustext(self, link: MavlinkLink, severity: int, text: str) -> None:
        data = text.encode("utf-8", "replace")
        if len(data) <= STATUSTEXT_LEN:
            link.send(link.mav.statustext_encode(int(severity), data, 0, 0))
            return
        self._statustext_id = self._statustext_id % 65535 + 1
        chunks = [data[i:i + STATUSTEXT_LEN] for i in range(0, len(data), STATUSTEXT_LEN)]
        for seq, chunk in enumerate(chunks):
            link.send(link.mav.statustext_encode(int(severity), chunk, self._statustext_id, seq))

    def _param_transfer(self, link: MavlinkLink, now_us: int) -> None:
        """PX4's list transfer: the hash first (index −1), then every parameter in index order,
        at most 20 per 10 ms (3 on serial links)."""
        t = link.params
        per_10ms = PARAMS_PER_10MS_SERIAL if link.transport.is_serial else PARAMS_PER_10MS_FAST
        t.credit = min(float(per_10ms), t.credit + (now_us - t.last_us) * per_10ms / 10_000.0)
        t.last_us = now_us
        params = self.params
        count = len(params)
        while t.credit >= 1.0 and t.index is not None:
            t.credit -= 1.0
            if t.index < 0:
                link.send_frame(pp.pack_param_value(link.mav, pp.HASH_PARAM_ID, pp.hash_raw(params),
                                                    pp.MAV_PARAM_TYPE_UINT32, count, -1))
                t.index = 0
                continue
            if t.index >= count:
                t.index = None
                break
            send_param(link, params, params.name_at(t.index))
            t.index += 1
            if t.index >= count:
                t.index = None
