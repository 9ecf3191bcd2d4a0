"""Module ``mavlink_ftp``: PX4's MAVLink FTP server (``src/modules/mavlink/mavlink_ftp.cpp``).

FILE_TRANSFER_PROTOCOL requests addressed to us (target system/component ours or 0) are answered
on the link they came on, to the sender. The 251-byte payload is PX4's ``PayloadHeader``:
seq_number u16, session u8, opcode u8, size u8, req_opcode u8, burst_complete u8, padding u8,
offset u32, data[239]. The answer has seq_number + 1, req_opcode = the request's opcode and
opcode ACK (128) or NAK (129); a NAK's data[0] is the error code (:class:`Err`) and, for
``FAIL_ERRNO``, data[1] the errno (size 2, else 1). As PX4: one session per link (a second open is
``NO_SESSIONS_AVAILABLE``); a size above 239 is ``INVALID_DATA_SIZE``; an unknown opcode
``UNKNOWN_COMMAND``; EEXIST becomes ``FILE_EXISTS`` and ENOENT ``FILE_NOT_FOUND``; a repeated
request (its seq_number + 1 equals the last small answer's) gets that answer again; listings
number the directory entries as ``readdir`` does (``.`` and ``..`` first, sent as skip entries
``S``), files ``F<name>\\t<size>``, directories ``D<name>``, anything else (symlinks) ``S``; burst
reads stream ACK chunks until a NAK ``EOF``, marking ``burst_complete`` after 35 000 bytes.
CRC32 is NuttX ``crc32part`` over the whole file.

Sandbox: every path is taken relative to ``root`` (a leading ``/`` names the root, as PX4 puts
its root directory in front); a path with a ``..`` component, one that resolves (through
symlinks) outside the root, or the root itself as a target of remove/rename is refused with
``FILE_PROTECTED`` (PX4's answer for a path it will not touch), so nothing outside the root is
ever read, written, listed or deleted.
"""

from __future__ import annotations

import errno
import logging
import os
import struct
from dataclasses import dataclass
from enum import IntEnum
from pathlib import Path

from fcu.mavlink.link import MavlinkLink
from fcu.mavlink.param_protocol import crc32part
from fcu.mavlink.wire import MessageSpec, spec

log = logging.getLogger("fcu.mavlink")

MAX_DATA = 239
HEADER = struct.Struct("<HBBBBBBI")
_FTP_SPEC = spec("FILE_TRANSFER_PROTOCOL")
_FTP = MessageSpec(_FTP_SPEC.msg_id, "FILE_TRANSFER_PROTOCOL", _FTP_SPEC.crc_extra, "<BBB251s")
BURST_CHUNK_BYTES = 35_000
MAX_PER_UPDATE = 16
MAV_PROTOCOL_CAPABILITY_FTP = 32


class Op(IntEnum):
    NONE = 0
    TERMINATE_SESSION = 1
    RESET_SESSIONS = 2
    LIST_DIRECTORY = 3
    OPEN_FILE_RO = 4
    READ_FILE = 5
    CREATE_FILE = 6
    WRITE_FILE = 7
    REMOVE_FILE = 8
    CREATE_DIRECTORY = 9
    REMOVE_DIRECTORY = 10
    OPEN_FILE_WO = 11
    TRUNCATE_FILE = 12
    RENAME = 13
    CALC_FILE_CRC32 = 14
    BURST_READ_FILE = 15
    ACK = 128
    NAK = 129


class Err(IntEnum):
    NONE = 0
    FAIL = 1
    FAIL_ERRNO = 2
    INVALID_DATA_SIZE = 3
    INVALID_SESSION = 4
    NO_SESSIONS_AVAILABLE = 5
    EOF = 6
    UNKNOWN_COMMAND = 7
    FILE_EXISTS = 8
    FILE_PROTECTED = 9
    FILE_NOT_FOUND = 10


class _Refused(Exception):
    """A request answered with a NAK: ``code`` and, for FAIL_ERRNO, ``err``."""

    def __init__(self, code: Err, err: int = 0) -> None:
        super().__init__(code)
        self.code = code
        self.err = err


