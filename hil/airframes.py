"""``fcu-emu sim --airframe`` without a number: the airframes in ``config/airframes``."""

from __future__ import annotations

from fcu.params.airframe import airframe_sim_model, list_airframes

LIST_AIRFRAMES = -1
"""The ``--airframe`` value argparse stores when the option is given without a number."""


def _title(text: str) -> str:
    """The first comment line of an airframe file, without its source reference."""
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("#"):
            return line.lstrip("# ").split(" (PX4 airframe", 1)[0]
    return ""


def format_airframe_list() -> str:
    """One line per airframe: SYS_AUTOSTART number, file, simulator model, title."""
    rows = []
    for number, path in list_airframes():
        model = airframe_sim_model(path) or "-"
        rows.append(f"  {number:<6} {path.stem:<22} {model:<14} {_title(path.read_text())}")
    head = f"  {'number':<6} {'file':<22} {'PX4_SIM_MODEL':<14} title"
    return "\n".join(["airframes (--airframe N):", head, *rows])
