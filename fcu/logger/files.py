"""Where logs live: ``<run dir>/log/YYYY-MM-DD/HH_MM_SS.ulg`` (PX4 ``Logger::get_log_file_name``).

With a valid UTC time (GPS, else the host clock the run passes in) a log is named after its start
time in a directory per day; without one PX4 falls back to ``log/sessNNN/logNNN.ulg``. The
log download handler lists logs from the same tree (:func:`list_logs`).
"""

from __future__ import annotations

import calendar
import re
import time
from dataclasses import dataclass
from pathlib import Path

LOG_DIR_NAME = "log"
GPS_EPOCH_SECS = 1234567890
"""PX4: a UTC time before this (Feb 2009) is not trusted."""

_DATE_DIR = re.compile(r"^(\d{4})-(\d{2})-(\d{2})$")
_TIME_FILE = re.compile(r"^(\d{2})_(\d{2})_(\d{2})(?:_replayed)?\.ulg$")
_SESS_DIR = re.compile(r"^sess(\d+)$")


def log_root(run_dir: Path) -> Path:
    """``<run dir>/log``."""
    return Path(run_dir) / LOG_DIR_NAME


def new_log_path(run_dir: Path, utc_s: float | None) -> Path:
    """A path for a new log: by time when ``utc_s`` (seconds since the epoch, UTC offset already
    applied) is valid, else the next free ``sessNNN/logNNN.ulg``. Two logs started within the
    same second get the next free second (PX4 would overwrite the first)."""
    root = log_root(run_dir)
    if utc_s is not None and utc_s >= GPS_EPOCH_SECS:
        t = int(utc_s)
        while True:
            tm = time.gmtime(t)
            path = root / time.strftime("%Y-%m-%d", tm) / time.strftime("%H_%M_%S.ulg", tm)
            if not path.exists():
                return path
            t += 1
    sess = 0
    if root.is_dir():
        for d in root.iterdir():
            m = _SESS_DIR.match(d.name)
            if m:
                sess = max(sess, int(m.group(1)) + 1)
    directory = root / f"sess{sess:03d}"
    return directory / "log001.ulg"


@dataclass(frozen=True, slots=True)
class LogFile:
    """A log on disk: its path, size (bytes) and time (UTC seconds, 0 = unknown)."""

    path: Path
    size: int
    time_utc: int


def _time_of(directory: str, name: str, mtime: float) -> int:
    d, f = _DATE_DIR.match(directory), _TIME_FILE.match(name)
    if d and f:
        return calendar.timegm((int(d[1]), int(d[2]), int(d[3]), int(f[1]), int(f[2]), int(f[3]), 0, 0, 0))
    s = _SESS_DIR.match(directory)
    if s and mtime < 86400:
        return int(s[1]) * 86400
    return int(mtime)


def list_logs(run_dir: Path) -> list[LogFile]:
    """Every ``log/<dir>/*.ulg`` regular file (no symlinks), oldest first (by name within the
    tree: date directories and time names sort chronologically)."""
    root = log_root(run_dir)
    out: list[LogFile] = []
    if not root.is_dir() or root.is_symlink():
        return out
    for d in sorted(root.iterdir()):
        if d.is_symlink() or not d.is_dir():
            continue
        for f in sorted(d.iterdir()):
            if f.suffix != ".ulg" or f.is_symlink() or not f.is_file():
                continue
            st = f.stat()
            out.append(LogFile(f, st.st_size, _time_of(d.name, f.name, st.st_mtime)))
    return out
