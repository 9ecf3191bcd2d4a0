"""An endpoint with a secure (pty) and an insecure (UDP) link for the signing tests, a key file
in a temp directory, and pymavlink peers that sign or not."""

from __future__ import annotations

import os
import select
import socket
import tty
from hashlib import sha256
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink2

from fcu.bus import Bus
from fcu.mavlink import MavlinkEndpoint, open_link
from fcu.mavlink.signing import KEY_FILE
from fcu.msg import topics
from tests.unit.mavlink.mavlink_harness import make_params

KEY = sha256(b"correct horse battery staple").digest()
OTHER_KEY = sha256(b"not the key").digest()
BASE_TS = 38_000_000_000_000
"""A signing time (10 µs units) near 2027."""

PTY, UDP = 0, 1


def peer_mav(key: bytes | None = None, link_id: int = 1, ts: int = BASE_TS, sysid: int = 255,
             compid: int = 190) -> mavlink2.MAVLink:
    mav = mavlink2.MAVLink(None, srcSystem=sysid, srcComponent=compid)
    mav.robust_parsing = True
    if key is not None:
        mav.signing.secret_key = key
        mav.signing.link_id = link_id
        mav.signing.timestamp = ts
        mav.signing.sign_outgoing = True
    return mav


def frame(mav: mavlink2.MAVLink, msg: mavlink2.MAVLink_message) -> bytes:
    buf = msg.pack(mav)
    mav.seq = (mav.seq + 1) & 0xFF
    return bytes(buf)


class SigningRig:
    """Links [pty, udp] on one endpoint; ``now_us`` moves 2.5 ms per tick."""

    def __init__(self, root: Path, sign_cfg: int = 1) -> None:
        self.root = root
        self.bus = Bus()
        self.params = make_params()
        self.params.set("MAV_SIGN_CFG", sign_cfg)
        self.udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.udp.bind(("127.0.0.1", 0))
        self.udp.setblocking(False)
        port = self.udp.getsockname()[1]
        self.links = [open_link("pty://"), open_link(f"udp://127.0.0.1:0?remote=127.0.0.1:{port}")]
        self.now_us = 1_000_000
        self.ep = MavlinkEndpoint(self.bus, self.params, self.links, signing_key_file=root / KEY_FILE,
                                  time_us=lambda: self.now_us, start_timestamp=BASE_TS)
        self.signing = self.ep.signing
        self.slave = os.open(self.links[PTY].transport.slave_path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
        tty.setraw(self.slave)
        self.commands: list[mavlink2.MAVLink_message] = []
        self.ep.receiver.add_handler("COMMAND_LONG", lambda link, msg, now: self.commands.append(msg))
        self.texts = self.bus.subscribe(topics.mavlink_log)

    def feed(self, link: int, data: bytes) -> None:
        """Bytes as received on a link, then one tick of both modules."""
        self.ep.receiver.feed(self.links[link], data, self.now_us)
        self.tick()

    def tick(self, n: int = 1) -> None:
        for _ in range(n):
            self.ep.receiver.update(self.now_us)
            self.ep.streamer.update(self.now_us)
            self.now_us += 2500

    def statustexts(self) -> list[str]:
        out = []
        while (e := self.texts.update()) is not None:
            out.append(e.text)
        return out

    def read_udp(self) -> bytes:
        chunks = []
        while select.select([self.udp], [], [], 0.05)[0]:
            chunks.append(self.udp.recv(65535))
        return b"".join(chunks)

    def read_pty(self) -> bytes:
        chunks = []
        while select.select([self.slave], [], [], 0.05)[0]:
            try:
                data = os.read(self.slave, 65536)
            except BlockingIOError:
                break
            if not data:
                break
            chunks.append(data)
        return b"".join(chunks)

    def install_key(self, key: bytes = KEY, ts: int = BASE_TS) -> None:
        mav = peer_mav()
        self.feed(PTY, frame(mav, mav.setup_signing_encode(1, 1, list(key), ts)))

    def command(self, mav: mavlink2.MAVLink, param1: float = 1.0) -> bytes:
        return frame(mav, mav.command_long_encode(1, 1, 31000, 0, param1, 0, 0, 0, 0, 0, 0))

    def close(self) -> None:
        self.ep.close()
        os.close(self.slave)
        self.udp.close()
