"""The command line as real subcommands from one table (pixelview/cli.py COMMANDS): each has its
own --help, the benchmark's stability run is a subcommand, every WxH goes through one parser."""

from __future__ import annotations

import argparse

import pytest

from pixelview import cli
from pixelview.params_cli import parse_size


def test_every_command_is_a_subcommand_with_its_own_help(capsys):
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    assert tuple(sub.choices) == cli.NAMES == ("view", "render", "stylize", "sprites", "bench")
    for name in cli.NAMES:
        with pytest.raises(SystemExit) as e:
            parser.parse_args([name, "--help"])
        assert e.value.code == 0
        assert f"usage: pixelview {name}" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        parser.parse_args(["bench", "stability", "--help"])
    assert "--frames" in capsys.readouterr().out
    a = parser.parse_args(["bench", "stability", "--size", "64x40"])
    assert a.bench_command == "stability" and a.size == (64, 40)
    assert parser.parse_args(["bench", "--quick"]).bench_command is None


def test_the_default_command_is_the_viewer():
    a = cli.build_parser().parse_args(["view", "model.glb", "--window-size", "800x600"])
    assert a.model == "model.glb" and a.window_size == (800, 600)
    assert a.run.__module__ == "pixelview.viewer.options"


@pytest.mark.parametrize("argv", [["render", "m.glb", "-o", "x.png", "--size", "12"],
                                  ["view", "--window-size", "0x3"],
                                  ["bench", "stability", "--size", "axb"]])
def test_one_size_syntax_one_line_errors(argv, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("pixelview: error: argument --")
    assert "size" in err[0]


def test_parse_size():
    assert parse_size("1280x720") == (1280, 720) == parse_size("1280X720")
    with pytest.raises(argparse.ArgumentTypeError, match="out of range"):
        parse_size("20000x10", limit=16384)
