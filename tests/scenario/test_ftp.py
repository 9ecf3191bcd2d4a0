"""PX4's MAVLink FTP server (issue 10 §3) over UDP in lockstep: every opcode, sessions, burst
reads, CRC32, PX4's NAK codes, and a sandbox nothing escapes (``..``, absolute paths, symlinks)."""

from __future__ import annotations

import errno
import os
import struct

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from fcu.mavlink.ftp import MAX_DATA, Err, Op, Request, encode_payload
from fcu.mavlink.param_protocol import crc32part
from hil.runner import VehicleConfig
from tests.scenario.harness import Scenario


class Ftp:
    """A minimal FTP client on the scenario's pymavlink link."""

    def __init__(self, s: Scenario) -> None:
        self.s = s
        self.seq = 0

    def raw(self, opcode: int, data: bytes = b"", offset: int = 0, session: int = 0, size: int | None = None,
            seconds: float = 0.05) -> list[Request]:
        payload = bytearray(encode_payload(self.seq, session, opcode, 0, offset, data))
        if size is not None:
            payload[4] = size
        before = len(self.s.client.of_type("FILE_TRANSFER_PROTOCOL"))
        self.s.send(self.s.client.mav.file_transfer_protocol_encode(0, 1, 1, bytes(payload)))
        self.s.run(seconds)
        self.seq = (self.seq + 1) & 0xFFFF
        replies = self.s.client.of_type("FILE_TRANSFER_PROTOCOL")[before:]
        return [Request.decode(bytes(m.payload)) for m in replies]

    def op(self, opcode: int, data: bytes = b"", **kw) -> Request:
        (reply,) = self.raw(opcode, data, **kw)
        assert reply.req_opcode == opcode and reply.seq == self.seq  # seq + 1 of the request
        return reply

    def ok(self, opcode: int, data: bytes = b"", **kw) -> bytes:
        reply = self.op(opcode, data, **kw)
        assert reply.opcode == Op.ACK, (Op(opcode).name, reply.data[:2])
        return reply.data[:reply.size]

    def nak(self, opcode: int, data: bytes = b"", **kw) -> tuple[int, ...]:
        reply = self.op(opcode, data, **kw)
        assert reply.opcode == Op.NAK, Op(opcode).name
        return tuple(reply.data[:reply.size])

    def listing(self, path: str) -> list[str]:
        out, offset = [], 0
        while True:
            reply = self.op(Op.LIST_DIRECTORY, path.encode(), offset=offset)
            if reply.opcode == Op.NAK:
                assert tuple(reply.data[:1]) == (Err.EOF,)
                return out
            entries = [e.decode() for e in reply.data[:reply.size].split(b"\x00") if e]
            if not entries:
                return out
            out += entries
            offset += len(entries)

    def put(self, path: str, data: bytes) -> None:
        self.ok(Op.CREATE_FILE, path.encode())
        for ofs in range(0, len(data), MAX_DATA):
            chunk = data[ofs:ofs + MAX_DATA]
            assert struct.unpack("<I", self.ok(Op.WRITE_FILE, chunk, offset=ofs)) == (len(chunk),)
        self.ok(Op.TERMINATE_SESSION)

    def get(self, path: str) -> bytes:
        size = struct.unpack("<I", self.ok(Op.OPEN_FILE_RO, path.encode()))[0]
        out = bytearray()
        while len(out) < size:
            out += self.ok(Op.READ_FILE, offset=len(out), size=MAX_DATA)
        assert self.nak(Op.READ_FILE, offset=len(out), size=MAX_DATA) == (Err.EOF,)
        self.ok(Op.TERMINATE_SESSION)
        return bytes(out)

    def burst(self, path: str) -> bytes:
        size = struct.unpack("<I", self.ok(Op.OPEN_FILE_RO, path.encode()))[0]
        out = bytearray()
        while True:
            replies = self.raw(Op.BURST_READ_FILE, offset=len(out), seconds=0.5)
            for r in replies:
                assert r.req_opcode == Op.BURST_READ_FILE
                if r.opcode == Op.NAK:
                    assert tuple(r.data[:1]) == (Err.EOF,)
                    self.ok(Op.TERMINATE_SESSION)
                    assert len(out) == size
                    return bytes(out)
                assert r.offset == len(out)
                out += r.data[:r.size]
            assert replies and (replies[-1].burst_complete or replies[-1].opcode == Op.NAK)


