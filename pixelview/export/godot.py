"""Godot ``SpriteFrames`` text resources (``.tres``) over a written sheet (docs/sprites.md).

Godot 4 (``format=3``): one ``AtlasTexture`` per frame (``region`` = the frame's rectangle in
the sheet; a trimmed frame gets ``margin`` = its offset and the trimmed-away size, so it keeps
its source size and position), one animation per tag with ``loop`` and ``speed``: frames play
for ``duration / speed`` seconds, so ``speed`` = 1000 / the tag's shortest frame in ms and each
frame's ``duration`` its length relative to that one. With a normal sheet the atlas is a
``CanvasTexture`` pairing the colour sheet (``diffuse_texture``) with the normal sheet
(``normal_texture``, the green-up convention Godot's 2-D lights read), nearest filtering.

Godot 3 (``format=2``, ``--format godot3``): the same regions; Godot 3's SpriteFrames has no
per-frame duration, so a tag's frames are repeated to the nearest multiple of its shortest
frame at ``speed`` = 1000 / that frame's ms; Godot 3 has no CanvasTexture, so with a normal
sheet every animation gets a twin ``NAME_normal`` over it (how Godot 3's AnimatedSprite finds
its normal maps).

Texture paths are relative to the ``.tres`` (Godot resolves a path without ``res://`` against
the resource's own folder), so sheet, normal sheet and resource move together.
"""

from __future__ import annotations

import json
from pathlib import Path

from .sheet import SheetDesc


def _num(v: float) -> str:
    v = float(v)
    return repr(round(v, 6)) if v != int(v) else f"{int(v)}.0"


def _timing(desc: SheetDesc, tag):
    ms = [max(1, desc.frames[i].duration_ms) for i in tag.frames]
    base = min(ms)
    return base, ms


def godot4(desc: SheetDesc, image: str, normal: str | None = None) -> str:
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
    for i, f in enumerate(desc.frames):
        x, y, w, h = f.rect
        text = (f'[sub_resource type="AtlasTexture" id="AtlasTexture_{i}"]\n'
                f'atlas = {atlas}\nregion = Rect2({x}, {y}, {w}, {h})\n')
        if (w, h) != f.source or f.offset != (0, 0):
            text += (f"margin = Rect2({f.offset[0]}, {f.offset[1]}, {f.source[0] - w}, "
                     f"{f.source[1] - h})\n")
        subs.append(text + "filter_clip = true\n")
    for tag in desc.tags:
        base, ms = _timing(desc, tag)
        frames = ",\n".join(f'{{\n"duration": {_num(m / base)},\n"texture": '
                            f'SubResource("AtlasTexture_{i}")\n}}'
                            for i, m in zip(tag.frames, ms))
        anims.append(f'{{\n"frames": [{frames}],\n"loop": {"true" if tag.loop else "false"},\n'
                     f'"name": &{json.dumps(tag.name)},\n"speed": {_num(1000.0 / base)}\n}}')
    head = (f'[gd_resource type="SpriteFrames" load_steps={len(ext) + len(subs) + 1} '
            f'format=3]\n')
    return "\n".join([head] + ext + [""] + subs
                     + [f"[resource]\nanimations = [{', '.join(anims)}]\n"])


def godot3(desc: SheetDesc, image: str, normal: str | None = None) -> str:
    """The Godot 3 resource text (``format=2``); with ``normal`` every animation gets a twin
    ``NAME_normal`` over the normal sheet, Godot 3's way of giving an AnimatedSprite its
    normal maps."""
    subs, anims = [], []
    sheets = [(1, "")] + ([(2, "_normal")] if normal is not None else [])
    for ext_id, _ in sheets:
        for i, f in enumerate(desc.frames):
            x, y, w, h = f.rect
            text = (f'[sub_resource type="AtlasTexture" id={len(subs) + 1}]\n'
                    f'atlas = ExtResource( {ext_id} )\nregion = Rect2( {x}, {y}, {w}, {h} )\n')
            if (w, h) != f.source or f.offset != (0, 0):
                text += (f"margin = Rect2( {f.offset[0]}, {f.offset[1]}, {f.source[0] - w}, "
                         f"{f.source[1] - h} )\n")
            subs.append(text + "filter_clip = true\n")
    n = len(desc.frames)
    for k, (_, suffix) in enumerate(sheets):
        for tag in desc.tags:
            base, ms = _timing(desc, tag)
            refs = []
            for i, m in zip(tag.frames, ms):
                refs += [f"SubResource( {k * n + i + 1} )"] * max(1, round(m / base))
            anims.append(f'{{\n"frames": [ {", ".join(refs)} ],\n'
                         f'"loop": {"true" if tag.loop else "false"},\n'
                         f'"name": {json.dumps(tag.name + suffix)},\n'
                         f'"speed": {_num(1000.0 / base)}\n}}')
    head = (f'[gd_resource type="SpriteFrames" load_steps={len(subs) + len(sheets) + 1} '
            f'format=2]\n')
    ext = [f'[ext_resource path="{image}" type="Texture" id=1]']
    if normal is not None:
        ext.append(f'[ext_resource path="{normal}" type="Texture" id=2]')
    return "\n".join([head, "\n".join(ext) + "\n"] + subs
                     + [f"[resource]\nanimations = [ {', '.join(anims)} ]\n"])


def write(desc: SheetDesc, path, image_path, normal_path=None, version: int = 4) -> Path:
    from .images import write_text

    path = Path(path)
    rel = Path(image_path).name
    nrel = None if normal_path is None else Path(normal_path).name
    text = godot3(desc, rel, nrel) if version == 3 else godot4(desc, rel, nrel)
    return write_text(path, text)
