"""Sprite sheets of animated characters (docs/animation.md, "Sprite sheets"): clips by name /
index / all, --fps stepped frames with per-frame durations, one tag per clip x direction, the
in-place option keeping the projected root within one block, and a warning for a clip that
moves nothing visible."""

from __future__ import annotations

import numpy as np
import pytest

from pixelview import cli
from pixelview.sprites import render as sprites
from pixelview.errors import ParamError
from pixelview.sprites.export.json_atlas import to_json
from pixelview.params import ChainParams
from pixelview.scene.animation import remove_root_motion, root_node, world_matrices
from pixelview.scene.readers.load import load_scene

from loader_util import MODELS

ANIMATED = MODELS / "animated"
LUMBERJACK = ANIMATED / "lumberjack" / "lumberjack.glb"
GREENMAN = ANIMATED / "greenman" / "greenman.glb"
needs = pytest.mark.skipif(not LUMBERJACK.is_file(), reason="animated test models missing")
S = 32


def sheet_params(**sp):
    return (ChainParams().set("pixelate", pixel_size=2).apply(sprites.SPRITE_DEFAULTS)
            .set("sprites", directions=2, sprite_size=S, **sp))


@needs
def test_a_walk_at_12_fps_has_stepped_frames_that_differ(pipeline):
    s = load_scene(LUMBERJACK)
    walk = next(a for a in s.animations if a.name == "Walk")
    pipeline.set_scene(s)
    sheet = sprites.render_sheet(pipeline, sheet_params(clips="Walk", fps=12.0), name="lj")
    n = int(round(walk.duration * 12))
    assert sheet.image.shape == (n * S, 2 * S, 4)
    rows = [sheet.image[r * S:(r + 1) * S, :S] for r in range(n)]
    assert len({r.tobytes() for r in rows}) == n, "every frame of the walk differs"
    atlas = to_json(sheet)
    tags = atlas["meta"]["frameTags"]
    assert [(t["from"], t["to"]) for t in tags] == [(0, n - 1), (n, 2 * n - 1)]
    durs = [f["duration"] for f in list(atlas["frames"].values())[:n]]
    assert abs(sum(durs) - 1000 * walk.duration) <= n      # the loop adds up to the clip
    times = atlas["meta"]["pixelview"]["clips"][0]["times"]
    assert times[0] == 0.0 and times[-1] < walk.duration   # frame 0 is not repeated


@needs
def test_all_clips_get_a_tag_per_clip_and_direction(pipeline):
    s = load_scene(GREENMAN)
    pipeline.set_scene(s)
    sheet = sprites.render_sheet(pipeline, sheet_params(clips="all", fps=8.0), name="gm")
    frames = [max(1, round(a.duration * 8)) for a in s.animations]
    tags = to_json(sheet)["meta"]["frameTags"]
    assert len(tags) == 2 * len(s.animations)
    assert [t["to"] - t["from"] + 1 for t in tags] == frames * 2
    assert tags[1]["name"].startswith(s.animations[1].name)
    assert sheet.image.shape[0] == sum(frames) * S
    by_index = sprites.render_sheet(pipeline, sheet_params(clips="2", fps=8.0), name="gm")
    by_name = sprites.render_sheet(pipeline, sheet_params(clips="2_move", fps=8.0), name="gm")
    assert np.array_equal(by_index.image, by_name.image)
    with pytest.raises(ParamError, match="no clip 'jump'.*2: 2_move"):
        sprites.render_sheet(pipeline, sheet_params(clips="jump"), name="gm")


def _projected_ground(scene, anim, t, camera, in_place):
    """The clip's root node's ground point (its world x, z; y of the clip's start) in sprite
    pixels (blocks) of a cell rendered with ``camera``. The vertical bob of a walk stays: only
    the horizontal travel is root motion (docs/animation.md)."""
    w = world_matrices(scene, anim, t)
    if in_place:
        w = remove_root_motion(scene, anim, w, t)
    root = root_node(scene, anim)
    g = w[root][:3, 3].copy()
    g[1] = world_matrices(scene, anim, 0.0)[root][1, 3]
    p = camera.proj @ camera.view @ np.append(g, 1.0)
    ndc = p[:2] / p[3]
    return np.array([(ndc[0] + 1) * 0.5 * S, (1 - ndc[1]) * 0.5 * S])


def walking_forward(scene, name, speed):
    """``scene`` with clip ``name``'s root translation drifting ``speed`` world units per second
    along world x (the lumberjack walks on the spot in the file)."""
    import dataclasses

    anim = next(a for a in scene.animations if a.name == name)
    root = root_node(scene, anim)
    parent = world_matrices(scene, None, 0.0)[scene.nodes[root].parent]
    local_x = np.linalg.solve(parent[:3, :3], [1.0, 0.0, 0.0])
    chans = []
    for c in anim.channels:
        if c.node == root and c.path == "translation":
            c = dataclasses.replace(c, values=c.values + speed * c.times[:, None] * local_x)
        chans.append(c)
    new = dataclasses.replace(anim, channels=chans)
    return dataclasses.replace(scene, animations=[new if a is anim else a
                                                  for a in scene.animations]), new


@needs
def test_in_place_keeps_the_projected_root_within_one_block(pipeline):
    s, walk = walking_forward(load_scene(LUMBERJACK), "Walk", 1.5)
    pipeline.set_scene(s)
    spread = {}
    for in_place in (False, True):
        sheet = sprites.render_sheet(pipeline, sheet_params(clips="Walk", fps=12.0,
                                                            in_place=in_place), name="lj")
        n = len(sheet.frames) // 2
        for d in range(2):
            cams = [(f.view.clip, f.view.time, f.view.camera)
                    for f in sheet.frames[d * n:(d + 1) * n]]
            pts = np.array([_projected_ground(s, walk, t, cam, in_place) for _, t, cam in cams])
            spread[(in_place, d)] = float(np.abs(pts - pts[0]).max())
    assert all(spread[(True, d)] <= 1.0 for d in range(2)), spread
    assert max(spread[(False, d)] for d in range(2)) > 3.0, spread   # it does travel


def test_a_clip_that_moves_nothing_is_warned(tmp_path, pipeline):
    from loader_util import read_glb, write_glb
    from test_skinning import bar

    p = bar(tmp_path)
    tree, binary = read_glb(p)
    acc = tree["accessors"][tree["animations"][0]["samplers"][0]["output"]]
    off = tree["bufferViews"][acc["bufferView"]]["byteOffset"]
    binary = bytearray(binary)
    binary[off + 16:off + 32] = binary[off:off + 16]      # both keys the rest rotation
    write_glb(p, tree, bytes(binary))
    s = load_scene(p)
    pipeline.set_scene(s)
    sheet = sprites.render_sheet(pipeline, sheet_params(frames=3), name="bar")
    assert any("clip 'bend' moves nothing visible" in w for w in sheet.warnings), sheet.warnings
    moving = sprites.render_sheet(pipeline.set_scene(load_scene(bar(tmp_path, name="b.glb")))
                                  or pipeline, sheet_params(frames=3), name="bar")
    assert moving.warnings == []


@needs
def test_cli_clips_and_fps(tmp_path, capsys):
    out = tmp_path / "gm.png"
    rc = cli.main(["sprites", str(GREENMAN), "-o", str(out), "--clips", "2_move,1",
                   "--fps", "6", "--directions", "1", "--size", "24"])
    assert rc == 0 and out.is_file()
    rc = cli.main(["sprites", str(GREENMAN), "-o", str(out), "--clips", "nope"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and err[-1].startswith("pixelview: error: sprites.clips: no clip 'nope'")
