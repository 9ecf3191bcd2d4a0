"""``fcu-emu plot LOG.ulg [-o out.png|out.html]``: the plots people look at first in a PX4 log.

Reads a ULog (with pyulog) and draws, against time since the log's start:

* position and velocity, setpoint (``vehicle_local_position_setpoint``) vs estimate
  (``vehicle_local_position``), per axis (NED, m and m/s);
* attitude roll/pitch/yaw, setpoint (``vehicle_attitude_setpoint.q_d``) vs estimate
  (``vehicle_attitude.q``), and body rates, setpoint (``vehicle_rates_setpoint``) vs estimate
  (``vehicle_angular_velocity``), deg and deg/s;
* motor outputs (``actuator_motors.control``);
* the mode and failsafe timeline (``vehicle_status``: nav_state as steps, failsafe and armed
  spans shaded).

A missing topic leaves its panel empty with a note. The image is ``--size`` pixels (default
1400x2000); ``.html`` writes a self-contained page with the same image inline (base64 PNG).
matplotlib and pyulog are the optional extra ``fcu-emu[plot]``.
"""

from __future__ import annotations

import argparse
import base64
import io
import math
import sys
from pathlib import Path

NAV_STATE_NAMES = {0: "Manual", 1: "Altitude", 2: "Position", 3: "Mission", 4: "Hold", 5: "Return",
                   6: "Position slow", 10: "Acro", 12: "Descend", 13: "Termination", 14: "Offboard",
                   15: "Stabilized", 17: "Takeoff", 18: "Land", 19: "Follow target",
                   20: "Precision land", 21: "Orbit", 22: "VTOL takeoff"}
"""PX4 vehicle_status.nav_state → the name QGC shows."""

DEFAULT_SIZE = (1400, 2000)
DPI = 100


def _euler(q0, q1, q2, q3):
    import numpy as np

    roll = np.arctan2(2 * (q0 * q1 + q2 * q3), 1 - 2 * (q1 * q1 + q2 * q2))
    pitch = np.arcsin(np.clip(2 * (q0 * q2 - q3 * q1), -1, 1))
    yaw = np.arctan2(2 * (q0 * q3 + q1 * q2), 1 - 2 * (q2 * q2 + q3 * q3))
    return roll, pitch, yaw


def parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--size takes WIDTHxHEIGHT in pixels, not {text!r}") from None
    if not (100 <= w <= 10000 and 100 <= h <= 10000):
        raise argparse.ArgumentTypeError("--size: each side must be 100..10000 pixels")
    return w, h


