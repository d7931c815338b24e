"""Built-in palettes and palette files (``pixelview.palettes``)."""

from __future__ import annotations

import numpy as np
import pytest

from pixelview.errors import ParamError
from pixelview.palettes import BUILTIN, NES_2C02_64, load_palette, palette_codes


def codes(name):
    return [f"{r:02X}{g:02X}{b:02X}" for r, g, b in palette_codes(load_palette(name))]


def test_builtin_sizes_and_published_colours():
    assert len(codes("pico8")) == 16
    assert codes("pico8")[:3] == ["000000", "1D2B53", "7E2553"] and codes("pico8")[15] == "FFCCAA"
    assert codes("gameboy") == ["0F380F", "306230", "8BAC0F", "9BBC0F"]
    assert len(NES_2C02_64.split()) == 64
    nes = codes("nes")
    assert len(nes) == len(set(nes)) == 55 and nes[0] == "7C7C7C" and "000000" in nes
    cga = codes("cga")
    assert len(cga) == 16 and cga[6] == "AA5500" and cga[15] == "FFFFFF"
    assert codes("cga4_1_high") == ["000000", "55FFFF", "FF55FF", "FFFFFF"]
    assert codes("grey4") == ["000000", "555555", "AAAAAA", "FFFFFF"]
    for name in BUILTIN:
        p = load_palette(name)
        assert p.dtype == np.float64 and p.shape[1] == 3 and 1 <= len(p) <= 256
        assert np.all((0 <= p) & (p <= 1))
    assert np.array_equal(load_palette("PICO8"), load_palette("pico8"))


def test_hex_and_gpl_files(tmp_path):
    h = tmp_path / "p.hex"
    h.write_text("ff0000\n#00FF00\n\n0000ff\n")
    np.testing.assert_array_equal(load_palette(h), [[1, 0, 0], [0, 1, 0], [0, 0, 1]])
    g = tmp_path / "p.gpl"
    g.write_text("GIMP Palette\nName: test\nColumns: 4\n# comment\n255 0 0 Red\n  0 128 255\t"
                 "Blue-ish\n")
    np.testing.assert_allclose(load_palette(str(g)), [[1, 0, 0], [0, 128 / 255, 1]])


@pytest.mark.parametrize("name,text", [
    ("bad.hex", "ff00zz\n"), ("short.hex", "fff\n"), ("empty.hex", "\n\n"),
    ("bad.gpl", "not a palette\n1 2 3\n"), ("range.gpl", "GIMP Palette\n1 2 300\n"),
    ("few.gpl", "GIMP Palette\n1 2\n"), ("big.hex", "000000\n" * 257),
])
def test_bad_files_raise_param_error_naming_the_file(tmp_path, name, text):
    f = tmp_path / name
    f.write_text(text)
    with pytest.raises(ParamError) as e:
        load_palette(f)
    msg = str(e.value)
    assert name in msg and "\n" not in msg


def test_unknown_names_and_formats(tmp_path):
    with pytest.raises(ParamError, match="unknown palette"):
        load_palette("no-such-palette")
    with pytest.raises(ParamError, match="missing.hex"):
        load_palette(tmp_path / "missing.hex")
    f = tmp_path / "p.txt"
    f.write_text("ff0000\n")
    with pytest.raises(ParamError, match="p.txt"):
        load_palette(f)
    b = tmp_path / "bin.hex"
    b.write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(ParamError, match="bin.hex"):
        load_palette(b)
    ok = tmp_path / "ok.hex"
    ok.write_text("000000\n" * 256)
    assert len(load_palette(ok)) == 256                 # 256 is the maximum, still allowed
