"""MAVLink 2 message signing as PX4 does it (``MAV_SIGN_CFG``, SETUP_SIGNING, the key file).

* The key arrives in SETUP_SIGNING over a secure link (PX4: USB; here every serial
  transport: ``serial://``, ``pty://``), addressed to us or broadcast, and is stored as PX4
  stores it: ``mavlink/mavlink-signing-key.bin`` beside the parameter file, 40 bytes (32-byte
  key, little-endian uint64 timestamp), file 0600 in a 0700 directory; the timestamp is written
  again on close. An all-zero key with timestamp 0 removes it ("MAVLink signing disabled").
* ``MAV_SIGN_CFG`` 0: signing off (nothing signed, everything accepted); 1: with a key, every
  outgoing frame is signed and unsigned input is accepted on secure links only; 2: unsigned
  input is rejected on every link. RADIO_STATUS, ADSB_VEHICLE and COLLISION are accepted
  unsigned always (PX4 ``MavlinkSignControl::accept_unsigned``).
* Outgoing: the link id is the link's index (PX4: the instance), the timestamp counts 10 µs
  since 2015-01-01 and only increases (the start value is the later of the wall clock given at
  start and the stored timestamp).
* Incoming (C library order, not pymavlink's): the signature is checked **first**; only a
  frame signed with our key can then be refused as a replay (timestamp not above the last one
  of its (link id, sysid, compid) stream) or as a stale new stream (more than one minute
  behind our timestamp), and only an accepted frame records its timestamp. A forged frame
  with a future timestamp therefore cannot lock the real sender out.

Every decision is counted in :class:`SigningStats`; refused frames reach no handler (the
receiver counts them as ``rx_bad_signature``).
"""

from __future__ import annotations

import logging
import os
import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from hashlib import sha256
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink2

from fcu.mavlink.wire import sign_frame
from fcu.params import Parameters

log = logging.getLogger("fcu.mavlink.signing")

KEY_FILE = Path("mavlink") / "mavlink-signing-key.bin"
"""Where the key lives relative to the parameter file's directory (PX4: on the SD card)."""
KEY_LEN = 32
_TS = struct.Struct("<Q")

SIGN_CFG_DISABLED = 0
SIGN_CFG_NON_USB = 1
SIGN_CFG_ALWAYS = 2

UNSIGNED_ALLOWED = frozenset((mavlink2.MAVLINK_MSG_ID_RADIO_STATUS, mavlink2.MAVLINK_MSG_ID_ADSB_VEHICLE,
                              mavlink2.MAVLINK_MSG_ID_COLLISION))
NEW_STREAM_WINDOW = 6_000_000
"""A new stream's timestamp may be at most one minute (10 µs units) behind ours."""
MAX_STREAMS = 64
EPOCH_2015_S = 1420070400

def timestamp_of_unix(unix_s: float) -> int:
    """MAVLink signing time (10 µs since 2015-01-01 UTC) of a Unix time."""
    return max(0, int((unix_s - EPOCH_2015_S) * 100_000))


@dataclass(slots=True)
class SigningStats:
    """Counters of the signing path (all links together).

    Attributes:
        signed_out: frames signed on the way out.
        accepted: signed frames whose signature and timestamp were good.
        bad_signature: signed frames whose signature did not match our key (wrong key,
            tampered, forged).
        replayed: good signature, timestamp not above the stream's last (replay, reorder).
        stale: good signature, a new stream more than a minute behind our time.
        streams_full: good signature, a new stream while the stream table was full.
        unsigned_accepted, unsigned_rejected: unsigned frames let through / refused.
        setup_accepted, setup_rejected: SETUP_SIGNING messages applied / refused.
    """

    signed_out: int = 0
    accepted: int = 0
    bad_signature: int = 0
    replayed: int = 0
    stale: int = 0
    streams_full: int = 0
    unsigned_accepted: int = 0
    unsigned_rejected: int = 0
    setup_accepted: int = 0
    setup_rejected: int = 0