@dataclass(slots=True)
class Request:
    """A decoded payload header and its data."""

    seq: int
    session: int
    opcode: int
    size: int
    req_opcode: int
    burst_complete: int
    offset: int
    data: bytes

    @classmethod
    def decode(cls, payload: bytes) -> Request:
        payload = bytes(payload).ljust(HEADER.size + MAX_DATA, b"\x00")
        seq, session, opcode, size, req, burst, _, offset = HEADER.unpack_from(payload)
        return cls(seq, session, opcode, size, req, burst, offset, payload[HEADER.size:])

    def path(self) -> str:
        """The data as a C string (PX4 ``_data_as_cstring``: at most ``size`` bytes, up to a NUL)."""
        raw = self.data[:min(self.size, MAX_DATA - 1)]
        return raw.split(b"\x00", 1)[0].decode("utf-8", "replace")


def encode_payload(seq: int, session: int, opcode: int, req_opcode: int, offset: int, data: bytes,
                   burst_complete: int = 0) -> bytes:
    """A 251-byte payload (data zero-padded)."""
    return (HEADER.pack(seq & 0xFFFF, session, opcode, len(data), req_opcode, burst_complete, 0,
                        offset & 0xFFFFFFFF) + data).ljust(HEADER.size + MAX_DATA, b"\x00")


class Sandbox:
    """Maps FTP paths to host paths inside ``root``; refuses everything else."""

    def __init__(self, root: Path) -> None:
        self.root = Path(os.path.realpath(root))

    def resolve(self, ftp_path: str, allow_root: bool = True) -> Path:
        """The host path for ``ftp_path``; raises _Refused(FILE_PROTECTED) if it leaves the root
        (``..``, or a symlink anywhere on the way that points out)."""
        parts = [p for p in ftp_path.replace("\\", "/").split("/") if p not in ("", ".")]
        if any(p == ".." for p in parts):
            raise _Refused(Err.FILE_PROTECTED)
        path = self.root.joinpath(*parts)
        real = Path(os.path.realpath(path))
        if real != self.root and self.root not in real.parents:
            raise _Refused(Err.FILE_PROTECTED)
        if real == self.root and not allow_root:
            raise _Refused(Err.FILE_PROTECTED)
        return path


@dataclass(slots=True)
class _Session:
    fd: int = -1
    file_size: int = 0
    stream: bool = False
    stream_offset: int = 0
    stream_seq: int = 0
    stream_sent: int = 0
    stream_target: tuple[int, int] = (0, 0)
    last_reply: bytes | None = None
    last_seq: int = -1

    def close(self) -> None:
        if self.fd >= 0:
            try:
                os.close(self.fd)
            except OSError:
                pass
        self.fd = -1
        self.stream = False


def _oserror(exc: OSError) -> _Refused:
    return _Refused(Err.FAIL_ERRNO, exc.errno or errno.EIO)


