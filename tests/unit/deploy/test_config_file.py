"""``--config FILE.toml``: every sim/bench option as a key, the command line wins, bad files are
answered with the file and key named."""

from __future__ import annotations

from pathlib import Path

import pytest

from hil.cli import build_parser, main
from hil.config_file import ConfigError, apply_config, subparser

ROOT = Path(__file__).resolve().parents[3]


def parse(tmp_path: Path, toml: str, *cli: str, command: str = "bench"):
    cfg = tmp_path / "fcu.toml"
    cfg.write_text(toml)
    parser = build_parser()
    argv = [command, "--config", str(cfg), *cli]
    args = parser.parse_args(argv)
    return apply_config(subparser(parser, command), args, argv)


def test_every_kind_of_option(tmp_path):
    args = parse(tmp_path, '''
mavlink = ["serial:///dev/serial0?baud=921600&mode=normal", "udp://:14600?remote=10.0.0.2:14550"]
no-sitl-links = true
output = "dronecan+socketcan://can0?arm=1"
rc = ["sbus:///dev/ttyAMA1"]
params_file = ["rig.params"]
param-file = "state/parameters.bson"
duration = 12.5
instance = 3
home = [47.0, 8.5, 400]
seed = 7
rt-priority = 40
cpu = "1"
[param]
MAV_SYS_ID = 2
IMU_GYRO_RATEMAX = 250
''')
    assert [lc.url for lc in args.mavlink] == ["serial:///dev/serial0?baud=921600",
                                               "udp://:14600?remote=10.0.0.2:14550"]
    assert [lc.profile for lc in args.mavlink] == ["normal", "onboard"]
    assert args.no_sitl_links is True
    assert args.output == ["dronecan+socketcan://can0?arm=1"]
    assert args.rc == ["sbus:///dev/ttyAMA1"]
    assert args.params_file == [tmp_path / "rig.params"]
    assert args.param_file == tmp_path / "state/parameters.bson"
    assert args.duration == 12.5 and args.instance == 3 and args.seed == 7
    assert args.home == (47.0, 8.5, 400.0)
    assert args.param == [("MAV_SYS_ID", 2), ("IMU_GYRO_RATEMAX", 250)]
    assert args.rt_priority == 40 and args.cpu == {1}


def test_the_command_line_overrides_the_file(tmp_path):
    args = parse(tmp_path, 'duration = 5\noutput = ["virtual://a"]\nlockstep = true\nseed = 3\n',
                 "--duration", "1", "--output", "virtual://b", "--speed", "2")
    assert args.duration == 1.0
    assert args.output == ["virtual://b"]
    assert args.lockstep is False and args.speed == 2.0
    assert args.seed == 3


@pytest.mark.parametrize("toml, words", [
    ("durashun = 3\n", ["unknown option 'durashun'", "did you mean 'duration'"]),
    ("duration = 'soon'\n", ["duration", "soon"]),
    ("no-sitl-links = 1\n", ["no-sitl-links", "true or false"]),
    ("home = '1,2'\n", ["home", "LAT,LON,ALT"]),
    ("param = ['X']\n", ["param", "NAME=VALUE"]),
    ("lockstep = true\nspeed = 2\n", ["cannot be combined"]),
    ("instance = true\n", ["instance", "not a boolean"]),
    ("mavlink = 'serial:///dev/x?mode=fast'\n", ["mode must be one of"]),
    ("duration = [1, 2]\n", ["duration", "single value"]),
    ("= broken", ["not valid TOML"]),
])
def test_bad_files_are_answered(tmp_path, toml, words):
    with pytest.raises(ConfigError) as exc:
        parse(tmp_path, toml)
    for w in words:
        assert w in str(exc.value), str(exc.value)
    assert str(tmp_path / "fcu.toml") in str(exc.value)


def test_main_reports_a_bad_file_and_exits_2(tmp_path, capsys):
    cfg = tmp_path / "x.toml"
    cfg.write_text("nonsense = 1\n")
    assert main(["bench", "--config", str(cfg)]) == 2
    assert "unknown option 'nonsense'" in capsys.readouterr().err
    assert main(["bench", "--config", str(tmp_path / "missing.toml")]) == 2
    assert "cannot read" in capsys.readouterr().err


def test_the_pi_examples_parse():
    for name in ("bench.toml", "sim.toml"):
        parser = build_parser()
        argv = ["bench", "--config", str(ROOT / "config/pi" / name)]
        args = apply_config(subparser(parser, "bench"), parser.parse_args(argv), argv)
        assert args.mavlink[0].url == "serial:///dev/serial0?baud=921600"
        for f in args.params_file:
            assert f.exists(), f
    bench = ROOT / "config/pi/bench.toml"
    parser = build_parser()
    argv = ["bench", "--config", str(bench)]
    args = apply_config(subparser(parser, "bench"), parser.parse_args(argv), argv)
    assert args.output == ["dronecan+socketcan://can0?arm=1"] and args.rc == ["sbus:///dev/ttyAMA1"]
