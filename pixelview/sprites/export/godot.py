"""Godot ``SpriteFrames`` text resources (``.tres``) over a written sheet (docs/sprites.md).

Godot 4 (``format=3``): one ``AtlasTexture`` per frame (``region`` = the frame's rectangle in
the sheet; a trimmed frame gets ``margin`` = its offset and the trimmed-away size, so it keeps
its source size and position), one animation per tag with ``loop`` and ``speed``: frames play
for ``duration / speed`` seconds, so ``speed`` = 1000 / the tag's shortest frame in ms and each
frame's ``duration`` its length relative to that one (the sheet's milliseconds, whose running
sum is the clip's time: 83, 84, 83 ms at 12 fps are 1.0, 1.012048, 1.0). With a normal sheet
the atlas is a ``CanvasTexture`` pairing the colour sheet (``diffuse_texture``) with the normal sheet
(``normal_texture``, the green-up convention Godot's 2-D lights read), nearest filtering.

Godot 3 (``format=2``, ``--format godot3``): the same regions; Godot 3's SpriteFrames has no
per-frame duration, so a tag's frames are repeated to the nearest multiple of its usual
(median) frame and ``speed`` = the repeats / the tag's time: the loop's length is exact, each
frame within half a usual frame of its time. Godot 3 has no CanvasTexture, so with a normal
sheet every animation gets a twin ``NAME_normal`` over it (how Godot 3's AnimatedSprite finds
its normal maps).

Texture paths are relative to the ``.tres`` (Godot resolves a path without ``res://`` against
the resource's own folder), so sheet, normal sheet and resource move together.
"""

from __future__ import annotations

import json
from pathlib import Path

from ...image_files import write_text
from ..sheet import Sheet


def _num(v: float) -> str:
    v = float(v)
    return repr(round(v, 6)) if v != int(v) else f"{int(v)}.0"


def _timing(sheet: Sheet, tag):
    """(the tag's shortest frame in ms, each frame's ms): Godot 4's ``speed`` = 1000 / base,
    a frame's ``duration`` = its ms / base, so the frames play their milliseconds exactly."""
    ms = [max(1, sheet.frames[i].duration_ms) for i in tag.frames]
    return min(ms), ms


def _godot3_timing(sheet: Sheet, tag):
    """(speed, repeats of each frame): Godot 3 plays every frame 1 / speed seconds, so a frame
    is repeated to the nearest multiple of the tag's usual (median) frame, and ``speed`` makes
    the repeats last the tag's whole time: the loop is exact, a frame is off by less than half
    a usual frame (83 / 84 ms frames at 12 fps play at speed = frames / the clip's time)."""
    ms = [max(1, sheet.frames[i].duration_ms) for i in tag.frames]
    base = sorted(ms)[len(ms) // 2]
    reps = [max(1, round(m / base)) for m in ms]
    return 1000.0 * sum(reps) / sum(ms), reps


def godot4(sheet: Sheet, image: str, normal: str | None = None) -> str:
    """The Godot 4 resource text; ``image`` / ``normal``: the sheets' paths relative to it."""
    subs, anims = [], []
    atlas = 'ExtResource("1_sheet")'
    ext = [f'[ext_resource type="Texture2D" path="{image}" id="1_sheet"]']
    if normal is not None:
        ext.append(f'[ext_resource type="Texture2D" path="{normal}" id="2_normal"]')
        subs.append('[sub_resource type="CanvasTexture" id="CanvasTexture_sheet"]\n'
                    'diffuse_texture = ExtResource("1_sheet")\n'
                    'normal_texture = ExtResource("2_normal")\n'
                    'texture_filter = 1\n')
        atlas = 'SubResource("CanvasTexture_sheet")'
    for i, f in enumerate(sheet.frames):
        x, y, w, h = f.rect
        text = (f'[sub_resource type="AtlasTexture" id="AtlasTexture_{i}"]\n'
                f'atlas = {atlas}\nregion = Rect2({x}, {y}, {w}, {h})\n')
        if (w, h) != f.source or f.offset != (0, 0):
            text += (f"margin = Rect2({f.offset[0]}, {f.offset[1]}, {f.source[0] - w}, "
                     f"{f.source[1] - h})\n")
        subs.append(text + "filter_clip = true\n")
    for tag in sheet.tags:
        base, ms = _timing(sheet, tag)
        frames = ",\n".join(f'{{\n"duration": {_num(m / base)},\n"texture": '
                            f'SubResource("AtlasTexture_{i}")\n}}'
                            for i, m in zip(tag.frames, ms))
        anims.append(f'{{\n"frames": [{frames}],\n"loop": {"true" if tag.loop else "false"},\n'
                     f'"name": &{json.dumps(tag.name)},\n"speed": {_num(1000.0 / base)}\n}}')
    head = (f'[gd_resource type="SpriteFrames" load_steps={len(ext) + len(subs) + 1} '
            f'format=3]\n')
    return "\n".join([head] + ext + [""] + subs
                     + [f"[resource]\nanimations = [{', '.join(anims)}]\n"])


def godot3(sheet: Sheet, image: str, normal: str | None = None) -> str:
    """The Godot 3 resource text (``format=2``); with ``normal`` every animation gets a twin
    ``NAME_normal`` over the normal sheet, Godot 3's way of giving an AnimatedSprite its
    normal maps."""
    subs, anims = [], []
    sheets = [(1, "")] + ([(2, "_normal")] if normal is not None else [])
    for ext_id, _ in sheets:
        for i, f in enumerate(sheet.frames):
            x, y, w, h = f.rect
            text = (f'[sub_resource type="AtlasTexture" id={len(subs) + 1}]\n'
                    f'atlas = ExtResource( {ext_id} )\nregion = Rect2( {x}, {y}, {w}, {h} )\n')
            if (w, h) != f.source or f.offset != (0, 0):
                text += (f"margin = Rect2( {f.offset[0]}, {f.offset[1]}, {f.source[0] - w}, "
                         f"{f.source[1] - h} )\n")
            subs.append(text + "filter_clip = true\n")
    n = len(sheet.frames)
    for k, (_, suffix) in enumerate(sheets):
        for tag in sheet.tags:
            speed, reps = _godot3_timing(sheet, tag)
            refs = []
            for i, r in zip(tag.frames, reps):
                refs += [f"SubResource( {k * n + i + 1} )"] * r
            anims.append(f'{{\n"frames": [ {", ".join(refs)} ],\n'
                         f'"loop": {"true" if tag.loop else "false"},\n'
                         f'"name": {json.dumps(tag.name + suffix)},\n'
                         f'"speed": {_num(speed)}\n}}')
    head = (f'[gd_resource type="SpriteFrames" load_steps={len(subs) + len(sheets) + 1} '
            f'format=2]\n')
    ext = [f'[ext_resource path="{image}" type="Texture" id=1]']
    if normal is not None:
        ext.append(f'[ext_resource path="{normal}" type="Texture" id=2]')
    return "\n".join([head, "\n".join(ext) + "\n"] + subs
                     + [f"[resource]\nanimations = [ {', '.join(anims)} ]\n"])


def write(sheet: Sheet, path, image_path, normal_path=None, version: int = 4) -> Path:
    path = Path(path)
    rel = Path(image_path).name
    nrel = None if normal_path is None else Path(normal_path).name
    text = godot3(sheet, rel, nrel) if version == 3 else godot4(sheet, rel, nrel)
    return write_text(path, text)
