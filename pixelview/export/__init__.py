"""Files for other programs: image formats chosen by extension (``images``), the sheet
description every sprite writer reads (``sheet``), and one small module per writer
(``aseprite``, ``godot``, ``preview``). See docs/sprites.md."""
