"""Dear ImGui on moderngl, for the texture API of Dear ImGui 1.92 (imgui-bundle >= 1.92).

moderngl-window 3.1.1's bundled ImGui renderer still asks the font atlas for
``get_tex_data_as_rgba32``, which Dear ImGui 1.92 removed: since 1.92 the renderer owns the
textures. A renderer that sets ``io.backend_flags |= RendererHasTextures`` receives, in
``ImDrawData.textures``, every ``ImTextureData`` with a status:

* ``want_create``: make a GPU texture of ``width x height`` from ``get_pixels_array()``, then
  ``set_tex_id(id)`` and ``set_status(ok)``;
* ``want_updates``: copy the rectangles ``updates`` (regions never used before) from the pixels,
  then ``set_status(ok)``;
* ``want_destroy`` (once ``unused_frames > 0``): free it, ``set_tex_id(0)``,
  ``set_status(destroyed)``.

Draw commands then name their texture by ``ImTextureID``; here that is the moderngl texture's GL
name (``glo``).

``ImGuiInput`` forwards the window's events (mouse, wheel, keys by pyglet key name, text, resize)
to ``ImGuiIO``. Everything GL goes through the ``GPU`` passed in; nothing here reaches a global.
"""

from __future__ import annotations

import ctypes

import moderngl
import numpy as np
from imgui_bundle import imgui

_VERTEX_SIZE = imgui.VERTEX_SIZE  # 2 f4 position, 2 f4 uv, 4 u1 colour
_INDEX_SIZE = imgui.INDEX_SIZE
assert _INDEX_SIZE == 4, "moderngl's vertex arrays default to 32-bit indices"


