"""A small file browser drawn with ImGui: works in any window, Xvfb included (no desktop portal,
zenity or kdialog needed, which ``portable_file_dialogs`` would call).

``FileBrowser.open(purpose, extensions, save=False)`` shows it; ``draw()`` returns
``(purpose, path)`` once the user picked a file, else None.
"""

from __future__ import annotations

import os
from pathlib import Path

from imgui_bundle import imgui

from ..scene.readers.load import supported_extensions

MODEL_EXTENSIONS = tuple(supported_extensions())
PRESET_EXTENSIONS = (".json", ".png")


class FileBrowser:
    def __init__(self, start: str | os.PathLike | None = None) -> None:
        self.dir = Path(start or os.getcwd()).resolve()
        self.purpose: str | None = None
        self.extensions: tuple[str, ...] = ()
        self.save = False
        self.name = ""
        self.error = ""
        self._entries: list[tuple[str, bool]] | None = None
        self.rects: dict[str, tuple[float, float, float, float]] = {}  # widgets, for automation

    @property
    def is_open(self) -> bool:
        return self.purpose is not None

    def open(self, purpose: str, extensions=(), save: bool = False, name: str = "") -> None:
        self.purpose, self.extensions, self.save, self.name = purpose, tuple(extensions), save, name
        self.error = ""
        self._entries = None

    def close(self) -> None:
        self.purpose = None
        self.rects = {}

    def _list(self) -> list[tuple[str, bool]]:
        if self._entries is None:
            try:
                items = sorted(os.scandir(self.dir), key=lambda e: (not e.is_dir(), e.name.lower()))
                self._entries = [(e.name, e.is_dir()) for e in items if not e.name.startswith(".")
                                 and (e.is_dir() or not self.extensions
                                      or e.name.lower().endswith(self.extensions))]
                self.error = ""
            except OSError as e:
                self._entries, self.error = [], f"{self.dir}: {e.strerror or e}"
        return self._entries

    def _cd(self, path: Path) -> None:
        self.dir, self._entries = path.resolve(), None

    def _record(self, key: str) -> None:
        lo, hi = imgui.get_item_rect_min(), imgui.get_item_rect_max()
        self.rects[key] = (lo.x, lo.y, hi.x, hi.y)

    def draw(self) -> tuple[str, str] | None:
        if self.purpose is None:
            return None
        picked = None
        vp = imgui.get_main_viewport()
        imgui.set_next_window_pos((vp.size.x * 0.5, vp.size.y * 0.5), imgui.Cond_.appearing,
                                  (0.5, 0.5))
        imgui.set_next_window_size((560, 420), imgui.Cond_.appearing)
        title = ("Save " if self.save else "Open ") + self.purpose.replace("_", " ")
        visible, keep = imgui.begin(f"{title}###file_browser", True,
                                    imgui.WindowFlags_.no_collapse)
        if visible:
            changed, text = imgui.input_text("folder", str(self.dir),
                                             imgui.InputTextFlags_.enter_returns_true)
            if changed and Path(text).is_dir():
                self._cd(Path(text))
            if imgui.button("Up") and self.dir.parent != self.dir:
                self._cd(self.dir.parent)
            imgui.same_line()
            imgui.text(f"filter: {' '.join(self.extensions) or 'all files'}")
            if self.error:
                imgui.text_colored((1.0, 0.45, 0.4, 1.0), self.error)
            if imgui.begin_child("entries", (0, -60), imgui.ChildFlags_.borders):
                for name, is_dir in self._list():
                    label = name + ("/" if is_dir else "")
                    clicked, _ = imgui.selectable(label, name == self.name,
                                                  imgui.SelectableFlags_.allow_double_click)
                    if clicked:
                        if is_dir:
                            self._cd(self.dir / name)
                            break
                        self.name = name
                        if imgui.is_mouse_double_clicked(0):
                            picked = str(self.dir / name)
            imgui.end_child()
            _, self.name = imgui.input_text("file name", self.name)
            self._record("file_name")
            if imgui.button("Save" if self.save else "Open") and self.name:
                picked = str(self.dir / self.name)
            self._record("ok")
            imgui.same_line()
            if imgui.button("Cancel"):
                keep = False
        imgui.end()
        result = None
        if picked is not None:
            result = (self.purpose, picked)
            keep = False
        if not keep:
            self.close()
        return result
