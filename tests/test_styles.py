"""Named styles (issue 20; docs/lines.md "Styles"): every shipped style file loads and
validates (a failing one is a packaging bug), ``paper`` is the paper's chain, explicit options
override a style, an unknown name is one line listing the known ones (exit 2), old presets
load unchanged, and what ``sprites`` defaults to."""

from __future__ import annotations

import json

import pytest

from pixelview import cli, styles
from pixelview.params import ChainParams
from pixelview.params_art import ArtParams
from pixelview.presets import load_preset


@pytest.mark.parametrize("name", styles.names())
def test_every_shipped_style_loads(name):
    p = styles.apply_style(name)
    assert isinstance(p, ChainParams)
    assert ChainParams.from_dict(p.to_dict()) == p
    load_preset(styles.style_path(name), warn=lambda m: pytest.fail(m))   # no unknown key


def test_the_styles_shipped():
    assert {"paper", "clean", "retro"} <= set(styles.names())
    assert styles.apply_style("paper") == ChainParams()
    clean = styles.apply_style("clean")
    assert clean.art.pixel_perfect and clean.art.flat_fill and clean.dither.mode == "none"
    assert styles.apply_style("retro").dither.mode == "bayer"


def _render_params(argv):
    args = cli.build_parser().parse_args(["render", "m.glb", "-o", "x.png", *argv])
    return cli._params(args)


def test_explicit_options_override_the_style():
    p = _render_params(["--style", "clean", "--dither", "bayer", "--no-pixel-perfect"])
    assert p.dither.mode == "bayer" and not p.art.pixel_perfect
    assert p.art.flat_fill == styles.apply_style("clean").art.flat_fill
    assert _render_params([]) == ChainParams()          # render's default: paper


def test_an_unknown_style_is_one_line_and_exit_2(capsys, cube_obj, tmp_path):
    rc = cli.main(["render", cube_obj, "-o", str(tmp_path / "x.png"), "--style", "nope"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1
    for name in styles.names():
        assert name in err[0]
    assert not (tmp_path / "x.png").exists()


def test_old_presets_load_unchanged(tmp_path):
    old = ChainParams().set("dither", levels=3).to_dict()
    del old["art"]                                     # a preset from before the art stage
    path = tmp_path / "old.json"
    path.write_text(json.dumps(old))
    p = load_preset(path, warn=lambda m: pytest.fail(m))
    assert p.art == ArtParams() and p.dither.levels == 3
    assert p == ChainParams().set("dither", levels=3)


def test_sprites_default_to_the_clean_style_unless_a_preset_is_given(tmp_path):
    from pixelview.sprites.render import SPRITE_DEFAULTS
    from pixelview.sprites.cli import sheet_params_of

    parser = cli.build_parser()
    args = parser.parse_args(["sprites", "m.glb", "-o", "s.png"])
    want = styles.apply_style(styles.SPRITES_DEFAULT).apply(SPRITE_DEFAULTS)
    assert sheet_params_of(args) == want
    path = tmp_path / "p.json"
    path.write_text(json.dumps({"dither": {"levels": 4}}))
    args = parser.parse_args(["sprites", "m.glb", "-o", "s.png", "--preset", str(path)])
    assert not sheet_params_of(args).art.pixel_perfect
    args = parser.parse_args(["sprites", "m.glb", "-o", "s.png", "--style", "paper"])
    assert sheet_params_of(args) == ChainParams().apply(SPRITE_DEFAULTS)


def test_the_viewer_switches_styles_and_keeps_the_scene_settings():
    p = ChainParams().set("camera", yaw=80.0).set("lighting", resolution="block")
    clean = styles.switch_style(p, "clean")
    assert clean.camera.yaw == 80.0 and clean.lighting.resolution == "block"
    assert clean.art == styles.apply_style("clean").art
    assert styles.matching_style(clean) == "clean"
    back = styles.switch_style(clean, "paper")
    assert back == p and styles.matching_style(back) == "paper"
    assert styles.matching_style(clean.set("dither", levels=3)) is None


def test_the_viewer_takes_a_style_and_its_default_is_paper():
    from pixelview.viewer.options import argument_parser, options_from_args

    o = options_from_args(argument_parser().parse_args(["--style", "clean", "--levels", "3"]))
    assert o.params.art == styles.apply_style("clean").art and o.params.dither.levels == 3
    assert options_from_args(argument_parser().parse_args([])).params.art == ArtParams()


def test_the_panel_finds_the_style_when_the_parameters_change_not_every_frame(
        headless_viewer, monkeypatch):
    from pixelview.viewer import panel as panel_module

    calls = []
    real = panel_module.matching_style
    monkeypatch.setattr(panel_module, "matching_style",
                        lambda p: calls.append(p) or real(p))
    v = headless_viewer(size=(640, 400))
    v.frame(3)
    assert len(calls) == 1 and v.core.panel._style_of[1] == "paper"
    v.core.apply(params=styles.switch_style(v.core.params, "clean"))
    v.frame(2)
    assert len(calls) == 2 and v.core.panel._style_of[1] == "clean"
    v.core.apply(params=v.core.params.set("dither", levels=3))
    v.frame()
    assert len(calls) == 3 and v.core.panel._style_of[1] is None
