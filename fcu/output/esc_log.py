"""ESC log: simulated motor commands and speeds beside the real ESCs' RPM feedback, as CSV.

For a run with simulated dynamics *and* real ESCs on a bench (``fcu-emu sim --output
dronecan+socketcan://can0?arm=1 --esc-log run.csv``): each row holds the time, the autopilot's
motor commands (``actuator_motors``), the simulated rotor outputs (from a callable the runner
passes, e.g. the model's ``motor_outputs``), and per ESC the reported RPM and whether it is
online (``esc_status``).
"""

from __future__ import annotations

import csv
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TextIO

from fcu.bus import Bus
from fcu.msg.topics import actuator_motors, esc_status

ESC_LOG_RATE_HZ = 10.0


class EscLogModule:
    """Module ``esc_log`` (10 Hz): one CSV row per update.

    Columns: ``time_s``, ``cmd_1..N`` (actuator_motors control, [0, 1] or NaN = stopped),
    ``sim_1..N`` (simulated rotor outputs, normalised; empty without ``motor_speeds``),
    ``rpm_1..M`` (esc_status esc_rpm; empty while no esc_status), ``online_1..M`` (0/1).
    N = ``num_motors``, M = ``num_escs``.

    Args:
        bus: the topic bus.
        out: a path (opened for writing, closed by :meth:`close`) or an open text stream.
        num_motors: motor columns (default 4).
        num_escs: ESC columns (default = num_motors).
        motor_speeds: returns the simulated rotor outputs (e.g. ``lambda: model.motor_outputs``).
        rate_hz: rows per second of emulator time.
    """

    name = "esc_log"

    def __init__(self, bus: Bus, out: str | Path | TextIO, num_motors: int = 4, num_escs: int | None = None,
                 motor_speeds: Callable[[], Sequence[float]] | None = None,
                 rate_hz: float = ESC_LOG_RATE_HZ) -> None:
        self.rate_hz = rate_hz
        self._motors = bus.subscribe(actuator_motors)
        self._esc = bus.subscribe(esc_status)
        self._speeds = motor_speeds
        self.num_motors = num_motors
        self.num_escs = num_motors if num_escs is None else num_escs
        self._owned = isinstance(out, (str, Path))
        self._file: TextIO = open(out, "w", newline="") if isinstance(out, (str, Path)) else out  # noqa: SIM115
        self._csv = csv.writer(self._file)
        self._csv.writerow(self.header())
        self.rows = 0
        self.closed = False

    def header(self) -> list[str]:
        n, m = self.num_motors, self.num_escs
        return (["time_s"] + [f"cmd_{i}" for i in range(1, n + 1)] + [f"sim_{i}" for i in range(1, n + 1)]
                + [f"rpm_{i}" for i in range(1, m + 1)] + [f"online_{i}" for i in range(1, m + 1)])

    def update(self, now_us: int) -> None:
        if self.closed:
            return
        n, m = self.num_motors, self.num_escs
        mot = self._motors.get()
        cmds = list(mot.control[:n]) if mot is not None else []
        cmds += [""] * (n - len(cmds))
        sims: list = list(self._speeds()[:n]) if self._speeds is not None else []
        sims += [""] * (n - len(sims))
        st = self._esc.get()
        if st is not None:
            reps = st.esc
            rpm = [reps[i].esc_rpm if i < len(reps) else "" for i in range(m)]
            online = [(st.esc_online_flags >> i) & 1 for i in range(m)]
        else:
            rpm = [""] * m
            online = [""] * m
        self._csv.writerow([f"{now_us / 1e6:.3f}", *(_fmt(v) for v in cmds), *(_fmt(v) for v in sims),
                            *rpm, *online])
        self.rows += 1
        if self.rows % 10 == 0:
            self._file.flush()

    def close(self) -> None:
        """Flush, and close the file if this module opened it (idempotent)."""
        if self.closed:
            return
        self.closed = True
        self._file.flush()
        if self._owned:
            self._file.close()


def _fmt(v: object) -> str:
    if isinstance(v, float):
        return "nan" if v != v else f"{v:.4f}"
    return str(v)
