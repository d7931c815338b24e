"""Issue 14, the 100 MB model in bounded memory: the memory-lean loader gives the same arrays
as the loader it replaced, and its peak memory stays under 4x the file size.

Equality: ``finalize`` against the frozen copy of the old one (``tests/legacy_mesh.py``) on
meshes built to reach every branch (soups, creases, UV seams, bowties, NaN / far / degenerate /
out-of-range faces, repaired normals, closed shells both ways), once with the production block
sizes and once with blocks of 64 faces (so every block loop runs many times); and whole loads
of the shared models and of ``tests/loader_cases.py`` against the old loader run live in the same
process (``tests/loader_digest.py``: arrays bit for bit; what does not depend on the CPU also
against the frozen ``tests/data/loader_digests.json``)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import legacy_mesh
from loader_cases import write_cases, write_mutations
from loader_digest import FROZEN, MODELS, differences, digest, legacy_readers, load
from loader_util import wavy_grid
from pixelview.scene import closed, mesh, normals
from pixelview.scene.model import Material


class Ctx:
    def __init__(self):
        self.warnings = []

    def warn(self, msg):
        self.warnings.append(msg)


def _soup(v, f):
    return v[f].reshape(-1, 3), np.arange(3 * len(f)).reshape(-1, 3)


def _sphere(flip=False):
    import trimesh

    s = trimesh.creation.icosphere(subdivisions=2)
    f = np.asarray(s.faces)
    return np.asarray(s.vertices), f[:, ::-1] if flip else f


def _box():
    import trimesh

    b = trimesh.creation.box()
    return np.asarray(b.vertices), np.asarray(b.faces)


def _cases():
    rng = np.random.default_rng(7)
    v, f = wavy_grid(41, 31)
    out = {}
    out["grid32"] = dict(positions=v, faces=f)
    bad = v.astype(np.float64)
    bad[[3, 40]] = np.nan
    bad[77, 1] = -np.inf
    bad[90] = 5e13
    fb = f.copy()
    fb[5] = [1, 1, 2]
    fb[6] = [0, 0, 0]
    fb[9] = [2, 3, len(v)]
    fb[12] = [-4, 1, 2]
    fb[14] = [fb[14, 0], fb[14, 0] + 1, fb[14, 0] + 2]      # collinear along a row
    out["grid_bad"] = dict(positions=bad, faces=fb)
    out["grid_unused"] = dict(positions=v, faces=f[::3])
    out["grid_soup"] = dict(zip(("positions", "faces"), _soup(v.astype(np.float64), f)))
    bv, bf = _box()
    out["box"] = dict(positions=bv, faces=bf)
    sp, sf = _soup(bv, bf)
    sp[0] = -0.0 * sp[0] if (sp[0] == 0).any() else sp[0]
    sp = sp.copy()
    sp[sp == 0] = rng.choice([0.0, -0.0], size=int((sp == 0).sum()))
    out["box_soup_signed_zero"] = dict(positions=sp, faces=sf)
    s, t = _sphere()
    out["sphere"] = dict(positions=s, faces=t)
    out["sphere_inward"] = dict(positions=s, faces=_sphere(flip=True)[1])
    out["sphere_soup32"] = dict(zip(("positions", "faces"), _soup(s.astype(np.float32), t)))
    # UV seam: the grid's middle column duplicated with other UVs (a group of two sources)
    nx = 41
    seam = np.arange(20, len(v), nx)
    vv = np.concatenate([v, v[seam]])
    uv = np.concatenate([v[:, :2] / 10, v[seam, :2] / 10 + 0.5])
    fs = f.copy()
    right = (v[fs][:, :, 0] > v[seam[0], 0] + 1e-6).any(axis=1)
    lookup = np.full(len(v), -1)
    lookup[seam] = len(v) + np.arange(len(seam))
    sub = fs[right]
    sub = np.where(lookup[sub] >= 0, lookup[sub], sub)
    fs[right] = sub
    out["grid_uv_seam"] = dict(positions=vv, faces=fs, uvs=uv)
    out["box_colors"] = dict(positions=bv, faces=bf, colors=rng.random((len(bv), 4)))
    out["soup_colors"] = dict(zip(("positions", "faces"), _soup(bv, bf)),
                              colors=rng.random((36, 4)))
    # bowtie: two fans that meet at one vertex only
    fan = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 5, 6], [0, 6, 7], [0, 7, 8]])
    pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.1], [-1, 1, 0], [-1, -1, 0],
                    [0, -1, 0.1], [1, -1, 0], [1, -2, 0]], np.float64)
    out["bowtie"] = dict(positions=pts, faces=fan)
    # an edge of three faces, and a cancelling pair of faces (a zero-sum normal group)
    out["fin"] = dict(positions=np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0],
                                          [0, 0, 1.0]]),
                      faces=np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]]))
    out["cancel"] = dict(positions=np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]]),
                         faces=np.array([[0, 1, 2], [0, 2, 1]]))
    nrm = np.tile([0.0, 0.0, 1.0], (len(v), 1))
    nrm[[2, 9]] = 0.0
    nrm[11] = np.nan
    out["grid_normals"] = dict(positions=v, faces=f, normals=nrm)
    out["grid_zero_normals"] = dict(positions=v, faces=f, normals=np.zeros((len(v), 3)))
    # random triangles on a coarse lattice: many shared positions, creases, non-manifold edges
    q = rng.integers(0, 4, (600, 3)).astype(np.float64)
    out["lattice_soup"] = dict(positions=q, faces=rng.integers(0, 600, (900, 3)))
    out["strided32"] = dict(positions=np.repeat(v, 2, axis=0)[::2],
                            faces=np.repeat(f.astype(np.uint32), 2, axis=0)[::2])
    out["skin"] = dict(positions=v, faces=f[::2],
                       skin_joints=rng.integers(0, 4, (len(v), 4)),
                       skin_weights=rng.random((len(v), 4)),
                       morph_positions=rng.random((len(v), 2, 3)))
    return out


CASES = _cases()


def _part(module, name, kw):
    return module.MeshPart(name=name, transform=np.eye(4), cull_if_closed=True,
                           material=Material(name="m"), **kw)


def _same(a, b):
    assert (a is None) == (b is None)
    if a is None:
        return
    for k in ("positions", "normals", "indices", "uvs", "colors"):
        x, y = getattr(a, k), getattr(b, k)
        assert (x is None) == (y is None), k
        if x is not None:
            assert x.dtype == y.dtype and x.shape == y.shape, k
            assert x.tobytes() == y.tobytes(), k
    assert np.array_equal(a.transform, b.transform)
    assert a.material.double_sided == b.material.double_sided
    for k in ("skin", "morph"):
        x, y = getattr(a, k), getattr(b, k)
        assert (x is None) == (y is None)
        if x is not None:
            for fld in ("joints", "weights", "positions"):
                if hasattr(x, fld):
                    assert np.array_equal(getattr(x, fld), getattr(y, fld))


@pytest.mark.parametrize("chunk", [None, 64])
@pytest.mark.parametrize("name", sorted(CASES))
def test_finalize_matches_the_old_one(monkeypatch, name, chunk):
    if chunk:
        monkeypatch.setattr(normals, "CHUNK", chunk)
        monkeypatch.setattr(closed, "_WHOLE_VOLUME", 100)
    kw = CASES[name]
    old_ctx, new_ctx = Ctx(), Ctx()
    old = legacy_mesh.finalize(_part(legacy_mesh, name, dict(kw)), old_ctx)
    new = mesh.finalize(_part(mesh, name, dict(kw)), new_ctx)
    assert new_ctx.warnings == old_ctx.warnings
    _same(new, old)


def test_loads_match_the_old_loader(tmp_path):
    """Every shared model, every generated case and 128 broken copies of them, loaded by the
    current loader and by the old one (``loader_digest.legacy_readers``) in this process: every
    array bit for bit the same, and both give what the old loader gave on the development
    machine for what does not depend on the CPU (the same errors word for word, the same
    warnings, names, materials, array dtypes and shapes: ``tests/data/loader_digests.json``)."""
    frozen = json.loads(FROZEN.read_text())
    write_cases(tmp_path / "cases")
    write_mutations(tmp_path / "mutated")
    differ, compared = {}, 0
    for key, want in frozen.items():
        generated = key.partition("/")[0] in ("cases", "mutated")
        path = tmp_path / key if generated else MODELS / key
        if not path.exists():
            assert not generated, key
            continue                      # corpus absent: only the generated files run
        compared += 1
        new = load(path)
        with legacy_readers():
            old = load(path)
        bad = differences(new, old)
        bad += [f"{who} != frozen" for who, got in (("new", new), ("old", old))
                if (got if isinstance(got, str) else digest(got)) != want.get("error", want)]
        if bad:
            differ[key] = bad
    assert differ == {}
    assert compared >= 192


#: formats of the memory test and the triangles their 16 MiB sheet must hold at least (an ASCII
#: STL spends about 230 bytes on a triangle, a binary PLY 13)
MEMORY_FORMATS = {"ply": 300_000, "stl": 300_000, "obj": 300_000, "ply-ascii": 300_000,
                  "ply-uv": 300_000, "stl-ascii": 50_000, "stl-solids": 50_000,
                  "ply-texcoord": 150_000, "ply-nan": 300_000, "obj-mtl": 300_000,
                  "obj-colors": 300_000, "obj-neg": 300_000, "obj-ws": 300_000,
                  "obj-msvc": 300_000, "obj-bom": 300_000}


@pytest.mark.parametrize("fmt", sorted(MEMORY_FORMATS))
def test_peak_memory_under_4x_the_file(tmp_path, fmt):
    """A 16 MiB file of a real surface (the subdivided sine sheet of
    ``pixelview.testing.loader_memory``) in each format / layout, loaded in a fresh process:
    the peak resident memory above the one after the imports stays under 4x the file size.

    Measured on the development VM: PLY 3.31x, STL 2.25x, OBJ 2.44x at 16 MiB; 2.86x, 2.22x,
    1.81x at 100 MiB (docs/robustness.md; the loader before issue 14: 19.5x, 13.4x, 10.6x);
    the readers of issue 23 item 6 in docs/robustness.md too.
    The margin to 4x is for what does not scale with the file and varies with the machine:
    the code pages the first load touches, malloc's arenas and the heap glibc keeps resident,
    a few MB of block temporaries. Those weigh more on a small file than on the issue's 100 MB
    one, so a pass here is a stricter test than the target; 16 MiB keeps each load near 10 s
    on a loaded 2-core VM."""
    from pixelview.testing.loader_memory import measure, write

    row = measure(write(tmp_path, 16, fmt))
    assert row["triangles"] > MEMORY_FORMATS[fmt]
    assert row["ratio"] < 4.0, row


@pytest.mark.parametrize("fmt, error", [("ply-blank", "ValueError"),
                                        ("ply-blankfaces", "IndexError")])
def test_peak_memory_of_a_load_that_fails(tmp_path, fmt, error):
    """A 16 MiB ASCII PLY with an empty line among the vertices / the faces: trimesh's path
    fails on it (after 19x the file: a float64 array per line), the lean reader raises the
    same error after one pass over the lines in blocks; under 4x the file until then."""
    from pixelview.testing.loader_memory import measure, write

    row = measure(write(tmp_path, 16, fmt))
    assert row["error"] and f"({error}: " in row["error"], row
    assert row["ratio"] < 4.0, row


def test_peak_memory_of_triangle_strips(tmp_path):
    """A 16 MiB PLY whose faces are one ``tristrips`` row (as ``igea.ply``): about 4 bytes
    per triangle, a third of a face list's 13, so the mesh the loader must return (12 bytes of
    indices a triangle, positions and normals) is already over twice the file. The bound is
    taken against the same mesh as a binary face-list PLY (what the cleanup's memory follows):
    under 4x that size, as for every other reader."""
    from pixelview.testing.loader_memory import grid_for, measure, write

    row = measure(write(tmp_path, 16, "ply-strips"))
    nx, ny = grid_for(16, "ply-strips")
    face_list = 12 * nx * ny + 13 * row["triangles"]
    assert row["triangles"] == 2 * (nx - 1) * (ny - 1)
    assert row["extra_bytes"] < 4.0 * face_list, row


def test_unmerge_faces_matches_trimesh():
    """obj_unmerge.unmerge_faces (its np.unique done as a stable sort) gives trimesh's
    unmerge_faces result, array for array, on random index sets: small values (packed into
    one uint64 per row by trimesh's hashable_rows) and large ones (rows hashed as bytes)."""
    from trimesh.visual.texture import unmerge_faces as trimesh_unmerge

    from pixelview.scene.readers.obj_unmerge import unmerge_faces

    rng = np.random.default_rng(3)
    for trial in range(40):
        m, k, nv = int(rng.integers(1, 3000)), int(rng.integers(3, 5)), int(rng.integers(3, 500))
        f = rng.integers(0, nv, (m, k))
        t = f.copy() if trial % 3 == 0 else rng.integers(0, int(rng.integers(1, 900)), (m, k))
        n = rng.integers(0, int(rng.integers(1, 50)), (m, k))
        for args in ((t,), (t, n), (n,)):
            want, got = trimesh_unmerge(f, *args), unmerge_faces(f, *args)
            assert len(got) == len(want)
            for a, b in zip(got, want):
                assert a.dtype == b.dtype and np.array_equal(a, b)
    big = rng.integers(0, 2**40, (50, 3))
    for a, b in zip(unmerge_faces(big, big, big), trimesh_unmerge(big, big, big)):
        assert np.array_equal(a, b)