def load_key(path: Path) -> tuple[bytes, int] | None:
    """(key, timestamp) from a PX4 key file; None if missing, short or all zero."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    if len(data) < KEY_LEN + _TS.size:
        return None
    key, (ts,) = data[:KEY_LEN], _TS.unpack_from(data, KEY_LEN)
    if ts == 0 and not any(key):
        return None
    return key, ts


def save_key(path: Path, key: bytes, timestamp: int) -> None:
    """Write the key file (0700 directory, 0600 file, replaced atomically)."""
    path.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    try:
        os.write(fd, bytes(key[:KEY_LEN]).ljust(KEY_LEN, b"\0") + _TS.pack(timestamp & (2**64 - 1)))
        os.fsync(fd)
    finally:
        os.close(fd)
    os.replace(tmp, path)


class LinkSigner:
    """One link's view of the signing state: its link id, whether it is secure, the callbacks
    its pymavlink codec calls while parsing. ``sign(frame)`` is what the link calls per frame."""

    __slots__ = ("signing", "link_id", "secure", "_sig_failed")

    def __init__(self, signing: MavlinkSigning, link_id: int, secure: bool) -> None:
        self.signing = signing
        self.link_id = link_id & 0xFF
        self.secure = secure
        self._sig_failed = False

    def sign(self, frame: bytes) -> bytes:
        s = self.signing
        key = s.key
        if key is None:
            return frame
        s.stats.signed_out += 1
        return sign_frame(frame, key, self.link_id, s.next_timestamp())

    def check_signature(self, msgbuf: bytearray, sysid: int, compid: int) -> bool:
        """pymavlink's ``MAVLink.check_signature`` hook, in the C library's order."""
        ok = self.signing.verify(bytes(msgbuf), sysid, compid)
        self._sig_failed = not ok
        return ok

    def accept_unsigned(self, _mav: object, msg_id: int) -> bool:
        """pymavlink's ``allow_unsigned_callback``: PX4's ``accept_unsigned`` for this link
        (also asked after a failed signature, which is then not counted as unsigned)."""
        failed, self._sig_failed = self._sig_failed, False
        s = self.signing
        ok = msg_id in UNSIGNED_ALLOWED or (s.sign_cfg == SIGN_CFG_NON_USB and self.secure)
        if not failed:
            if ok:
                s.stats.unsigned_accepted += 1
            else:
                s.stats.unsigned_rejected += 1
        return ok


class MavlinkSigning:
    """The vehicle's signing state, shared by its links (PX4's ``MavlinkSignControl`` plus the
    global stream table).

    Args:
        params: the store (``MAV_SIGN_CFG``).
        key_file: the key file (``<parameter dir>/mavlink/mavlink-signing-key.bin``); None = the
            key is kept in memory only.
        time_us: the run's clock (µs); outgoing timestamps advance with it.
        start_timestamp: signing time at start (:func:`timestamp_of_unix` of the wall clock;
            the hil layer reads it, ``fcu`` never does).

    ``attach(links)`` gives each link its :class:`LinkSigner`; ``refresh()`` (on every parameter
    change, from the receiver) turns signing on or off on the links' codecs.
    """

    def __init__(self, params: Parameters, key_file: Path | None = None,
                 time_us: Callable[[], int] = lambda: 0, start_timestamp: int = 0) -> None:
        self.params = params
        self.key_file = key_file
        self.stats = SigningStats()
        self._time_us = time_us
        self.stored_key: bytes | None = None
        stored_ts = 0
        loaded = load_key(key_file) if key_file is not None else None
        if loaded is not None:
            self.stored_key, stored_ts = loaded
        self._base = max(start_timestamp, stored_ts) - time_us() // 10
        self._last = 0
        self.key: bytes | None = None
        """The key in use: the stored key while MAV_SIGN_CFG > 0, else None."""
        self.sign_cfg = SIGN_CFG_DISABLED
        self.streams: dict[tuple[int, int, int], int] = {}
        self.signers: list[tuple[object, LinkSigner]] = []

    def attach(self, links: Sequence[object]) -> None:
        """Give every link (index = link id) a signer and apply the current state."""
        self.signers = [(link, LinkSigner(self, i, bool(link.transport.is_serial)))
                        for i, link in enumerate(links)]
        self.refresh()

    def refresh(self) -> None:
        """Apply MAV_SIGN_CFG and the stored key to every link's codec."""
        cfg = int(self.params["MAV_SIGN_CFG"]) if "MAV_SIGN_CFG" in self.params else 0
        self.sign_cfg = cfg
        key = self.stored_key if cfg != SIGN_CFG_DISABLED else None
        self.key = key
        for link, signer in self.signers:
            sig = link.mav.signing
            sig.secret_key = key
            sig.sign_outgoing = False
            sig.allow_unsigned_callback = signer.accept_unsigned if key is not None else None
            link.mav.check_signature = signer.check_signature
            link.signer = signer if key is not None else None

    # --- time ----------------------------------------------------------------------------

    def current_timestamp(self) -> int:
        t = self._base + self._time_us() // 10
        return t if t > self._last else self._last

    def next_timestamp(self) -> int:
        """A timestamp above every one used or accepted so far."""
        t = self._base + self._time_us() // 10
        if t <= self._last:
            t = self._last + 1
        self._last = t
        return t

    # --- incoming ------------------------------------------------------------------------

    def verify(self, frame: bytes, sysid: int, compid: int) -> bool:
        """Signature first, then the stream's timestamp; records the timestamp only when both
        pass. ``frame`` is a complete signed frame."""
        key = self.key
        stats = self.stats
        if key is None or len(frame) < 13 + 12:
            stats.bad_signature += 1
            return False
        if sha256(key + frame[:-6]).digest()[:6] != frame[-6:]:
            stats.bad_signature += 1
            return False
        link_id = frame[-13]
        ts = int.from_bytes(frame[-12:-6], "little")
        stream = (link_id, sysid, compid)
        last = self.streams.get(stream)
        if last is not None:
            if ts <= last:
                stats.replayed += 1
                return False
        else:
            if ts + NEW_STREAM_WINDOW < self.current_timestamp():
                stats.stale += 1
                return False
            if len(self.streams) >= MAX_STREAMS:
                stats.streams_full += 1
                return False
        self.streams[stream] = ts
        if ts > self._last:
            self._last = ts
        stats.accepted += 1
        return True

    # --- SETUP_SIGNING -------------------------------------------------------------------

    def on_setup_signing(self, link: object, msg: mavlink2.MAVLink_message, sysid: int) -> str | None:
        """Apply a SETUP_SIGNING received on ``link``; returns the STATUSTEXT to send (None:
        not for us). Accepted only on a secure (serial/USB) link and if addressed to ``sysid``
        or broadcast."""
        if msg.target_system not in (0, sysid):
            return None
        secure = any(lk is link and s.secure for lk, s in self.signers)
        if not secure:
            self.stats.setup_rejected += 1
            return "MAVLink signing: SETUP_SIGNING only accepted on USB/serial"
        key = bytes(bytearray(msg.secret_key))[:KEY_LEN].ljust(KEY_LEN, b"\0")
        ts = int(msg.initial_timestamp)
        self.stats.setup_accepted += 1
        disable = ts == 0 and not any(key)
        self.stored_key = None if disable else key
        if not disable and ts > self.current_timestamp():
            self._base += ts - self.current_timestamp()
        self.streams.clear()
        self._save(key, ts)
        self.refresh()
        if disable:
            return "MAVLink signing disabled"
        if self.sign_cfg == SIGN_CFG_DISABLED:
            return "MAVLink signing key accepted (MAV_SIGN_CFG 0: not in use)"
        return "MAVLink signing key accepted"

    def _save(self, key: bytes, ts: int) -> None:
        if self.key_file is None:
            return
        try:
            save_key(self.key_file, key, ts)
        except OSError as exc:
            log.error("cannot write the signing key file %s: %s", self.key_file, exc)

    def close(self) -> None:
        """Store the current timestamp with the key (PX4 does on graceful shutdown)."""
        if self.stored_key is not None:
            self._save(self.stored_key, self.current_timestamp())
