"""Files for other programs (docs/sprites.md): image formats chosen by extension and written
whole or not at all (``images``), the generic sheet description every sprite writer reads
(``sheet``), one small module per writer (``aseprite``, ``godot``, ``preview`` for GIF/APNG),
``trim`` (frames cut to their opaque pixels) and ``formats`` (``--format`` -> the writers)."""
