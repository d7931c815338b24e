"""Peak memory of loading a large mesh file (issues 14 and 23: under 4x the file).

    python -m pixelview.testing.loader_memory [--mb 100] [--formats ply,stl,obj] [--keep DIR]

Formats: ``ply``, ``stl``, ``obj`` (binary PLY / STL, plain OBJ) and the layouts
``ply-ascii``, ``ply-texcoord`` (ASCII, a face ``texcoord`` list), ``ply-nan``
(ASCII, some z ``nan``), ``ply-blank`` / ``ply-blankfaces`` (ASCII, an empty line among the
vertices / the faces: the load fails, as trimesh's path fails, and its memory until then is
measured), ``ply-uv`` (binary, u v per
vertex), ``ply-strips`` (one ``tristrips`` row), ``stl-ascii``, ``stl-solids`` (the ASCII
sheet, then an empty solid), ``obj-mtl`` (four ``usemtl`` runs), ``obj-colors``
(``v x y z r g b``), ``obj-neg`` (relative indices), ``obj-ws`` (tabs, indentation, a comment
after each statement, CRLF), ``obj-msvc`` (every 1000th y ``-1.#IND``), ``obj-bom`` (a UTF-8
byte order mark). Writes a subdivided sine sheet (the surface of
``tests/loader_util.wavy_grid``: a real surface with a normal per vertex to compute, no zeros)
of about ``--mb`` MiB in each format into a
temporary folder, then loads each file in a fresh process and reports the extra peak resident
memory: the process's VmHWM after ``load_scene`` minus its VmHWM after the imports (the file's
bytes, the parsed arrays, every temporary and the returned Scene all count). Prints a Markdown
table; ``--json`` prints the rows as JSON (the CI test reads them).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

CHILD = """
import sys, time
import numpy, scipy.sparse.csgraph, PIL.Image, trimesh  # imports are not the loader's memory
from pixelview.scene.readers.load import load_scene
import pixelview.scene.mesh, pixelview.scene.readers.obj, pixelview.scene.readers.trimesh_formats

def hwm():
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) * 1024

from pixelview.errors import LoadError

base = hwm()
t = time.perf_counter()
try:
    s = load_scene(sys.argv[1])
    counts, error = (s.triangle_count, s.vertex_count), ""
except LoadError as e:      # a file whose load fails (ply-blank): its memory until it fails
    counts, error = (0, 0), str(e)
