"""No file outside the model's folder is read, nothing is fetched over a network.

Proof by audit hook (PEP 578): every ``open`` and every socket operation in this process is
recorded while ``load_scene`` runs, whoever makes it (pixelview, trimesh, Pillow, DracoPy's
Python side); ``socket.socket`` is also replaced by a function that fails.
"""

from __future__ import annotations

import os
import socket
import sys
from pathlib import Path

import numpy as np
import pytest

from pixelview.errors import LoadError
from pixelview.scene.readers.load import load_scene

from loader_util import MODELS, GltfBuilder, cube, png_bytes

_EVENTS: list | None = None


def _hook(event, args):
    if _EVENTS is None:
        return
    if event == "open" and args and isinstance(args[0], (str, bytes, os.PathLike)):
        _EVENTS.append(("open", os.fsdecode(args[0])))
    elif event.startswith("socket.") or event in ("urllib.Request", "http.client.connect"):
        _EVENTS.append((event, repr(args)[:80]))


sys.addaudithook(_hook)


@pytest.fixture
def watch(monkeypatch):
    """Records file opens and network attempts; socket.socket raises."""
    global _EVENTS

    def no_socket(*a, **k):
        raise AssertionError("a socket was created during load_scene")

    monkeypatch.setattr(socket, "socket", no_socket)
    monkeypatch.setattr(socket, "create_connection", no_socket)
    _EVENTS = []
    yield _EVENTS
    _EVENTS = None


def _library_path(p: str) -> bool:
    """Files Python itself opens (modules, shared objects) while importing lazily."""
    real = os.path.realpath(p)
    roots = {os.path.realpath(r) for r in (sys.prefix, sys.base_prefix, sys.exec_prefix)}
    return any(real.startswith(r + os.sep) for r in roots) or real.endswith(
        (".py", ".pyc", ".so", ".pth"))


def opened_outside(events, folder: Path) -> list:
    folder = os.path.realpath(folder)
    out = []
    for kind, arg in events:
        if kind != "open" or _library_path(arg):
            continue
        real = os.path.realpath(arg)
        if not (real == folder or real.startswith(folder + os.sep)):
            out.append(arg)
    return out


def network(events) -> list:
    return [e for e in events if e[0] != "open"]


@pytest.fixture
def layout(tmp_path):
    """model/ (where the model goes) and outside/ holding sentinel files a model may name."""
    model = tmp_path / "model"
    outside = tmp_path / "outside"
    model.mkdir()
    outside.mkdir()
    v, f = cube()
    b = GltfBuilder()
    b.node(b.mesh(v, f))
    b.write_gltf(outside / "secret.gltf", bin_name="secret.bin")
    (outside / "secret.png").write_bytes(png_bytes(2, 2))
    (outside / "secret.mtl").write_text("newmtl m\nKd 1 0 0\n")
    os.symlink(outside / "secret.bin", model / "link.bin")
    os.symlink(outside, model / "linkdir")
    return model, outside


def hostile_uris(outside: Path, name: str) -> list:
    return [
        (f"../outside/{name}", "climbs out of the model's folder"),
        (f"sub/../../outside/{name}", "climbs out of the model's folder"),
        (f"%2E%2E/outside/{name}", "climbs out of the model's folder"),
        (f"..%5Coutside%5C{name}", "climbs out of the model's folder"),
        (f"..\\outside\\{name}", "climbs out of the model's folder"),
        (str(outside / name), "absolute path"),
        ("C:/Windows/" + name, "absolute path"),
        ("//server/share/" + name, "absolute path"),
        ((outside / name).as_uri(), "file: URI"),
        ("http://127.0.0.1:9/" + name, "http: URI"),
        ("https://example.com/" + name, "https: URI"),
        ("ftp://example.com/" + name, "ftp: URI"),
        ("link.bin" if name.endswith(".bin") else "linkdir/" + name, "symbolic link"),
        (f"linkdir/{name}", "symbolic link"),
    ]


def _buffer_cases():
    return [(i, frag) for i, (_, frag) in enumerate(hostile_uris(Path("/x"), "secret.bin"))]