@pytest.fixture
def root(tmp_path):
    r = tmp_path / "root"
    (r / "log" / "2026-12-19").mkdir(parents=True)
    (r / "log" / "2026-12-19" / "10_00_00.ulg").write_bytes(bytes(range(256)) * 300)
    return r


@pytest.fixture
def outside(tmp_path):
    o = tmp_path / "outside"
    o.mkdir()
    (o / "secret.txt").write_text("do not touch")
    return o


@pytest.fixture
def ftp(root):
    s = Scenario(VehicleConfig(log_dir=root))
    yield Ftp(s)
    s.close()


def test_autopilot_version_advertises_ftp_and_it_answers(ftp):
    s = ftp.s
    assert [a.result for a in s.command(512, 148)] == [0]
    s.run(0.1)
    (av,) = s.client.of_type("AUTOPILOT_VERSION")
    assert av.capabilities & mavlink2.MAV_PROTOCOL_CAPABILITY_FTP
    assert "Dlog" in ftp.listing("/")


def test_round_trip_of_a_file_read_burst_crc_rename_truncate_remove(ftp, root):
    data = os.urandom(5000) + b"end"
    ftp.put("/upload.bin", data)
    assert (root / "upload.bin").read_bytes() == data
    assert ftp.get("/upload.bin") == data
    assert ftp.burst("/upload.bin") == data
    big = (root / "log/2026-12-19/10_00_00.ulg").read_bytes()
    assert ftp.burst("/log/2026-12-19/10_00_00.ulg") == big  # > 35 000 bytes: several bursts
    assert struct.unpack("<I", ftp.ok(Op.CALC_FILE_CRC32, b"/upload.bin")) == (crc32part(data),)
    assert f"Fupload.bin\t{len(data)}" in ftp.listing("/")
    ftp.ok(Op.RENAME, b"/upload.bin\x00/renamed.bin")
    assert not (root / "upload.bin").exists() and (root / "renamed.bin").read_bytes() == data
    ftp.ok(Op.TRUNCATE_FILE, b"/renamed.bin", offset=100)
    assert (root / "renamed.bin").read_bytes() == data[:100]
    ftp.ok(Op.REMOVE_FILE, b"/renamed.bin")
    assert not (root / "renamed.bin").exists()


def test_directories_and_listing_format(ftp, root):
    ftp.ok(Op.CREATE_DIRECTORY, b"/newdir")
    assert (root / "newdir").is_dir()
    assert ftp.nak(Op.CREATE_DIRECTORY, b"/newdir") == (Err.FILE_EXISTS,)
    listing = ftp.listing("/")
    assert listing[:2] == ["S", "S"]  # readdir's . and .. are skip entries, as PX4 sends them
    assert "Dnewdir" in listing and "Dlog" in listing
    assert ftp.listing("/log/2026-12-19") == ["S", "S", "F10_00_00.ulg\t76800"]
    ftp.ok(Op.REMOVE_DIRECTORY, b"/newdir")
    assert not (root / "newdir").exists()
    assert ftp.nak(Op.LIST_DIRECTORY, b"/nope") == (Err.FILE_NOT_FOUND,)
    assert ftp.nak(Op.LIST_DIRECTORY, b"/", offset=500) == (Err.EOF,)


