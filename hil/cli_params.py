"""``fcu-emu params``: QGroundControl ``.params`` files to and from a stored parameter file.

The stored file is the PX4 BSON file ``fcu-emu sim --param-file PATH`` loads at start and
autosaves into (SITL's ``parameters.bson``; only values that differ from the airframe's are in
it). The vehicle's parameters are rebuilt the way ``sim`` builds them — declared defaults, then
the airframe (SYS_AUTOSTART, from ``--airframe`` or else from the stored file), then the
stored file — so an export shows exactly what a GCS would see after connecting.

    fcu-emu params export OUT.params [--from parameters.bson] [--airframe N] [--sysid N]
    fcu-emu params import IN.params --to parameters.bson [--airframe N]

``export`` writes every parameter (OUT ``-`` = stdout). ``import`` applies a QGC file on top of
the stored file (created if missing) and saves it atomically; skipped lines are listed.
Exit codes: 0 all applied, 1 some lines skipped (the rest was saved), 2 nothing done (system id
mismatch, unreadable or corrupted file, unknown airframe).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fcu.params.airframe import ParamFileError
from fcu.params.qgc import QgcParamsError, export_qgc, import_qgc
from fcu.params.storage import ParamStorageError, load_params, read_param_file, save_params, snapshot_baseline
from fcu.params.store import Parameters


def add_params_subcommand(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``params export|import`` to ``fcu-emu``'s subparsers; dispatch with
    ``args.func(args)`` or :func:`run_params`."""
    p = subparsers.add_parser("params", help="export/import QGroundControl .params files",
                              description="Convert between QGroundControl .params files and the stored "
                              "parameter file of 'fcu-emu sim --param-file'.")
    sub = p.add_subparsers(dest="params_command", required=True)
    ex = sub.add_parser("export", help="write a QGC .params file of the vehicle's parameters")
    ex.add_argument("file", help="output .params file ('-' = stdout)")
    ex.add_argument("--from", dest="from_file", type=Path, default=None, metavar="PARAMFILE",
                    help="stored parameter file (parameters.bson) to apply on top of the airframe")
    ex.add_argument("--airframe", type=int, default=None,
                    help="PX4 SYS_AUTOSTART airframe (default: the stored file's, else 4001)")
    ex.add_argument("--sysid", type=int, default=None, help="vehicle id column (default MAV_SYS_ID)")
    im = sub.add_parser("import", help="apply a QGC .params file to a stored parameter file")
    im.add_argument("file", type=Path, help="input .params file")
    im.add_argument("--to", dest="to_file", type=Path, required=True, metavar="PARAMFILE",
                    help="stored parameter file to update (created if missing)")
    im.add_argument("--airframe", type=int, default=None,
                    help="PX4 SYS_AUTOSTART airframe (default: the stored file's, else 4001)")
    p.set_defaults(func=run_params)
    return p


def _airframe(explicit: int | None, stored: Path | None) -> int:
    if explicit is not None:
        return explicit
    if stored is not None and stored.exists():
        value = read_param_file(stored).get("SYS_AUTOSTART")
        if isinstance(value, int) and value > 0:
            return value
    return 4001


def vehicle_parameters(airframe: int, stored: Path | None) -> tuple[Parameters, dict[str, float | int]]:
    """The parameters ``fcu-emu sim`` would start with, and the baseline (airframe values)."""
    from hil.runner import VehicleConfig, build_parameters

    params, _ = build_parameters(VehicleConfig(airframe=airframe))
    baseline = snapshot_baseline(params)
    if stored is not None and stored.exists():
        report = load_params(params, stored)
        for line in report.warnings:
            print(f"fcu-emu params: {stored}: {line}", file=sys.stderr)
    params.take_changed()
    return params, baseline


def run_params(args: argparse.Namespace) -> int:
    try:
        if args.params_command == "export":
            return _export(args)
        return _import(args)
    except (ParamStorageError, ParamFileError, QgcParamsError, OSError) as exc:
        print(f"fcu-emu params: {exc}", file=sys.stderr)
        return 2


def _export(args: argparse.Namespace) -> int:
    params, _ = vehicle_parameters(_airframe(args.airframe, args.from_file), args.from_file)
    text = export_qgc(params, sysid=args.sysid)
    if args.file == "-":
        sys.stdout.write(text)
    else:
        Path(args.file).write_text(text)
        print(f"fcu-emu params: wrote {len(params)} parameters to {args.file}", file=sys.stderr)
    return 0


def _import(args: argparse.Namespace) -> int:
    text = args.file.read_text()
    params, baseline = vehicle_parameters(_airframe(args.airframe, args.to_file), args.to_file)
    report = import_qgc(params, text)
    n = save_params(params, args.to_file, baseline)
    print(f"fcu-emu params: applied {len(report.applied)} parameters from {args.file}; "
          f"{args.to_file} holds {n} non-default values", file=sys.stderr)
    if not report.ok:
        print(report.summary(), file=sys.stderr)
        return 1
    return 0


def main(argv: list[str] | None = None) -> int:
    """Stand-alone entry (``python -m hil.cli_params export ...``) until ``fcu-emu`` wires it."""
    parser = argparse.ArgumentParser(prog="fcu-emu")
    sub = parser.add_subparsers(dest="command", required=True)
    add_params_subcommand(sub)
    args = parser.parse_args(["params", *(sys.argv[1:] if argv is None else argv)])
    return run_params(args)


if __name__ == "__main__":
    sys.exit(main())
