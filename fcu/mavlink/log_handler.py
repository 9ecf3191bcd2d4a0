"""Module ``mavlink_log_handler``: MAVLink log download (PX4 ``src/modules/mavlink/mavlink_log_handler.cpp``).

Answers LOG_REQUEST_LIST / LOG_REQUEST_DATA / LOG_ERASE / LOG_REQUEST_END on the link they came
on, from the logs under ``<run dir>/log`` (:func:`fcu.logger.files.list_logs`, numbered from 0,
oldest first). Per link, as PX4 per MAVLink instance:

* LOG_REQUEST_LIST scans the logs and streams LOG_ENTRY (id, num_logs, last_log_num, time_utc,
  size) for ids ``start..end`` clamped to the logs there are; with no log, one LOG_ENTRY with
  num_logs = 0.
* LOG_REQUEST_DATA (after a list) streams LOG_DATA of up to 90 bytes from ``ofs`` for ``count``
  bytes (clamped to the size listed); a LOG_DATA shorter than 90 bytes ends the transfer, so an
  offset at or beyond the end gets one LOG_DATA with count 0. A request for an id that does
  not exist, or before any list, is ignored (PX4 answers nothing).
* LOG_ERASE deletes every log (regular files of ``log/<dir>/``; symlinks are never followed)
  and the directories left empty; LOG_REQUEST_END stops any transfer.

``update`` sends at most :data:`MAX_PER_UPDATE` messages per link and tick, within the link's
byte budget (PX4 sends as much as the TX buffer takes).
"""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass, field
from pathlib import Path

from fcu.logger.files import LogFile, list_logs, log_root
from fcu.mavlink.link import MavlinkLink
from fcu.mavlink.wire import MessageSpec, spec

log = logging.getLogger("fcu.mavlink")

LOG_DATA_LEN = 90
MAX_PER_UPDATE = 16
_ENTRY = spec("LOG_ENTRY")
_DATA_SPEC = spec("LOG_DATA")
_DATA = MessageSpec(_DATA_SPEC.msg_id, "LOG_DATA", _DATA_SPEC.crc_extra, "<IHB90s")


@dataclass(slots=True)
class _LinkState:
    logs: list[LogFile] = field(default_factory=list)
    listing: bool = False
    next_entry: int = 0
    last_entry: int = 0
    sending: bool = False
    index: int = -1
    size: int = 0
    offset: int = 0
    remaining: int = 0
    file: object = None

    def close_file(self) -> None:
        if self.file is not None:
            try:
                self.file.close()
            except OSError:
                pass
            self.file = None


