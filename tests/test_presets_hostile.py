"""Presets from someone else (issue 14, hostile presets): a preset JSON or a PNG's text chunk with
wrong types, huge or NaN numbers, unknown keys, deep nesting or megabytes of text gets a clear
one-line error or a warning per ignored key; nothing in it is executed, and no file is read
but the preset itself (and a palette file in the preset's own folder)."""

from __future__ import annotations

import json
import math
import sys

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from PIL import Image, PngImagePlugin

from pixelview.errors import LoadError
from pixelview.params import STAGES, ChainParams
from pixelview.presets import MAX_PRESET_BYTES, PNG_KEY, load_preset, save_preset

_WATCH: dict = {"on": False, "events": []}


def _hook(event, args):
    if _WATCH["on"] and event in ("open", "exec", "compile", "subprocess.Popen", "os.system",
                                  "socket.connect", "import"):
        _WATCH["events"].append((event, str(args[0])[:200] if args else ""))


sys.addaudithook(_hook)


def load_watched(path, allowed=()):
    """load_preset(path) with every open / exec / import it does recorded; returns (params or
    the LoadError, warnings) and checks it read nothing but ``path`` (and ``allowed``)."""
    warnings: list[str] = []
    _WATCH["events"].clear()
    _WATCH["on"] = True
    try:
        out = load_preset(path, warn=warnings.append)
    except LoadError as e:
        out = e
    finally:
        _WATCH["on"] = False
    for event, arg in _WATCH["events"]:
        assert event == "open" and arg in {str(path), *map(str, allowed)}, (event, arg)
    for w in warnings:
        assert "\n" not in w
    if isinstance(out, LoadError):
        assert "\n" not in str(out) and path.name in str(out)
    return out, warnings


def _warm_up(tmp_path):
    """Lazy imports happen once, before anything is watched."""
    p = save_preset(tmp_path / "warm.json", ChainParams().set("dither", palette="pico8"))
    load_preset(p)


# -- fuzz: structure-aware trees with hostile leaves -----------------------------------------

JSON_LEAF = st.one_of(
    st.none(), st.booleans(), st.integers(min_value=-10**30, max_value=10**30),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=30),
    st.sampled_from([1e308, -1e308, 2**63, 10**400, "../../etc/passwd.hex", "/etc/x.gpl",
                     "__import__('os').system('true')", "pico8", "auto", ""]))
JSON = st.recursive(JSON_LEAF, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=8), inner, max_size=4)),
    max_leaves=12)


@st.composite
def hostile_tree(draw):
    tree = ChainParams().to_dict()
    for _ in range(draw(st.integers(1, 6))):
        kind = draw(st.sampled_from(["value", "value", "unknown_key", "unknown_group",
                                     "group_type"]))
        group = draw(st.sampled_from(sorted(STAGES)))
        if kind in ("value", "unknown_key") and not isinstance(tree.get(group), dict):
            kind = "group_type"
        if kind == "value" and not tree[group]:         # a group without fields
            kind = "unknown_key"
        if kind == "value":
            key = draw(st.sampled_from(sorted(tree[group])))
            tree[group][key] = draw(JSON)
        elif kind == "unknown_key":
            tree[group][draw(st.text(min_size=1, max_size=12))] = draw(JSON)
        elif kind == "unknown_group":
            tree[draw(st.text(min_size=1, max_size=12))] = draw(JSON)
        else:
            tree[group] = draw(JSON)
    return tree


@settings(max_examples=300, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture,
                                 HealthCheck.too_slow])
@given(tree=hostile_tree(), as_png=st.booleans())
def test_preset_fuzz_only_params_or_one_line_errors(tmp_path, tree, as_png):
    _warm_up(tmp_path)
    text = json.dumps(tree, allow_nan=True)
    if as_png:
        path = tmp_path / "p.png"
        info = PngImagePlugin.PngInfo()
        info.add_text(PNG_KEY, text)
        Image.new("RGB", (2, 2)).save(path, pnginfo=info)
    else:
        path = tmp_path / "p.json"
        path.write_text(text)
    out, warnings = load_watched(path)
    if isinstance(out, ChainParams):
        for group in STAGES:                    # every number that came through is finite
            for v in getattr(out, group).to_dict().values():
                vals = v if isinstance(v, list) else [v]
                assert all(not isinstance(x, float) or math.isfinite(x) for x in vals)
        unknown = [k for k in tree if k not in STAGES and k != "objects"]
        assert len(warnings) >= len(unknown)


