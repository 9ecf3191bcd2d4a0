"""Second process for the pty tests: writes SBUS or CRSF frames into a pty master.

Usage: python rc_pty_writer.py {sbus|crsf} MASTER_FD RAW1,RAW2,...   (raw 11-bit channel values)
Each stdin line "N" writes N garbage bytes (never a sync/start byte) followed by one frame, in
7-byte chunks; "q" or EOF ends. Each written frame is acknowledged with "ok" on stdout.
"""

from __future__ import annotations

import os
import random
import sys

from drivers.rc import crsf, sbus


def main() -> None:
    proto, fd, chans = sys.argv[1], int(sys.argv[2]), [int(v) for v in sys.argv[3].split(",")]
    raw = chans + [992] * (16 - len(chans))
    rng = random.Random(1)
    n = 0
    for line in sys.stdin:
        line = line.strip()
        if line == "q":
            break
        garbage = bytes(b for b in (rng.randrange(256) for _ in range(int(line) * 2))
                        if b not in (sbus.START_BYTE, crsf.SYNC))[: int(line)]
        if proto == "sbus":
            frame = sbus.encode_frame(raw)
        else:
            frame = crsf.encode_channels(raw)
            if n % 10 == 0:
                frame += crsf.encode_link_statistics(uplink_rssi_1=70, uplink_link_quality=90)
        data = garbage + frame
        for i in range(0, len(data), 7):
            os.write(fd, data[i:i + 7])
        n += 1
        print("ok", flush=True)


if __name__ == "__main__":
    main()