dt = time.perf_counter() - t
print(*counts, dt, base, hwm())
print(error)
"""

#: bytes per grid quad (two triangles, about one vertex) of each format as written here
_PER_QUAD = {"ply": 2 * 13 + 12, "stl": 2 * 50, "obj": 2 * 24 + 28, "ply-ascii": 70,
             "ply-uv": 2 * 13 + 20, "ply-strips": 2 * 4 + 12, "stl-ascii": 2 * 215,
             "stl-solids": 2 * 215, "ply-texcoord": 2 * 60 + 30,
             "ply-nan": 70, "ply-blank": 70, "ply-blankfaces": 70,
             "obj-mtl": 2 * 24 + 28, "obj-colors": 2 * 24 + 50, "obj-neg": 2 * 27 + 28,
             "obj-ws": 2 * 27 + 37, "obj-msvc": 2 * 24 + 28, "obj-bom": 2 * 24 + 28}


def surface(nx: int, ny: int):
    """(nx - 1) x (ny - 1) quads of the sine sheet, two triangles each: float32 vertices,
    int32 faces."""
    x, y = np.meshgrid(np.linspace(0, 10, nx), np.linspace(0, 8, ny))
    z = 0.3 * np.sin(x) * np.cos(y)
    v = np.c_[x.ravel(), y.ravel(), z.ravel()].astype(np.float32)
    i = np.arange(nx * ny, dtype=np.int32).reshape(ny, nx)
    a, b, c, d = i[:-1, :-1], i[:-1, 1:], i[1:, :-1], i[1:, 1:]
    f = np.c_[np.c_[a.ravel(), b.ravel(), d.ravel()],
              np.c_[a.ravel(), d.ravel(), c.ravel()]].reshape(-1, 3)
    return v, f


def grid_for(mb: float, fmt: str) -> tuple[int, int]:
    quads = mb * 2**20 / _PER_QUAD[fmt]
    nx = int(np.sqrt(quads * 5 / 4)) + 1
    return nx, int(quads / (nx - 1)) + 1


def write_ply(path: Path, v, f) -> None:
    head = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(v)}\n"
            "property float x\nproperty float y\nproperty float z\n"
            f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n")
    rec = np.empty(len(f), dtype=[("n", "u1"), ("i", "<i4", 3)])
    rec["n"] = 3
    rec["i"] = f
    with open(path, "wb") as out:
        out.write(head.encode())
        out.write(v.astype("<f4").tobytes())
        out.write(rec.tobytes())


def write_stl(path: Path, v, f) -> None:
    rec = np.zeros(len(f), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rec["v"] = v[f]
    with open(path, "wb") as out:
        out.write(b"pixelview loader_memory".ljust(80, b" "))
        out.write(np.uint32(len(f)).tobytes())
        out.write(rec.tobytes())


def write_obj(path: Path, v, f) -> None:
    with open(path, "w") as out:
        out.write("# pixelview loader_memory: a sine sheet\no sheet\n")
        for s in range(0, len(v), 1 << 16):
            out.write("".join("v %.6f %.6f %.6f\n" % tuple(p) for p in v[s:s + (1 << 16)]))
        for s in range(0, len(f), 1 << 16):
            out.write("".join("f %d %d %d\n" % tuple(t) for t in f[s:s + (1 << 16)] + 1))


def _lines(out, fmt: str, rows) -> None:
    for s in range(0, len(rows), 1 << 16):
        out.write("".join(fmt % tuple(r) for r in rows[s:s + (1 << 16)]))


def write_ply_ascii(path: Path, v, f) -> None:
    with open(path, "w") as out:
        out.write(f"ply\nformat ascii 1.0\ncomment pixelview loader_memory\n"
                  f"element vertex {len(v)}\nproperty float x\nproperty float y\n"
                  f"property float z\nelement face {len(f)}\n"
                  "property list uchar int vertex_indices\nend_header\n")
        _lines(out, "%.6f %.6f %.6f\n", v)
        _lines(out, "3 %d %d %d\n", f)


def write_ply_nan(path: Path, v, f) -> None:
    """The ASCII PLY sheet with every 1000th vertex's z written ``nan``."""
    v = v.copy()
    v[::1000, 2] = np.nan
    write_ply_ascii(path, v, f)


def write_ply_blank(path: Path, v, f, at: float = 0.2) -> None:
    """The ASCII PLY sheet with an empty line inside the vertex element (``at``: the fraction
    of the file's bytes after which it goes; the vertices are about the first 40%)."""
    write_ply_ascii(path, v, f)
    data = path.read_bytes()
    cut = data.index(b"\n", int(len(data) * at)) + 1
    path.write_bytes(data[:cut] + b"\n" + data[cut:])


def write_ply_blankfaces(path: Path, v, f) -> None:
    """The ASCII PLY sheet with an empty line among the faces."""
    write_ply_blank(path, v, f, at=0.9)


def write_ply_texcoord(path: Path, v, f) -> None:
    """ASCII PLY whose faces hold a ``texcoord`` list (each corner's x, y scaled to 0..1)."""
    tc = (v[f][:, :, :2] / 10).reshape(-1, 6)
    with open(path, "w") as out:
        out.write(f"ply\nformat ascii 1.0\nelement vertex {len(v)}\nproperty float x\n"
                  f"property float y\nproperty float z\nelement face {len(f)}\n"
                  "property list uchar int vertex_indices\n"
                  "property list uchar float texcoord\nend_header\n")
        _lines(out, "%.6f %.6f %.6f\n", v)
        _lines(out, "3 %d %d %d 6 %.5f %.5f %.5f %.5f %.5f %.5f\n", np.c_[f, tc])