@pytest.mark.parametrize("case,fragment", _buffer_cases())
def test_hostile_buffer_uri_refused(layout, watch, case, fragment):
    model, outside = layout
    uri, _ = hostile_uris(outside, "secret.bin")[case]
    v, f = cube()
    b = GltfBuilder()
    b.node(b.mesh(v, f))
    p = b.write_gltf(model / "m.gltf")
    import json

    tree = json.loads(p.read_text())
    tree["buffers"][0]["uri"] = uri
    p.write_text(json.dumps(tree))
    with pytest.raises(LoadError) as ei:
        load_scene(p)
    msg = str(ei.value)
    assert msg.startswith("m.gltf: buffer 0 '") and "refused" in msg and fragment in msg, msg
    assert opened_outside(watch, model) == []
    assert network(watch) == []


@pytest.mark.parametrize("case,fragment", _buffer_cases())
def test_hostile_image_uri_refused(layout, watch, case, fragment):
    model, outside = layout
    uri, _ = hostile_uris(outside, "secret.png")[case]
    if fragment == "symbolic link" and uri == "link.bin":
        uri = "linkdir/secret.png"
    v, f = cube()
    b = GltfBuilder()
    tex = b.image_texture(uri=uri)
    mat = b.material(name="m", pbrMetallicRoughness={"baseColorTexture": {"index": tex}})
    b.node(b.mesh(v, f, uvs=v[:, :2], material=mat))
    s = load_scene(b.write_glb(model / "m.glb"))
    assert s.items[0].material.texture is None
    assert any("refused" in w and fragment in w for w in s.warnings), s.warnings
    assert opened_outside(watch, model) == []
    assert network(watch) == []


def test_hostile_obj_references_refused(layout, watch):
    model, outside = layout
    (model / "ok.mtl").write_text(
        "newmtl a\nKd 1 1 1\nmap_Kd ../outside/secret.png\n"
        f"newmtl b\nKd 1 1 1\nmap_Kd {outside / 'secret.png'}\n"
        "newmtl c\nKd 1 1 1\nmap_Kd http://127.0.0.1:9/secret.png\n")
    (model / "m.obj").write_text(
        "mtllib ../outside/secret.mtl\nmtllib ok.mtl\n"
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
        "usemtl a\nf 1/1 2/2 3/3\nusemtl b\nf 1/1 3/3 2/2\nusemtl c\nf 2/2 1/1 3/3\n")
    s = load_scene(model / "m.obj")
    assert s.triangle_count == 3 and all(i.material.texture is None for i in s.items)
    text = " | ".join(s.warnings)
    assert "material library '../outside/secret.mtl' refused: climbs out" in text
    assert "material 'a': texture '../outside/secret.png' refused" in text
    assert "material 'b'" in text and "absolute path" in text
    assert "material 'c'" in text and "http: URI" in text
    assert opened_outside(watch, model) == []
    assert network(watch) == []


def test_subfolder_references_are_read(tmp_path, watch):
    (tmp_path / "bin").mkdir()
    (tmp_path / "img").mkdir()
    v, f = cube()
    b = GltfBuilder()
    tex = b.image_texture(uri="img/wood%20grain.png")
    (tmp_path / "img" / "wood grain.png").write_bytes(png_bytes(2, 3))
    mat = b.material(pbrMetallicRoughness={"baseColorTexture": {"index": tex}})
    b.node(b.mesh(v, f, uvs=v[:, :2], material=mat))
    p = b.write_gltf(tmp_path / "m.gltf", bin_name="bin/m.bin")
    s = load_scene(p)
    assert s.warnings == [] and s.items[0].material.texture.shape == (3, 2, 4)
    opened = {os.path.realpath(a) for k, a in watch if k == "open"}
    assert os.path.realpath(tmp_path / "bin" / "m.bin") in opened
    assert network(watch) == []


CORPUS = sorted(p for p in MODELS.rglob("*") if p.suffix.lower() in
                (".glb", ".gltf", ".obj", ".ply", ".stl")) if MODELS.is_dir() else []


@pytest.mark.parametrize("path", CORPUS, ids=[str(p.relative_to(MODELS)) for p in CORPUS])
def test_corpus_reads_only_its_folder(path, watch):
    try:
        load_scene(path)
    except LoadError:
        pass
    assert opened_outside(watch, path.parent) == []
    assert network(watch) == []