class ImGuiRenderer:
    """Draws ``imgui.get_draw_data()`` into the bound framebuffer and owns ImGui's textures.

    ``gpu.resources("imgui")`` holds every GL object, so ``gpu.tracker`` counts the font atlas
    and the vertex/index buffers, and ``release()`` frees them all.
    """

    def __init__(self, gpu) -> None:
        self.gpu = gpu
        self.ctx: moderngl.Context = gpu.ctx
        self.res = gpu.resources("imgui")
        self.program = gpu.shaders.program("viewer/imgui.vert", "viewer/imgui.frag", pin=True)
        self._textures: dict[int, moderngl.Texture] = {}  # ImTextureID -> texture
        self._vbo = self._ibo = self._vao = None
        self._vbo_cap = self._ibo_cap = 0
        io = imgui.get_io()
        io.backend_flags |= imgui.BackendFlags_.renderer_has_textures
        max_size = int(self.ctx.info["GL_MAX_TEXTURE_SIZE"])
        pio = imgui.get_platform_io()
        pio.renderer_texture_max_width = max_size
        pio.renderer_texture_max_height = max_size

    # -- textures -------------------------------------------------------------------------
    @property
    def texture_count(self) -> int:
        """ImGui-owned textures alive on the GPU (the font atlas pages)."""
        return len(self._textures)

    def update_textures(self, textures) -> None:
        """Apply the create/update/destroy requests of ``ImDrawData.textures``."""
        for tex in textures:
            status = tex.status
            if status == imgui.ImTextureStatus.want_create:
                self._create(tex)
            elif status == imgui.ImTextureStatus.want_updates:
                self._update(tex)
            elif status == imgui.ImTextureStatus.want_destroy and tex.unused_frames > 0:
                self._destroy(tex)

    def _pixels(self, tex) -> np.ndarray:
        if tex.format != imgui.ImTextureFormat.rgba32:
            raise RuntimeError(f"ImGui texture format {tex.format} is not RGBA32")
        return np.asarray(tex.get_pixels_array()).reshape(tex.height, tex.width, 4)

    def _create(self, tex) -> None:
        gl_tex = self.res.texture((tex.width, tex.height), 4, data=self._pixels(tex).tobytes(),
                                  filter=moderngl.LINEAR)
        self._textures[gl_tex.glo] = gl_tex
        tex.set_tex_id(gl_tex.glo)
        tex.set_status(imgui.ImTextureStatus.ok)

    def _update(self, tex) -> None:
        gl_tex = self._textures[tex.tex_id]
        pixels = self._pixels(tex)
        for r in tex.updates:
            block = np.ascontiguousarray(pixels[r.y:r.y + r.h, r.x:r.x + r.w])
            gl_tex.write(block.tobytes(), viewport=(r.x, r.y, r.w, r.h))
        tex.set_status(imgui.ImTextureStatus.ok)

    def _destroy(self, tex) -> None:
        gl_tex = self._textures.pop(tex.tex_id, None)
        if gl_tex is not None:
            self.res.release(gl_tex)
        tex.set_tex_id(0)
        tex.set_status(imgui.ImTextureStatus.destroyed)

    # -- drawing --------------------------------------------------------------------------
    def _ensure_buffers(self, vtx_bytes: int, idx_bytes: int) -> None:
        if vtx_bytes <= self._vbo_cap and idx_bytes <= self._ibo_cap and self._vao is not None:
            return
        for obj in (self._vao, self._vbo, self._ibo):
            if obj is not None:
                self.res.release(obj)
        self._vbo_cap = max(self._vbo_cap, _grow(vtx_bytes))
        self._ibo_cap = max(self._ibo_cap, _grow(idx_bytes))
        self._vbo = self.res.buffer(reserve=self._vbo_cap, dynamic=True)
        self._ibo = self.res.buffer(reserve=self._ibo_cap, dynamic=True)
        self._vao = self.res.vertex_array(
            self.program, [(self._vbo, "2f 2f 4f1", "in_pos", "in_uv", "in_color")],
            index_buffer=self._ibo)

    def render(self, draw_data, framebuffer: moderngl.Framebuffer) -> None:
        """Draw one frame's ImGui output into ``framebuffer`` (already sized to the display)."""
        if draw_data.textures is not None:
            self.update_textures(draw_data.textures)
        dw, dh = draw_data.display_size
        sx, sy = draw_data.framebuffer_scale
        fb_w, fb_h = int(dw * sx), int(dh * sy)
        if fb_w <= 0 or fb_h <= 0 or not len(draw_data.cmd_lists):
            return
        px, py = draw_data.display_pos
        l, r, t, b = px, px + dw, py, py + dh
        self.program["projection"].write(np.array(
            [[2 / (r - l), 0, 0, 0], [0, 2 / (t - b), 0, 0], [0, 0, -1, 0],
             [(r + l) / (l - r), (t + b) / (b - t), 0, 1]], dtype="f4").tobytes())
        self.program["tex"] = 0
        framebuffer.use()
        framebuffer.viewport = (0, 0, fb_w, fb_h)
        # a moderngl Scope is a GL object like any other: without release() its native object
        # outlives it (moderngl 5.13, gc_mode None: ~240 B a frame, the soak's RSS rise)
        scope = self.ctx.scope(framebuffer, enable=moderngl.BLEND)
        try:
            with scope:
                self.ctx.blend_func = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA,
                                       moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)
                self.ctx.blend_equation = moderngl.FUNC_ADD
                try:
                    for cl in draw_data.cmd_lists:
                        self._draw_list(cl, (px, py), (sx, sy), fb_h)
                finally:
                    self.ctx.scissor = None
                    self.ctx.blend_func = moderngl.DEFAULT_BLENDING
        finally:
            scope.release()

    def _draw_list(self, cl, origin, scale, fb_h: int) -> None:
        nv, ni = cl.vtx_buffer.size(), cl.idx_buffer.size()
        self._ensure_buffers(nv * _VERTEX_SIZE, ni * _INDEX_SIZE)
        self._vbo.write(ctypes.string_at(cl.vtx_buffer.data_address(), nv * _VERTEX_SIZE))
        self._ibo.write(ctypes.string_at(cl.idx_buffer.data_address(), ni * _INDEX_SIZE))
        for cmd in cl.cmd_buffer:
            if cmd.elem_count == 0:
                continue
            x0, y0, x1, y1 = cmd.clip_rect
            x0, x1 = (x0 - origin[0]) * scale[0], (x1 - origin[0]) * scale[0]
            y0, y1 = (y0 - origin[1]) * scale[1], (y1 - origin[1]) * scale[1]
            if x1 <= x0 or y1 <= y0:
                continue
            tex = self._textures.get(cmd.tex_ref.get_tex_id())
            if tex is None:
                continue  # not ours (destroyed, or a foreign id): skip rather than draw garbage
            tex.use(0)
            self.ctx.scissor = (int(x0), int(fb_h - y1), int(x1 - x0), int(y1 - y0))
            # ImGui's vertex offsets stay 0: RendererHasVtxOffset is not set (16-bit-safe lists)
            self._vao.render(moderngl.TRIANGLES, vertices=cmd.elem_count, first=cmd.idx_offset)

    def release(self) -> None:
        """Free every GL object; ImGui textures are marked destroyed so a later renderer
        re-creates them."""
        if imgui.get_current_context() is not None:
            for tex in imgui.get_platform_io().textures:
                if tex.tex_id in self._textures:
                    tex.set_tex_id(0)
                    tex.set_status(imgui.ImTextureStatus.destroyed)
        self._textures.clear()
        self.res.release()
        self._vao = self._vbo = self._ibo = None
        self._vbo_cap = self._ibo_cap = 0