def write_ply_uv(path: Path, v, f) -> None:
    """x y z u v per vertex (the sheet's own x, y scaled to 0..1)."""
    head = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(v)}\n"
            "property float x\nproperty float y\nproperty float z\nproperty float u\n"
            f"property float v\nelement face {len(f)}\n"
            "property list uchar int vertex_indices\nend_header\n")
    rec = np.empty(len(f), dtype=[("n", "u1"), ("i", "<i4", 3)])
    rec["n"], rec["i"] = 3, f
    with open(path, "wb") as out:
        out.write(head.encode())
        out.write(np.c_[v, v[:, :2] / 10].astype("<f4").tobytes())
        out.write(rec.tobytes())


def write_ply_strips(path: Path, v, f) -> None:
    """The sheet's rows as triangle strips (``-1`` between rows) in one ``tristrips`` row, as
    ``igea.ply`` stores its faces (``f`` only gives the grid's size)."""
    nx = int(np.flatnonzero(v[:, 1] != v[0, 1])[0])
    ny = len(v) // nx
    r = np.arange(ny - 1)[:, None, None] * nx + np.arange(nx)[None, :, None]
    rows = np.concatenate([r, r + nx], axis=2).reshape(ny - 1, 2 * nx)
    strip = np.c_[rows, np.full(ny - 1, -1)].ravel()[:-1].astype("<i4")
    head = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(v)}\n"
            "property float x\nproperty float y\nproperty float z\nelement tristrips 1\n"
            "property list int int vertex_indices\nend_header\n")
    with open(path, "wb") as out:
        out.write(head.encode())
        out.write(v.astype("<f4").tobytes())
        out.write(np.int32(len(strip)).tobytes())
        out.write(strip.tobytes())


def write_stl_ascii(path: Path, v, f) -> None:
    facet = ("  facet normal 0 0 1\n    outer loop\n" + "      vertex %.6e %.6e %.6e\n" * 3
             + "    endloop\n  endfacet\n")
    with open(path, "w") as out:
        out.write("solid sheet\n")
        _lines(out, facet, v[f].reshape(-1, 9))
        out.write("endsolid sheet\n")


def write_stl_solids(path: Path, v, f) -> None:
    """The ASCII STL sheet, then an empty second solid (several ``solid`` blocks, one mesh)."""
    write_stl_ascii(path, v, f)
    with open(path, "a") as out:
        out.write("solid empty\nendsolid empty\n")


def write_obj_mtl(path: Path, v, f) -> None:
    """``mtllib`` (written beside it) and four ``usemtl`` runs of two materials."""
    path.with_suffix(".mtl").write_text("newmtl warm\nKd 0.8 0.4 0.2\nnewmtl cool\n"
                                        "Kd 0.2 0.4 0.8\n")
    with open(path, "w") as out:
        out.write(f"mtllib {path.with_suffix('.mtl').name}\no sheet\n")
        _lines(out, "v %.6f %.6f %.6f\n", v)
        for i, run in enumerate(np.array_split(f + 1, 4)):
            out.write(f"usemtl {('warm', 'cool')[i % 2]}\n")
            _lines(out, "f %d %d %d\n", run)


def write_obj_colors(path: Path, v, f) -> None:
    """``v x y z r g b``: colours as floats 0..1 (from the height)."""
    c = np.clip(np.c_[v[:, 2:3] + 0.5, 0.5 - v[:, 2:3], np.full((len(v), 1), 0.25)], 0, 1)
    with open(path, "w") as out:
        _lines(out, "v %.6f %.6f %.6f %.4f %.4f %.4f\n", np.c_[v, c])
        _lines(out, "f %d %d %d\n", f + 1)


def write_obj_neg(path: Path, v, f) -> None:
    """Faces by relative indices (``-1`` the last vertex), after all the vertices."""
    with open(path, "w") as out:
        _lines(out, "v %.6f %.6f %.6f\n", v)
        _lines(out, "f %d %d %d\n", f.astype(np.int64) - len(v))


def write_obj_msvc(path: Path, v, f) -> None:
    """The plain OBJ with every 1000th vertex's y written as MSVC prints NaN (``-1.#IND``)."""
    write_obj(path, v, f)
    lines = path.read_bytes().split(b"\n")
    for i in range(2, len(v) + 2, 1000):
        a = lines[i].split(b" ")
        lines[i] = b" ".join(a[:2] + [b"-1.#IND"] + a[3:])
    path.write_bytes(b"\n".join(lines))


