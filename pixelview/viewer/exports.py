"""What the viewer writes and reads besides models: screenshots, sprite sheets, the palette of
a frame, presets. Each is a function of the ``ViewerCore`` (the actions of viewer/actions.py
call them) that returns the state changes it asks for (a dict of ``ViewerState`` fields, or
None) for the core to apply, and every failure reaches the banner one way: ``report``.
"""

from __future__ import annotations

import time
from pathlib import Path

from .. import presets
from ..auto_palette import auto_palette, covered_blocks, write_hex
from ..buffers import write_frame_buffers
from ..errors import PixelviewError
from ..sprites.export.formats import write_formats
from ..sprites.render import SPRITE_DEFAULTS, render_sheet
from ..sprites.trim import trimmed


def reason(e: Exception) -> str:
    """The one-line cause of an error: an OSError's message (and file), else its text."""
    if isinstance(e, OSError) and e.strerror:
        return f"{e.strerror} ({e.filename})" if e.filename else e.strerror
    return str(e)


def report(core, what: str, e: Exception) -> None:
    """Show ``what: cause`` in the error banner (and the log); returns None for the caller."""
    core.show_error(f"{what}: {reason(e)}")
    return None


def load_preset(core, path) -> dict | None:
    """Use the preset at ``path`` (a .json or a pixelview PNG); the render size stays the
    window's."""
    ignored: list[str] = []
    try:
        loaded = presets.load_preset(path, warn=ignored.append)
    except PixelviewError as e:
        return report(core, "preset", e)
    for w in ignored:
        print(f"pixelview: warning: {Path(path).name}: {w}", flush=True)
    if not core.options.render_size:  # the render size follows the window, not the preset
        loaded = loaded.set("output", size=core.params.output.size)
    note = f" ({len(ignored)} unknown keys ignored: {ignored[0]}...)" if ignored else ""
    core.say(f"preset loaded from {path}{note}")
    return {"params": loaded}


def freeze_palette(core) -> dict | None:
    """The automatic palette of this frame, saved as .hex and set as dither.palette."""
    if core.frame is None or "pixelated" not in core.frame.stages:
        core.show_error("no frame to take a palette from")
        return None
    n = core.params.dither.auto_colors
    if core.params.dither.palette == "auto" and core.frame.palette is not None:
        pal = core.frame.palette
    else:
        with core.gpu.activate():
            pal = auto_palette(covered_blocks(core.frame.stage_texture("pixelated")), n)
    name = f"palette-{len(pal)}-{time.strftime('%Y%m%d-%H%M%S')}.hex"
    path = Path(core.options.screenshot_dir) / name
    try:
        write_hex(path, pal)
    except OSError as e:
        return report(core, "palette", e)
    core.say(f"palette of {len(pal)} colours saved to {path.resolve()} and in use")
    return {"params": core.params.set("dither", palette=str(path))}


def export_sprites(core) -> dict | None:
    """A sprite sheet of the current model with the current parameters."""
    if core.pipeline.scene is None:
        core.show_error("no model to make sprites of")
        return None
    p = core.params
    for stage, kv in SPRITE_DEFAULTS.items():
        if stage == "camera":
            kv = {"snap": True}          # the projection stays the one in the panel
        p = p.set(stage, **kv)
    stem = Path(core.model).stem if core.model else "sprites"
    stamp = time.strftime("%Y%m%d-%H%M%S")
    out = Path(core.options.screenshot_dir) / f"{stem}-sprites-{stamp}.png"
    try:
        sheet = render_sheet(core.pipeline, p, stem, hex_path=out.with_suffix(".hex"))
        if core.panel.sprite_trim:
            sheet = trimmed(sheet)
        written = write_formats(sheet, out, p, core.panel.sprite_formats or ["png"],
                                name=stem)
    except (OSError, PixelviewError) as e:
        return report(core, "sprites", e)
    first = str(written[0].resolve())
    core.say(f"sprite sheet ({len(sheet.frames)} sprites, {len(written)} files: "
             f"{', '.join(core.panel.sprite_formats or ['png'])}) saved beside {first}", 12.0)
    return {"last_sprites": first, "last_sprite_files": tuple(str(w.resolve()) for w in written)}


def screenshot(core) -> dict | None:
    if core.frame is None:
        core.show_error("no frame to save")
        return None
    try:
        path = presets.save_screenshot(core.frame.final_rgba8(), core.params,
                                       core.options.screenshot_dir, core.panel.screenshot_scale)
    except (OSError, PixelviewError) as e:
        return report(core, "screenshot", e)
    saved = str(path.resolve())
    if core.params.output.buffers:
        w, h = core.frame.size
        k = core.panel.screenshot_scale
        with core.gpu.activate():
            write_frame_buffers(path, core.frame, (w * k, h * k))
    core.say(f"screenshot saved to {saved}", 12.0)
    return {"last_screenshot": saved}


def save_preset(core, path) -> None:
    try:
        out = presets.save_preset(path, core.params)
    except OSError as e:
        return report(core, f"preset {path}", e)
    core.say(f"preset saved to {out.resolve()}")