def _grow(n: int) -> int:
    cap = 1 << 16
    while cap < n:
        cap <<= 1
    return cap


# pyglet key names (pyglet.window.key.symbol_string) -> ImGui keys
_KEYS = {
    "TAB": "tab", "LEFT": "left_arrow", "RIGHT": "right_arrow", "UP": "up_arrow",
    "DOWN": "down_arrow", "PAGEUP": "page_up", "PAGEDOWN": "page_down", "HOME": "home",
    "END": "end", "INSERT": "insert", "DELETE": "delete", "BACKSPACE": "backspace",
    "SPACE": "space", "ENTER": "enter", "RETURN": "enter", "ESCAPE": "escape",
    "NUM_ENTER": "keypad_enter", "APOSTROPHE": "apostrophe", "COMMA": "comma",
    "MINUS": "minus", "PERIOD": "period", "SLASH": "slash", "SEMICOLON": "semicolon",
    "EQUAL": "equal", "BRACKETLEFT": "left_bracket", "BACKSLASH": "backslash",
    "BRACKETRIGHT": "right_bracket", "QUOTELEFT": "grave_accent", "CAPSLOCK": "caps_lock",
    "LCTRL": "left_ctrl", "RCTRL": "right_ctrl", "LSHIFT": "left_shift",
    "RSHIFT": "right_shift", "LALT": "left_alt", "RALT": "right_alt", "LWINDOWS": "left_super",
    "RWINDOWS": "right_super", "LMETA": "left_super", "RMETA": "right_super",
}
_KEYS.update({c: c.lower() for c in "ABCDEFGHIJKLMNOPQRSTUVWXYZ"})
_KEYS.update({f"_{d}": f"_{d}" for d in range(10)})
_KEYS.update({f"F{d}": f"f{d}" for d in range(1, 13)})
_KEYS.update({f"NUM_{d}": f"keypad{d}" for d in range(10)})
_MODS = {"LCTRL": "mod_ctrl", "RCTRL": "mod_ctrl", "LSHIFT": "mod_shift", "RSHIFT": "mod_shift",
         "LALT": "mod_alt", "RALT": "mod_alt", "LWINDOWS": "mod_super", "RWINDOWS": "mod_super",
         "LMETA": "mod_super", "RMETA": "mod_super"}


def imgui_key(name: str):
    """The ImGui key of a pyglet key name, or None."""
    attr = _KEYS.get(name)
    return None if attr is None else getattr(imgui.Key, attr, None)


class ImGuiInput:
    """Forwards window events to ``ImGuiIO``. Coordinates are window pixels, origin top-left;
    mouse buttons are 0 = left, 1 = right, 2 = middle (ImGui's numbering)."""

    def __init__(self) -> None:
        self.io = imgui.get_io()

    def resize(self, size, framebuffer_size) -> None:
        self.io.display_size = (float(size[0]), float(size[1]))
        sx = framebuffer_size[0] / max(1, size[0])
        sy = framebuffer_size[1] / max(1, size[1])
        self.io.display_framebuffer_scale = (sx, sy)

    def mouse_pos(self, x: float, y: float) -> None:
        self.io.add_mouse_pos_event(float(x), float(y))

    def mouse_button(self, button: int, down: bool) -> None:
        self.io.add_mouse_button_event(button, down)

    def wheel(self, dx: float, dy: float) -> None:
        self.io.add_mouse_wheel_event(float(dx), float(dy))

    def key(self, name: str, down: bool) -> None:
        mod = _MODS.get(name)
        if mod is not None:
            self.io.add_key_event(getattr(imgui.Key, mod), down)
        key = imgui_key(name)
        if key is not None:
            self.io.add_key_event(key, down)

    def text(self, chars: str) -> None:
        for ch in chars:
            if ch.isprintable():
                self.io.add_input_character(ord(ch))

    @property
    def wants_mouse(self) -> bool:
        return bool(self.io.want_capture_mouse)
