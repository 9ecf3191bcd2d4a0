"""A pymavlink dialect that decodes everything we send: pymavlink's ``common.xml`` plus the
messages it lacks (:data:`ESC_MESSAGES_XML`: ESC_INFO, ESC_STATUS), generated with
``pymavlink.generator.mavgen`` into a directory of the caller's choosing (tests: ``tmp_path``).

    mod = generate_dialect(tmp_path)
    mav = mod.MAVLink(None)          # parses ESC_STATUS as well as HEARTBEAT, ...
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import shutil
from pathlib import Path
from types import ModuleType

ESC_MESSAGES_XML = Path(__file__).with_name("esc_messages.xml")
"""ESC_INFO / ESC_STATUS as in MAVLink's common.xml (standalone, no includes)."""

DIALECT_NAME = "fcuemu"


def _pymavlink_xml_dir() -> Path:
    import pymavlink

    return Path(pymavlink.__file__).parent / "dialects" / "v20"


def generate_dialect(dest: str | Path, name: str = DIALECT_NAME) -> ModuleType:
    """Write ``<name>.xml`` (common.xml + our messages) and the generated ``<name>.py`` into
    ``dest`` and import it (not registered in ``sys.modules``). mavgen's console output is
    swallowed."""
    from pymavlink.generator import mavgen, mavparse

    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    src = _pymavlink_xml_dir()
    for xml in ("common.xml", "standard.xml", "minimal.xml"):
        if (src / xml).exists():
            shutil.copy(src / xml, dest / xml)
    text = ESC_MESSAGES_XML.read_text()
    text = text.replace("<version>3</version>", "<include>common.xml</include>")
    xml_path = dest / f"{name}.xml"
    xml_path.write_text(text)
    out = dest / f"{name}.py"
    opts = mavgen.Opts(str(out), wire_protocol=mavparse.PROTOCOL_2_0, language="Python3", validate=False)
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        mavgen.mavgen(opts, [str(xml_path)])
    spec = importlib.util.spec_from_file_location(f"_fcu_dialect_{name}", out)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