def test_sessions_and_px4_error_codes(ftp, root):
    assert ftp.nak(Op.READ_FILE, offset=0, size=10) == (Err.INVALID_SESSION,)
    assert ftp.nak(Op.TERMINATE_SESSION) == (Err.INVALID_SESSION,)
    assert ftp.nak(Op.BURST_READ_FILE, session=3) == (Err.INVALID_SESSION,)
    assert ftp.nak(Op.WRITE_FILE, b"x", session=3) == (Err.INVALID_SESSION,)
    assert ftp.nak(Op.WRITE_FILE, b"x") == (Err.FAIL_ERRNO, errno.EBADF)  # PX4: session 0 tries the fd
    (burst,) = ftp.raw(Op.BURST_READ_FILE, seconds=0.1)  # PX4 streams, and the stream ends at once
    assert burst.opcode == Op.NAK and burst.req_opcode == Op.BURST_READ_FILE and burst.data[0] == Err.EOF
    assert ftp.nak(Op.OPEN_FILE_RO, b"/missing") == (Err.FILE_NOT_FOUND,)
    ftp.ok(Op.OPEN_FILE_RO, b"/log/2026-12-19/10_00_00.ulg")
    assert ftp.nak(Op.OPEN_FILE_RO, b"/log/2026-12-19/10_00_00.ulg") == (Err.NO_SESSIONS_AVAILABLE,)
    assert ftp.nak(Op.READ_FILE, session=1, offset=0, size=10) == (Err.INVALID_SESSION,)
    assert ftp.nak(Op.READ_FILE, offset=10**6, size=10) == (Err.EOF,)
    assert ftp.nak(Op.WRITE_FILE, b"x") == (Err.FAIL_ERRNO, errno.EBADF)  # opened read-only
    ftp.ok(Op.RESET_SESSIONS)
    ftp.ok(Op.OPEN_FILE_RO, b"/log/2026-12-19/10_00_00.ulg")  # reset freed the session
    ftp.ok(Op.TERMINATE_SESSION)
    assert ftp.nak(Op.REMOVE_FILE, b"/missing") == (Err.FILE_NOT_FOUND,)
    assert ftp.nak(Op.RENAME, b"/log") == (Err.FAIL_ERRNO, errno.EINVAL)
    assert ftp.nak(77) == (Err.UNKNOWN_COMMAND,)
    assert ftp.nak(Op.LIST_DIRECTORY, b"/", size=240) == (Err.INVALID_DATA_SIZE,)
    assert ftp.ok(Op.NONE) == b""


def test_a_repeated_request_gets_the_same_answer_again(ftp, root):
    ftp.ok(Op.CREATE_DIRECTORY, b"/once")
    ftp.seq -= 1  # the ACK "got lost": the client resends the same request
    reply = ftp.op(Op.CREATE_DIRECTORY, b"/once")
    assert reply.opcode == Op.ACK  # not FILE_EXISTS: the answer is resent, the work not redone


@pytest.mark.parametrize("path", ["/../outside/secret.txt", "../outside/secret.txt",
                                  "/log/../../outside/secret.txt", "/link/secret.txt", "/link"])
def test_nothing_outside_the_root_is_read_written_or_removed(ftp, root, outside, path):
    os.symlink(outside, root / "link")
    p = path.encode()
    for opcode in (Op.OPEN_FILE_RO, Op.CREATE_FILE, Op.OPEN_FILE_WO, Op.REMOVE_FILE, Op.TRUNCATE_FILE,
                   Op.CALC_FILE_CRC32, Op.LIST_DIRECTORY, Op.REMOVE_DIRECTORY, Op.CREATE_DIRECTORY):
        reply = ftp.op(opcode, p)
        assert reply.opcode == Op.NAK and tuple(reply.data[:1]) == (Err.FILE_PROTECTED,), Op(opcode).name
    assert ftp.nak(Op.RENAME, b"/log\x00" + p) == (Err.FILE_PROTECTED,)
    assert ftp.nak(Op.RENAME, p + b"\x00/stolen") == (Err.FILE_PROTECTED,)
    assert sorted(os.listdir(outside)) == ["secret.txt"]
    assert (outside / "secret.txt").read_text() == "do not touch"
    assert "S" in ftp.listing("/")  # the symlink is listed as a skip entry, never followed


def test_absolute_paths_are_inside_the_root(ftp, root):
    assert ftp.nak(Op.OPEN_FILE_RO, b"/etc/passwd") == (Err.FILE_NOT_FOUND,)
    ftp.put("/etc_passwd_copy", b"mine")
    assert (root / "etc_passwd_copy").read_bytes() == b"mine"


def test_requests_for_another_system_are_ignored(ftp):
    payload = encode_payload(0, 0, Op.LIST_DIRECTORY, 0, 0, b"/")
    ftp.s.send(ftp.s.client.mav.file_transfer_protocol_encode(0, 42, 1, payload))
    ftp.s.run(0.05)
    assert ftp.s.client.of_type("FILE_TRANSFER_PROTOCOL") == []