class MavlinkFtp:
    """The FTP server on every link of ``receiver``.

    Args:
        receiver: ``mavlink_rx`` (FILE_TRANSFER_PROTOCOL is registered with it).
        root: the directory served (the run directory, where ``log/`` is).
        encoders: stream encoders whose AUTOPILOT_VERSION must advertise
            MAV_PROTOCOL_CAPABILITY_FTP (the receiver's and the streamer's).
    """

    name = "mavlink_ftp"
    rate_hz = 400.0

    def __init__(self, receiver, root: Path, encoders=()) -> None:
        self.receiver = receiver
        self.sandbox = Sandbox(root)
        self.sandbox.root.mkdir(parents=True, exist_ok=True)
        self._sessions: dict[int, _Session] = {}
        self._links: dict[int, MavlinkLink] = {}
        self.requests = 0
        self.naks = 0
        receiver.add_handler("FILE_TRANSFER_PROTOCOL", self._on_message)
        for enc in encoders:
            enc.extra_capabilities |= MAV_PROTOCOL_CAPABILITY_FTP

    def _session(self, link: MavlinkLink) -> _Session:
        s = self._sessions.get(id(link))
        if s is None:
            s = self._sessions[id(link)] = _Session()
            self._links[id(link)] = link
        return s

    # --- requests --------------------------------------------------------------------------

    def _on_message(self, link: MavlinkLink, msg, now_us: int) -> None:
        r = self.receiver
        if msg.target_system not in (0, r.sysid) or msg.target_component not in (0, r.compid):
            return
        s = self._session(link)
        target = (msg.get_srcSystem(), msg.get_srcComponent())
        req = Request.decode(bytes(msg.payload))
        self.requests += 1
        if s.last_reply is not None and (req.seq + 1) & 0xFFFF == s.last_seq:
            self._send(link, target, s.last_reply)
            return
        session, data, stream = req.session, b"", False
        try:
            if req.size > MAX_DATA:
                raise _Refused(Err.INVALID_DATA_SIZE)
            session, data, stream = self._work(s, req, target)
            opcode, code = Op.ACK, Err.NONE
        except _Refused as exc:
            opcode, code = Op.NAK, exc.code
            if code == Err.FAIL_ERRNO and exc.err == errno.EEXIST:
                code = Err.FILE_EXISTS
            elif code == Err.FAIL_ERRNO and exc.err == errno.ENOENT:
                code = Err.FILE_NOT_FOUND
            data = bytes((code, exc.err & 0xFF)) if code == Err.FAIL_ERRNO else bytes((code,))
            self.naks += 1
        s.last_reply = None
        if stream and opcode == Op.ACK:
            return
        payload = encode_payload(req.seq + 1, session, opcode, req.opcode, req.offset, data)
        if len(data) <= 4:
            s.last_reply, s.last_seq = payload, (req.seq + 1) & 0xFFFF
        self._send(link, target, payload)

    def _send(self, link: MavlinkLink, target: tuple[int, int], payload: bytes) -> None:
        link.send_payload(_FTP, _FTP.pack(0, target[0], target[1], payload))

    def _work(self, s: _Session, req: Request, target: tuple[int, int]) -> tuple[int, bytes, bool]:
        """(session, data, streamed) of an ACK, or raises _Refused."""
        op = req.opcode
        box = self.sandbox
        if op == Op.NONE:
            return req.session, b"", False
        if op == Op.TERMINATE_SESSION:
            if req.session != 0 or s.fd < 0:
                raise _Refused(Err.INVALID_SESSION)
            s.close()
            return req.session, b"", False
        if op == Op.RESET_SESSIONS:
            s.close()
            return req.session, b"", False
        if op == Op.LIST_DIRECTORY:
            return req.session, self._list(box.resolve(req.path()), req.offset), False
        if op in (Op.OPEN_FILE_RO, Op.CREATE_FILE, Op.OPEN_FILE_WO):
            return 0, self._open(s, req), False
        if op == Op.READ_FILE:
            if req.session != 0 or s.fd < 0:
                raise _Refused(Err.INVALID_SESSION)
            if req.offset >= s.file_size:
                raise _Refused(Err.EOF)
            try:
                return req.session, os.pread(s.fd, req.size or MAX_DATA, req.offset), False
            except OSError as exc:
                raise _oserror(exc) from None
        if op == Op.BURST_READ_FILE:
            if req.session != 0 and s.fd < 0:  # PX4's test (session 0 without a file streams a NAK)
                raise _Refused(Err.INVALID_SESSION)
            s.stream, s.stream_offset, s.stream_sent = True, req.offset, 0
            s.stream_seq, s.stream_target = req.seq + 1, target
            return req.session, b"", True
        if op == Op.WRITE_FILE:
            if req.session != 0 and s.fd < 0:  # PX4's test; without a file the write fails (EBADF)
                raise _Refused(Err.INVALID_SESSION)
            try:
                if s.fd < 0:
                    raise OSError(errno.EBADF, "no open file")
                n = os.pwrite(s.fd, req.data[:req.size], req.offset)
            except OSError as exc:
                raise _oserror(exc) from None
            return req.session, struct.pack("<I", n), False
        if op in (Op.REMOVE_FILE, Op.CREATE_DIRECTORY, Op.REMOVE_DIRECTORY, Op.TRUNCATE_FILE):
            path = box.resolve(req.path(), allow_root=False)
            try:
                if op == Op.REMOVE_FILE:
                    os.unlink(path)
                elif op == Op.CREATE_DIRECTORY:
                    os.mkdir(path)
                elif op == Op.REMOVE_DIRECTORY:
                    os.rmdir(path)
                else:
                    if path.is_symlink():
                        raise _Refused(Err.FILE_PROTECTED)
                    os.truncate(path, req.offset)
            except OSError as exc:
                raise _oserror(exc) from None
            return req.session, b"", False
        if op == Op.RENAME:
            raw = req.data[:req.size]
            old, sep, new = raw.partition(b"\x00")
            new = new.split(b"\x00", 1)[0]
            if not sep or not new:
                raise _Refused(Err.FAIL_ERRNO, errno.EINVAL)
            src = box.resolve(old.decode("utf-8", "replace"), allow_root=False)
            dst = box.resolve(new.decode("utf-8", "replace"), allow_root=False)
            try:
                os.rename(src, dst)
            except OSError as exc:
                raise _oserror(exc) from None
            return req.session, b"", False
        if op == Op.CALC_FILE_CRC32:
            path = box.resolve(req.path(), allow_root=False)
            crc = 0
            try:
                with open(path, "rb") as f:
                    while chunk := f.read(65536):
                        crc = crc32part(chunk, crc)
            except OSError as exc:
                raise _oserror(exc) from None
            return req.session, struct.pack("<I", crc), False
        raise _Refused(Err.UNKNOWN_COMMAND)

    def _open(self, s: _Session, req: Request) -> bytes:
        if s.fd >= 0:
            raise _Refused(Err.NO_SESSIONS_AVAILABLE)
        path = self.sandbox.resolve(req.path(), allow_root=False)
        flags = {Op.OPEN_FILE_RO: os.O_RDONLY, Op.CREATE_FILE: os.O_CREAT | os.O_TRUNC | os.O_WRONLY,
                 Op.OPEN_FILE_WO: os.O_CREAT | os.O_WRONLY}[Op(req.opcode)]
        try:
            size = os.stat(path).st_size
        except OSError as exc:
            if flags == os.O_RDONLY:
                raise _oserror(exc) from None
            size = 0
        try:
            fd = os.open(path, flags | os.O_NOFOLLOW, 0o666)
        except OSError as exc:
            raise _oserror(exc) from None
        s.fd, s.file_size, s.stream = fd, size, False
        return struct.pack("<I", size & 0xFFFFFFFF)

    def _list(self, path: Path, offset: int) -> bytes:
        try:
            names = sorted(os.listdir(path))
        except OSError:
            raise _Refused(Err.FILE_NOT_FOUND) from None
        entries = [".", "..", *names][offset:]
        out = bytearray()
        for name in entries:
            full = path / name
            if name in (".", "..") or full.is_symlink():
                text = b"S"
            elif full.is_file():
                text = b"F" + f"{name}\t{full.stat().st_size}".encode()
            elif full.is_dir():
                text = b"D" + name.encode()
            else:
                text = b"S"
            if len(out) + len(text) + 1 > MAX_DATA:
                break
            out += text + b"\x00"
        if offset != 0 and not out:
            raise _Refused(Err.EOF)
        return bytes(out)

    # --- burst streaming -------------------------------------------------------------------

    def update(self, now_us: int) -> None:
        """Send the chunks of running burst reads."""
        for key, s in self._sessions.items():
            if not s.stream:
                continue
            link = self._links[key]
            for _ in range(MAX_PER_UPDATE):
                if not s.stream or link.tx_room(now_us) < 270:
                    break
                self._send_chunk(link, s)

    def _send_chunk(self, link: MavlinkLink, s: _Session) -> None:
        seq = s.stream_seq
        s.stream_seq = (s.stream_seq + 1) & 0xFFFF
        offset = s.stream_offset
        try:
            if offset >= s.file_size:
                raise _Refused(Err.EOF)
            if s.fd < 0:
                raise OSError(errno.EBADF, "no open file")
            data = os.pread(s.fd, MAX_DATA, offset)
        except _Refused as exc:
            s.stream = False
            payload = encode_payload(seq, 0, Op.NAK, Op.BURST_READ_FILE, offset, bytes((exc.code,)))
        except OSError as exc:
            s.stream = False
            payload = encode_payload(seq, 0, Op.NAK, Op.BURST_READ_FILE, offset,
                                     bytes((Err.FAIL_ERRNO, (exc.errno or errno.EIO) & 0xFF)))
        else:
            s.stream_offset += len(data)
            s.stream_sent += len(data)
            complete = 0
            if not data or s.stream_sent > BURST_CHUNK_BYTES:
                complete, s.stream = 1, False
            payload = encode_payload(seq, 0, Op.ACK, Op.BURST_READ_FILE, offset, data, complete)
        self._send(link, s.stream_target, payload)

    def close(self) -> None:
        for s in self._sessions.values():
            s.close()