# -- each kind by name ------------------------------------------------------------------------

def test_unknown_keys_are_warned_about_one_each(tmp_path):
    _warm_up(tmp_path)
    p = tmp_path / "future.json"
    p.write_text(json.dumps({"lighting": {"N": 0.5, "glow": 3}, "shadows": {"on": True},
                             "dither": {"levels": 4, "pattern": "x"}}))
    out, warnings = load_watched(p)
    assert isinstance(out, ChainParams)
    assert out.lighting.N == 0.5 and out.dither.levels == 4
    assert warnings == ["unknown parameter lighting.'glow' ignored",
                        "unknown parameter group 'shadows' ignored",
                        "unknown parameter dither.'pattern' ignored"]


@pytest.mark.parametrize("tree, words", [
    ({"lighting": {"beta": "sharp"}}, "lighting.beta must be a number, not 'sharp'"),
    ({"lighting": {"beta": True}}, "lighting.beta must be a number, not True"),
    ({"dither": {"levels": 2.5}}, "dither.levels must be a whole number"),
    ({"lighting": {"N": float("nan")}}, "must be finite"),
    ({"lighting": {"I": 1e308}}, "lighting.I must be <="),
    ({"dither": {"levels": 10**400}}, "dither.levels must be <="),
    ({"lighting": [1, 2]}, "lighting must be a mapping"),
    ({"dither": {"palette": "x" * 5000}}, "dither.palette must be a text"),
    ([1, 2, 3], "a preset is a JSON object, not list"),
])
def test_wrong_values_are_one_line_errors_naming_the_key(tmp_path, tree, words):
    _warm_up(tmp_path)
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(tree, allow_nan=True))
    out, _ = load_watched(p)
    assert isinstance(out, LoadError) and words in str(out), out


def test_deep_nesting_and_megabytes_are_refused(tmp_path):
    _warm_up(tmp_path)
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100000 + "]" * 100000)
    out, _ = load_watched(deep)
    assert isinstance(out, LoadError) and "nested" in str(out)
    nested = tmp_path / "nested.json"
    nested.write_text(json.dumps({"lighting": {"N": [[[[[[[1]]]]]]]}}))
    out, _ = load_watched(nested)
    assert isinstance(out, LoadError) and "nested deeper" in str(out)
    big = tmp_path / "big.json"
    big.write_text(json.dumps({"lighting": {"N": 0.5}, "pad": "x" * (MAX_PRESET_BYTES + 10)}))
    out, _ = load_watched(big)
    assert isinstance(out, LoadError) and "over the 1,048,576 limit" in str(out)
    png = tmp_path / "big.png"
    info = PngImagePlugin.PngInfo()
    info.add_text(PNG_KEY, json.dumps({"pad": "x" * (4 << 20)}))
    Image.new("RGB", (2, 2)).save(png, pnginfo=info)
    out, _ = load_watched(png)
    assert isinstance(out, LoadError)


def test_palette_files_only_beside_the_preset(tmp_path):
    _warm_up(tmp_path)
    secret = tmp_path / "secret.hex"
    secret.write_text("ff0000\n00ff00\n")
    folder = tmp_path / "presets"
    folder.mkdir()
    (folder / "mine.hex").write_text("000000\nffffff\n")
    for spec in (str(secret), "../secret.hex", "sub/../../secret.hex"):
        p = folder / "p.json"
        p.write_text(json.dumps({"dither": {"palette": spec}}))
        out, _ = load_watched(p)
        assert isinstance(out, LoadError) and "in its own folder" in str(out), (spec, out)
    link = folder / "link.hex"
    link.symlink_to(secret)
    p.write_text(json.dumps({"dither": {"palette": "link.hex"}}))
    out, _ = load_watched(p)
    assert isinstance(out, LoadError)
    p.write_text(json.dumps({"dither": {"palette": "mine.hex"},
                             "objects": {"wheel": {"palette": "../secret.hex"}}}))
    out, _ = load_watched(p)
    assert isinstance(out, LoadError) and "objects.wheel.palette" in str(out)
    p.write_text(json.dumps({"dither": {"palette": "mine.hex"}}))
    out, _ = load_watched(p)
    assert isinstance(out, ChainParams) and out.dither.palette == str(folder / "mine.hex")