def render(log_path: Path, out: Path, size: tuple[int, int] = DEFAULT_SIZE) -> Path:
    """Draw ``log_path`` into ``out`` (.png, or .html with the PNG inline); returns ``out``.

    Raises ImportError (no matplotlib/pyulog), OSError, or pyulog's errors for a bad file.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from pyulog import ULog

    ulog = ULog(str(log_path), disable_str_exceptions=True)
    t0 = ulog.start_timestamp
    topics = {}
    for d in ulog.data_list:
        if d.multi_id == 0:
            topics[d.name] = d.data

    def series(topic: str, fld: str):
        d = topics.get(topic)
        if d is None or fld not in d:
            return None
        return (d["timestamp"] - t0) / 1e6, d[fld]

    fig, axes = plt.subplots(7, 2, figsize=(size[0] / DPI, size[1] / DPI), dpi=DPI, squeeze=False)
    fig.suptitle(f"{log_path.name} — {ulog.msg_info_dict.get('sys_name', '?')} "
                 f"{ulog.msg_info_dict.get('ver_hw', '')}")

    def track(ax, title, unit, est, sp, scale=1.0):
        ax.set_title(title, fontsize=9)
        ax.set_ylabel(unit, fontsize=8)
        drawn = False
        for label, s, style in (("estimate", est, "-"), ("setpoint", sp, "--")):
            if s is not None:
                ax.plot(s[0], np.asarray(s[1], dtype=float) * scale, style, label=label, linewidth=1)
                drawn = True
        if drawn:
            ax.legend(fontsize=7, loc="upper right")
        else:
            ax.text(0.5, 0.5, "not in this log", ha="center", va="center", transform=ax.transAxes)
        ax.grid(True, alpha=0.3)

    for i, axis in enumerate("xyz"):
        track(axes[i][0], f"position {axis} (NED)", "m", series("vehicle_local_position", axis),
              series("vehicle_local_position_setpoint", axis))
        track(axes[i][1], f"velocity v{axis} (NED)", "m/s", series("vehicle_local_position", f"v{axis}"),
              series("vehicle_local_position_setpoint", f"v{axis}"))

    att = topics.get("vehicle_attitude")
    att_sp = topics.get("vehicle_attitude_setpoint")
    est_e = sp_e = None
    if att is not None:
        est_e = ((att["timestamp"] - t0) / 1e6, _euler(*(att[f"q[{k}]"] for k in range(4))))
    if att_sp is not None and "q_d[0]" in att_sp:
        sp_e = ((att_sp["timestamp"] - t0) / 1e6, _euler(*(att_sp[f"q_d[{k}]"] for k in range(4))))
    deg = 180.0 / math.pi
    for i, name in enumerate(("roll", "pitch", "yaw")):
        track(axes[3 + i][0], f"attitude {name}", "deg",
              (est_e[0], est_e[1][i]) if est_e else None, (sp_e[0], sp_e[1][i]) if sp_e else None, deg)
        track(axes[3 + i][1], f"{name} rate", "deg/s", series("vehicle_angular_velocity", f"xyz[{i}]"),
              series("vehicle_rates_setpoint", name), deg)

    ax = axes[6][0]
    ax.set_title("motor outputs (actuator_motors)", fontsize=9)
    motors = topics.get("actuator_motors")
    if motors is not None:
        t = (motors["timestamp"] - t0) / 1e6
        for k in range(12):
            v = motors.get(f"control[{k}]")
            if v is not None and np.isfinite(v).any():
                ax.plot(t, v, linewidth=1, label=f"motor {k + 1}")
        ax.set_ylim(-0.05, 1.05)
        ax.legend(fontsize=7, loc="upper right", ncol=2)
    else:
        ax.text(0.5, 0.5, "not in this log", ha="center", va="center", transform=ax.transAxes)
    ax.grid(True, alpha=0.3)

    ax = axes[6][1]
    ax.set_title("mode and failsafe (vehicle_status)", fontsize=9)
    status = topics.get("vehicle_status")
    if status is not None:
        t = (status["timestamp"] - t0) / 1e6
        used = sorted(set(int(n) for n in status["nav_state"]))
        level = np.array([used.index(int(n)) for n in status["nav_state"]])
        ax.step(t, level, where="post", linewidth=1.5, label="nav_state")
        ax.set_yticks(range(len(used)), [NAV_STATE_NAMES.get(n, str(n)) for n in used], fontsize=7)
        top = len(used)
        ax.fill_between(t, 0, top, where=status["failsafe"] > 0, step="post", color="red", alpha=0.25,
                        label="failsafe")
        ax.fill_between(t, 0, top, where=status["arming_state"] == 2, step="post", color="green",
                        alpha=0.08, label="armed")
        ax.legend(fontsize=7, loc="upper right")
    else:
        ax.text(0.5, 0.5, "not in this log", ha="center", va="center", transform=ax.transAxes)
    for row in axes:
        for a in row:
            a.tick_params(labelsize=7)
    axes[6][0].set_xlabel("time since log start (s)", fontsize=8)
    axes[6][1].set_xlabel("time since log start (s)", fontsize=8)
    fig.tight_layout(rect=(0, 0, 1, 0.98))

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    plt.close(fig)
    png = buf.getvalue()
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.suffix.lower() in (".html", ".htm"):
        b64 = base64.b64encode(png).decode()
        out.write_text(f"<!doctype html><html><head><meta charset='utf-8'><title>{log_path.name}</title>"
                       f"</head><body><h1>{log_path.name}</h1><img alt='flight plots' width='{size[0]}' "
                       f"height='{size[1]}' src='data:image/png;base64,{b64}'></body></html>\n")
    else:
        out.write_bytes(png)
    return out


def run_plot(args: argparse.Namespace) -> int:
    log_path: Path = args.log
    out: Path = args.output or log_path.with_suffix(".png")
    if out.suffix.lower() not in (".png", ".html", ".htm"):
        print(f"fcu-emu plot: {out}: the output must end in .png or .html", file=sys.stderr)
        return 2
    if not log_path.is_file():
        print(f"fcu-emu plot: {log_path}: no such log file", file=sys.stderr)
        return 2
    try:
        render(log_path, out, args.size)
    except ImportError as exc:
        print(f"fcu-emu plot needs matplotlib and pyulog ({exc.name} is missing): "
              "pip install 'fcu-emu[plot]'", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - a broken log is reported, not a traceback
        print(f"fcu-emu plot: cannot plot {log_path}: {exc}", file=sys.stderr)
        return 1
    print(f"fcu-emu plot: wrote {out}")
    return 0


def add_plot_subcommand(sub) -> None:
    """Add ``plot`` to the ``fcu-emu`` subcommands."""
    p = sub.add_parser("plot", help="plot a ULog flight log (setpoints vs estimates, motors, modes)",
                       description="Plot a ULog: position/velocity setpoint vs estimate per axis, "
                       "attitude and rate tracking, motor outputs, mode and failsafe timeline.")
    p.add_argument("log", type=Path, metavar="LOG.ulg", help="the log file")
    p.add_argument("-o", "--output", type=Path, default=None, metavar="OUT",
                   help="output .png or .html (default: the log's name with .png)")
    p.add_argument("--size", type=parse_size, default=DEFAULT_SIZE, metavar="WxH",
                   help=f"image size in pixels (default {DEFAULT_SIZE[0]}x{DEFAULT_SIZE[1]})")
    p.set_defaults(func=run_plot)