def write_obj_bom(path: Path, v, f) -> None:
    """The plain OBJ after a UTF-8 byte order mark."""
    write_obj(path, v, f)
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes())


def write_obj_ws(path: Path, v, f) -> None:
    """Tabs between the numbers, indented lines, a comment after each statement, CRLF."""
    with open(path, "w", newline="") as out:
        out.write("# pixelview loader_memory: a sine sheet\r\n\to sheet # the name\r\n")
        _lines(out, "  v\t%.6f\t%.6f  %.6f # p\r\n", v)
        _lines(out, "\tf %d\t%d %d\t#\r\n", f + 1)


WRITERS = {"ply": write_ply, "stl": write_stl, "obj": write_obj, "ply-ascii": write_ply_ascii,
           "ply-uv": write_ply_uv, "ply-strips": write_ply_strips, "stl-ascii": write_stl_ascii,
           "stl-solids": write_stl_solids, "ply-texcoord": write_ply_texcoord,
           "ply-nan": write_ply_nan, "ply-blank": write_ply_blank,
           "ply-blankfaces": write_ply_blankfaces,
           "obj-mtl": write_obj_mtl, "obj-colors": write_obj_colors, "obj-neg": write_obj_neg,
           "obj-ws": write_obj_ws, "obj-msvc": write_obj_msvc, "obj-bom": write_obj_bom}


def write(folder: Path, mb: float, fmt: str) -> Path:
    """The sheet of about ``mb`` MiB as ``fmt`` (a format, or format-variant such as
    ``ply-ascii``) in ``folder`` (kept if already written)."""
    ext, _, variant = fmt.partition("-")
    path = Path(folder) / (f"sheet_{mb:g}mb_{variant}.{ext}" if variant
                           else f"sheet_{mb:g}mb.{ext}")
    if not path.exists():
        v, f = surface(*grid_for(mb, fmt))
        WRITERS[fmt](path, v, f)
    return path


def measure(path: Path) -> dict:
    """Loads ``path`` in a fresh process: triangles, vertices, seconds, extra peak bytes."""
    r = subprocess.run([sys.executable, "-c", CHILD, str(path)], capture_output=True,
                       text=True, timeout=1800)
    if r.returncode:
        raise RuntimeError(f"loading {path.name} failed: {r.stderr.strip()[-400:]}")
    head, _, error = r.stdout.partition("\n")
    tris, verts, dt, base, peak = head.split()
    size = path.stat().st_size
    extra = int(peak) - int(base)
    variant = path.stem.partition("mb_")[2]
    fmt = path.suffix[1:] + (f"-{variant}" if variant else "")
    return {"file": path.name, "format": fmt, "bytes": size,
            "triangles": int(tris), "vertices": int(verts), "seconds": float(dt),
            "base_bytes": int(base), "extra_bytes": extra, "ratio": extra / size,
            "error": error.strip() or None}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m pixelview.testing.loader_memory")
    ap.add_argument("--mb", type=float, default=100.0, help="size of each file, in MiB")
    ap.add_argument("--formats", default="ply,stl,obj")
    ap.add_argument("--keep", help="write the files here and keep them (files already there "
                                   "are reused)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(args.keep or tmp)
        folder.mkdir(parents=True, exist_ok=True)
        for fmt in args.formats.split(","):
            path = write(folder, args.mb, fmt)
            rows.append(measure(path))
            if not args.keep:
                path.unlink()
    if args.json:
        print(json.dumps(rows))
        return
    print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, python "
          f"{sys.version.split()[0]}, numpy {np.__version__}")
    print("| file | size | triangles | load time | extra peak | x file size |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        fmt = r["format"].upper() + (f" ({r['error'].split(': ', 1)[-1]})" if r["error"]
                                      else "")
        print(f"| {fmt} | {r['bytes'] / 2**20:.1f} MiB | {r['triangles']:,} | "
              f"{r['seconds']:.1f} s | {r['extra_bytes'] / 2**20:,.0f} MiB | "
              f"{r['ratio']:.2f} |")


if __name__ == "__main__":
    main()