class MavlinkLogHandler:
    """The log download protocol on every link of ``receiver`` (a ``MavlinkReceiver``).

    Args:
        receiver: ``mavlink_rx``; the LOG_* messages are registered with it.
        run_dir: the run directory (logs in ``run_dir/log``).
    """

    name = "mavlink_log_handler"
    rate_hz = 400.0

    def __init__(self, receiver, run_dir: Path) -> None:
        self.receiver = receiver
        self.run_dir = Path(run_dir)
        self._states: dict[int, _LinkState] = {}
        self._links: dict[int, MavlinkLink] = {}
        for mtype, handler in (("LOG_REQUEST_LIST", self._on_list), ("LOG_REQUEST_DATA", self._on_data),
                               ("LOG_ERASE", self._on_erase), ("LOG_REQUEST_END", self._on_end)):
            receiver.add_handler(mtype, handler)

    def _for_us(self, msg) -> bool:
        r = self.receiver
        return msg.target_system in (0, r.sysid) and msg.target_component in (0, r.compid)

    def _state(self, link: MavlinkLink) -> _LinkState | None:
        return self._states.get(id(link))

    # --- requests --------------------------------------------------------------------------

    def _on_list(self, link: MavlinkLink, msg, now_us: int) -> None:
        if not self._for_us(msg):
            return
        old = self._states.get(id(link))
        if old is not None:
            old.close_file()
        st = _LinkState(logs=list_logs(self.run_dir))
        count = len(st.logs)
        if count:
            st.next_entry = min(msg.start, count - 1)
            st.last_entry = min(msg.end, count - 1)
        st.listing = True
        self._states[id(link)] = st
        self._links[id(link)] = link

    def _on_data(self, link: MavlinkLink, msg, now_us: int) -> None:
        if not self._for_us(msg):
            return
        st = self._state(link)
        if st is None or msg.id >= len(st.logs):
            return
        st.listing = False
        if st.index != msg.id or st.file is None:
            st.close_file()
            entry = st.logs[msg.id]
            st.index, st.size = msg.id, entry.size
            try:
                st.file = open(entry.path, "rb")  # noqa: SIM115 - kept open across updates
            except OSError as exc:
                log.warning("log download: cannot open %s: %s", entry.path, exc)
                st.file = None
        st.offset = msg.ofs
        st.remaining = 0 if msg.ofs >= st.size else min(st.size - msg.ofs, msg.count)
        st.sending = True

    def _on_erase(self, link: MavlinkLink, msg, now_us: int) -> None:
        if not self._for_us(msg):
            return
        for st in self._states.values():
            st.close_file()
        self._states.clear()
        erase_logs(self.run_dir)

    def _on_end(self, link: MavlinkLink, msg, now_us: int) -> None:
        if not self._for_us(msg):
            return
        st = self._states.pop(id(link), None)
        if st is not None:
            st.close_file()

    # --- sending ---------------------------------------------------------------------------

    def update(self, now_us: int) -> None:
        """Stream the pending LOG_ENTRY / LOG_DATA messages of every link."""
        for key, st in self._states.items():
            if not (st.listing or st.sending):
                continue
            link = self._links[key]
            for _ in range(MAX_PER_UPDATE):
                if link.tx_room(now_us) < 120:
                    break
                if st.listing:
                    self._send_entry(link, st)
                elif st.sending:
                    self._send_data(link, st)
                else:
                    break

    def _send_entry(self, link: MavlinkLink, st: _LinkState) -> None:
        count = len(st.logs)
        size = time_utc = 0
        if st.next_entry < count:
            entry = st.logs[st.next_entry]
            size, time_utc = entry.size & 0xFFFFFFFF, entry.time_utc & 0xFFFFFFFF
        link.send_payload(_ENTRY, _ENTRY.pack(time_utc, size, st.next_entry, count, st.last_entry))
        if st.next_entry >= st.last_entry:
            st.listing = False
        else:
            st.next_entry += 1

    def _send_data(self, link: MavlinkLink, st: _LinkState) -> None:
        n = min(st.remaining, LOG_DATA_LEN)
        data = b""
        if n and st.file is not None:
            try:
                st.file.seek(st.offset)
                data = st.file.read(n)
            except OSError:
                data = b""
        link.send_payload(_DATA, _DATA.pack(st.offset & 0xFFFFFFFF, st.index, len(data), data))
        st.offset += len(data)
        st.remaining -= len(data)
        if len(data) < LOG_DATA_LEN or st.remaining <= 0:
            st.sending = False

    def close(self) -> None:
        for st in self._states.values():
            st.close_file()
        self._states.clear()


def erase_logs(run_dir: Path) -> int:
    """Delete every log file under ``run_dir/log`` (regular files in its subdirectories; no
    symlink is followed or deleted through) and the subdirectories left empty; returns how
    many files were deleted."""
    root = log_root(run_dir)
    if not root.is_dir() or root.is_symlink():
        return 0
    deleted = 0
    for d in root.iterdir():
        if d.is_symlink() or not d.is_dir():
            continue
        for f in d.iterdir():
            if f.is_file() and not f.is_symlink():
                try:
                    f.unlink()
                    deleted += 1
                except OSError:
                    pass
        try:
            os.rmdir(d)
        except OSError:
            pass
    return deleted
