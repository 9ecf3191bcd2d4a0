"""Cost of MAVLink 2 signing on the hot paths, and proof that an unsigned link pays nothing.

Rows (µs per frame, the minimum over ``--repeats`` runs of ``--frames`` frames, on the
thread's CPU time so a busy machine does not inflate them):

* ``queue unsigned (before)``: ``MavlinkLink.send_frame`` as it was before signing existed
  (reproduced here), ``queue unsigned (now)``: today's with no signer — the difference is the
  one ``signer is None`` test; ``queue signed``: with a key (incompat flag, CRC, SHA-256).
* ``encode+queue ATTITUDE``: ``send_payload`` (frame from a packed payload) unsigned / signed.
* ``parse unsigned`` / ``parse signed``: ``MavlinkReceiver.feed`` of ATTITUDE frames on a link
  without / with a key (the signed path checks the signature and the stream timestamp).

    .venv/bin/python benchmarks/bench_signing.py [--frames 20000] [--repeats 7]
"""

from __future__ import annotations

import argparse
import sys
import time
import types
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from pymavlink.dialects.v20 import common as mavlink2  # noqa: E402

from fcu.bus import Bus  # noqa: E402
from fcu.mavlink import MavlinkEndpoint, MavlinkLink  # noqa: E402
from fcu.mavlink.params import PARAMS  # noqa: E402
from fcu.mavlink.wire import spec  # noqa: E402
from fcu.params import Parameters  # noqa: E402

KEY = bytes(range(32))
TS0 = 38_000_000_000_000


class NullTransport:
    description = "null"
    is_serial = True
    max_write = None
    stats = None
    peer = None

    def read(self) -> bytes:
        return b""

    def write(self, data: bytes) -> None:
        pass

    def close(self) -> None:
        pass

    def fileno(self) -> int:
        return -1


def send_frame_before(self: MavlinkLink, frame: bytes) -> int:
    """``MavlinkLink.send_frame`` before signing (commit 5ea489c), for comparison."""
    n = len(frame)
    if self.line_rate_bps is not None:
        if n > self._tx_credit:
            self.stats.tx_overruns += 1
            return 0
        self._tx_credit -= n
    self._out.append(frame)
    self.stats.tx_messages += 1
    return n


def endpoint(signed: bool) -> tuple[MavlinkEndpoint, MavlinkLink]:
    params = Parameters(PARAMS)
    link = MavlinkLink(NullTransport(), "onboard")
    ep = MavlinkEndpoint(Bus(), params, [link], time_us=lambda: 0, start_timestamp=TS0)
    if signed:
        params.set("MAV_SIGN_CFG", 2)
        ep.signing.stored_key = KEY
        ep.signing.refresh()
    return ep, link


def best(fn, repeats: int, n: int) -> float:
    out = []
    for _ in range(repeats):
        t = time.thread_time_ns()
        fn()
        out.append((time.thread_time_ns() - t) / n / 1e3)
    return min(out)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    n, r = args.frames, args.repeats
    att = spec("ATTITUDE")
    payload = att.pack(1234, 0.1, -0.2, 0.3, 0.01, 0.02, 0.03)
    rows: list[tuple[str, float]] = []
    for signed in (False, True):
        _, link = endpoint(signed)
        frame = bytes(mavlink2.MAVLink_attitude_message(1, 0, 0, 0, 0, 0, 0).pack(link.mav))

        def queue(link=link, frame=frame) -> None:
            send, out = link.send_frame, link._out
            for _ in range(n):
                send(frame)
            out.clear()

        def before(link=link, frame=frame) -> None:
            send = types.MethodType(send_frame_before, link)
            for _ in range(n):
                send(frame)
            link._out.clear()

        def encode(link=link) -> None:
            for _ in range(n):
                link.send_payload(att, payload)
            link._out.clear()

        if not signed:
            rows.append(("queue unsigned (before signing existed)", best(before, r, n)))
            rows.append(("queue unsigned (now)", best(queue, r, n)))
            rows.append(("encode+queue ATTITUDE unsigned", best(encode, r, n)))
        else:
            rows.append(("queue signed", best(queue, r, n)))
            rows.append(("encode+queue ATTITUDE signed", best(encode, r, n)))
    for signed in (False, True):
        ep, link = endpoint(signed)
        sender = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
        if signed:
            sender.signing.secret_key, sender.signing.sign_outgoing = KEY, True
            sender.signing.timestamp, sender.signing.link_id = TS0 + 1, 1
        msg = sender.attitude_encode(1, 0.1, 0.2, 0.3, 0.0, 0.0, 0.0)

        def batch(msg=msg, sender=sender):
            buf = bytearray()
            for _ in range(n):
                buf += msg.pack(sender)
            return bytes(buf)

        data = [batch() for _ in range(r)]
        it = iter(data)

        def parse(ep=ep, link=link, it=it) -> None:
            ep.receiver.feed(link, next(it), 0)

        rows.append((f"parse {'signed' if signed else 'unsigned'} ATTITUDE", best(parse, r, n)))
        if signed:
            assert ep.signing.stats.accepted >= n, ep.signing.stats
    print(f"MAVLink signing cost ({n} frames, best of {r}):")
    for name, us in rows:
        print(f"  {name:42s} {us:7.2f} us/frame")


if __name__ == "__main__":
    main()
