"""Probe (issue 13; docs/performance.md, "A compute rasterizer for sub-block triangles"): would a
visibility-buffer rasterizer in GL 4.3 compute shaders draw igea's LOD levels at the block
resolution faster than llvmpipe's hardware path, whose single-threaded front end costs ~100 ns a
triangle? Self-contained: no product code changes; only the loader, the LOD builder and the
product's fitted camera (default CameraParams, 320 x 180) are used.

Compute path ("compute"), all cores (llvmpipe runs workgroups on its thread pool):
  0. one invocation per vertex: the MVP, the window position snapped to llvmpipe's 1/256-pixel
     grid, the window depth and 1/w.
  1. one invocation per triangle: back-face cull (front faces CCW), the pixel centres of its
     screen box, int32 edge functions with a tie rule (the one of four that matches
     llvmpipe on edges through pixel centres: left and bottom edges in GL's y-up window
     coordinates own their centres), exact for extents under 128 px; larger
     triangles are counted and left out: a hybrid would draw them on the hardware path),
     atomicMin of the window depth's float bits into an r32ui SSBO; a triangle that covered a
     centre writes its setup record and is appended to a list.
  2. one invocation per listed triangle: the same coverage; where its depth equals the stored
     one, atomicMin of the triangle id (the lowest id wins a tie, as GL_LESS keeps the first).
  R. resolve, a fragment pass over the grid: from the id, perspective-correct barycentrics at
     the pixel centre, the interpolated normal and the depth into an rgba32f target like the
     G-buffer's normal_depth; the depth, ids and list are reset for the next frame.
"packed": passes 0, 1 and R only, pass 1 doing one atomicMin of a 32-bit key, the depth quantised
to 32 - ID_BITS bits above the triangle id (ID_BITS = bits of the triangle count).
"hardware": a moderngl draw, depth test, back faces culled, same MVP and buffers, same target.

    PYTHONPATH=$PWD flock -x $LOCK python scripts/compute_raster_probe.py [FRAMES]
"""

from __future__ import annotations

import subprocess
import sys
import time

import moderngl
import numpy as np

from pixelview.bench import scenes
from pixelview.params import CameraParams
from pixelview.scene import lod as L
from pixelview.scene.camera import fit_camera
from pixelview.scene.readers.load import load_scene
from pixelview.testing.testdata import models_dir

W, H = 320, 180
MODEL = models_dir() / "igea.ply"
TARGETS = (16_800, 32_200, 59_000)
BATCH = 10

COMMON = """
#version 430
layout(std430, binding = 0) readonly buffer Pos { float pos[]; };
layout(std430, binding = 1) readonly buffer Idx { uint idx[]; };
layout(std430, binding = 2) buffer Depth { uint depth[]; };
layout(std430, binding = 3) buffer Ids { uint ids[]; };
layout(std430, binding = 4) buffer List { uint count; uint pad0; uint pad1; uint pad2; uint list[]; };
layout(std430, binding = 6) buffer Win { ivec4 win[]; };     // per vertex: x, y (1/256 px), z, 1/w bits
layout(std430, binding = 7) buffer Rec { ivec4 rec[]; };     // per triangle: 4 ivec4 (setup)
uniform mat4 mvp;
uniform uint ntri;
uniform uint nvert;
const int W = %(W)d, H = %(H)d;
const uint NONE = 0xffffffffu;

struct Tri {
    ivec2 v[3];        // window position, 1/256 px, y up
    float z[3];        // window depth 0..1
    float iw[3];       // 1 / clip w
    float area;        // twice the signed area, 1/256 px units squared
    ivec4 box;         // pixel range x0, y0, x1, y1 (inclusive)
};

// Setup from the per-vertex window positions; false when culled or covering no centre's box.
bool setup(uint t, out Tri T) {
    for (int i = 0; i < 3; ++i) {
        ivec4 w = win[idx[3u * t + uint(i)]];
        if (w.w == 0) return false;            // prototype: no clipping (w <= 0 never occurs here)
        T.v[i] = w.xy;
        T.z[i] = intBitsToFloat(w.z);
        T.iw[i] = intBitsToFloat(w.w);
    }
    ivec2 lo = min(min(T.v[0], T.v[1]), T.v[2]), hi = max(max(T.v[0], T.v[1]), T.v[2]);
    ivec2 p0 = (lo - 128 + 255) >> 8, p1 = (hi - 128) >> 8;   // centres (256 p + 128) inside
    T.box = ivec4(max(p0, ivec2(0)), min(p1, ivec2(W - 1, H - 1)));
    if (T.box.x > T.box.z || T.box.y > T.box.w) return false;
    ivec2 a = T.v[1] - T.v[0], b = T.v[2] - T.v[0];
    // Extent >= 128 px: the int32 edge functions could overflow. Such a triangle is left to the
    // hardware path (a hybrid's job; llvmpipe runs both sides of a branch, so a float64 branch here
    // costs every pixel test). Counted (front or back) in pad0, so the
    // probe says whether any was dropped.
    if (any(greaterThanEqual(hi - lo, ivec2(32768)))) { atomicAdd(pad0, 1u); return false; }
    int area = a.x * b.y - a.y * b.x;
    if (area <= 0) return false;               // back face or degenerate (front faces CCW)
    T.area = float(area);
    return true;
}

// The setup record of a triangle that covered a centre: what pass 2 and the resolve need, so
// they read 4 ivec4 instead of the indices and the vertices.
void store(uint t, in Tri T) {
    rec[4u * t] = ivec4(T.v[0], T.v[1]);
    rec[4u * t + 1u] = ivec4(T.v[2], floatBitsToInt(T.z[0]), floatBitsToInt(T.z[1]));
    rec[4u * t + 2u] = ivec4(floatBitsToInt(T.z[2]), floatBitsToInt(T.area),
                             floatBitsToInt(T.iw[0]), floatBitsToInt(T.iw[1]));
    rec[4u * t + 3u] = ivec4(floatBitsToInt(T.iw[2]), idx[3u * t], idx[3u * t + 1u], idx[3u * t + 2u]);
}

void load(uint t, out Tri T, out uvec3 vi) {
    ivec4 a = rec[4u * t], b = rec[4u * t + 1u], c = rec[4u * t + 2u], d = rec[4u * t + 3u];
    T.v[0] = a.xy; T.v[1] = a.zw; T.v[2] = b.xy;
    T.z[0] = intBitsToFloat(b.z); T.z[1] = intBitsToFloat(b.w); T.z[2] = intBitsToFloat(c.x);
    T.area = intBitsToFloat(c.y);
    T.iw[0] = intBitsToFloat(c.z); T.iw[1] = intBitsToFloat(c.w); T.iw[2] = intBitsToFloat(d.x);
    vi = uvec3(d.yzw);
    ivec2 lo = min(min(T.v[0], T.v[1]), T.v[2]), hi = max(max(T.v[0], T.v[1]), T.v[2]);
    T.box = ivec4(max((lo - 128 + 255) >> 8, ivec2(0)), min((hi - 128) >> 8, ivec2(W - 1, H - 1)));
}

bool owns(ivec2 d) {
#if RULE == 0
    return d.y < 0 || (d.y == 0 && d.x < 0);     // left edges and top edges (y up)
#elif RULE == 1
    return d.y > 0 || (d.y == 0 && d.x > 0);     // right and bottom
#elif RULE == 2
    return d.y < 0 || (d.y == 0 && d.x > 0);     // left and bottom
#else
    return d.y > 0 || (d.y == 0 && d.x < 0);     // right and top
#endif
}

// Edge a -> b at the centre c: > 0 inside a CCW triangle; on the edge (== 0) only if the tie rule
// owns it. Coordinates relative to a: exact in int32 (the extent is under 128 px). Returns -1
// outside.
float edge(ivec2 a, ivec2 b, ivec2 c) {
    ivec2 d = b - a, q = c - a;
    int e = d.x * q.y - d.y * q.x;
    return (e > 0 || (e == 0 && owns(d))) ? float(e) : -1.0;
}

bool cover(in Tri T, int x, int y, out vec3 l) {
    ivec2 c = ivec2(x * 256 + 128, y * 256 + 128);
    float e0 = edge(T.v[1], T.v[2], c);
    if (e0 < 0.0) return false;
    float e1 = edge(T.v[2], T.v[0], c);
    if (e1 < 0.0) return false;
    float e2 = edge(T.v[0], T.v[1], c);
    if (e2 < 0.0) return false;
    l = vec3(e0, e1, e2) / T.area;             // screen-space barycentrics
    return true;
}

float depth_at(in Tri T, vec3 l) { return l.x * T.z[0] + l.y * T.z[1] + l.z * T.z[2]; }
"""

PASS0 = """
layout(local_size_x = 64) in;
void main() {
    uint v = gl_GlobalInvocationID.x;
    if (v >= nvert) return;
    vec4 c = mvp * vec4(pos[3u * v], pos[3u * v + 1u], pos[3u * v + 2u], 1.0);
    if (c.w <= 0.0) { win[v] = ivec4(0); return; }
    float iw = 1.0 / c.w;
    vec3 n = c.xyz * iw;
    vec2 p = vec2(n.x * (0.5 * float(W)) + 0.5 * float(W), n.y * (0.5 * float(H)) + 0.5 * float(H));
    win[v] = ivec4(ivec2(round(p * 256.0)), floatBitsToInt(n.z * 0.5 + 0.5), floatBitsToInt(iw));
}
"""

PASS1 = """
layout(local_size_x = 64) in;
void main() {
    uint t = gl_GlobalInvocationID.x;
    if (t >= ntri) return;
    Tri T;
    if (!setup(t, T)) return;
    bool any = false;
    for (int y = T.box.y; y <= T.box.w; ++y)
        for (int x = T.box.x; x <= T.box.z; ++x) {
            vec3 l;
            if (!cover(T, x, y, l)) continue;
            float z = depth_at(T, l);
            if (z < 0.0 || z > 1.0) continue;     // depth clipping, per pixel
#ifdef PACKED
            // one atomic: the depth quantised to the high 32 - ID_BITS bits, the id below
            uint key = (uint(z * float((1u << (32 - ID_BITS)) - 1u)) << ID_BITS) | t;
            atomicMin(ids[y * W + x], key);
#else
            atomicMin(depth[y * W + x], floatBitsToUint(z));
#endif
            any = true;
        }
#ifndef PACKED
    if (any) {                                 // (packed: the resolve sets the triangle up again)
        store(t, T);
        list[atomicAdd(count, 1u)] = t;
    }
#endif
}
"""

PASS2 = """
layout(local_size_x = 64) in;
void main() {
    uint k = gl_GlobalInvocationID.x;
    if (k >= count) return;
    uint t = list[k];
    Tri T;
    uvec3 vi;
    load(t, T, vi);
    for (int y = T.box.y; y <= T.box.w; ++y)
        for (int x = T.box.x; x <= T.box.z; ++x) {
            vec3 l;
            if (!cover(T, x, y, l)) continue;
            float z = depth_at(T, l);
            if (z >= 0.0 && z <= 1.0 && floatBitsToUint(z) == depth[y * W + x])
                atomicMin(ids[y * W + x], t);
        }
}
"""

# Resolve as a fragment pass over the block grid (a full-screen triangle): llvmpipe shades it on
# all its threads and writes the target tile by tile; a compute resolve with imageStore cost
# 2.5-3.6 ms (an rgba32f imageStore alone costs ~1.1 ms for 57,600 pixels here).
RESOLVE_VS = """#version 430
void main() { vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2); gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0); }
"""

RESOLVE_FS = """
layout(std430, binding = 5) readonly buffer Nrm { float nrm[]; };
layout(location = 0) out vec4 o_normal_depth;      // the G-buffer's normal_depth (rgba32f)
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    int k = p.y * W + p.x;
    uint t = ids[k];
    vec4 out_v = vec4(0.0);                      // the G-buffer's clear value
    if (t != NONE) {
#ifdef PACKED
        t &= (1u << ID_BITS) - 1u;
#endif
        Tri T;
        uvec3 vi;
#ifdef PACKED
        setup(t, T);
        vi = uvec3(idx[3u * t], idx[3u * t + 1u], idx[3u * t + 2u]);
#else
        load(t, T, vi);
#endif
        vec3 l;
        cover(T, p.x, p.y, l);
        vec3 b = l * vec3(T.iw[0], T.iw[1], T.iw[2]);
        b /= b.x + b.y + b.z;                  // perspective-correct barycentrics
        vec3 n = b.x * vec3(nrm[3u * vi.x], nrm[3u * vi.x + 1u], nrm[3u * vi.x + 2u])
               + b.y * vec3(nrm[3u * vi.y], nrm[3u * vi.y + 1u], nrm[3u * vi.y + 2u])
               + b.z * vec3(nrm[3u * vi.z], nrm[3u * vi.z + 1u], nrm[3u * vi.z + 2u]);
        out_v = vec4(normalize(n), depth_at(T, l));
        ids[k] = NONE;                         // reset for the next frame
        depth[k] = NONE;
    }
    o_normal_depth = out_v;
    if (k == 0) count = 0u;
}
"""

VS = """#version 330
in vec3 in_position; in vec3 in_normal; uniform mat4 mvp; out vec3 v_n;
void main() { v_n = in_normal; gl_Position = mvp * vec4(in_position, 1.0); }"""
FS = """#version 330
in vec3 v_n; layout(location = 0) out vec4 o0;
void main() { o0 = vec4(normalize(v_n), gl_FragCoord.z); }"""


def mvp_for(positions: np.ndarray, transform: np.ndarray) -> np.ndarray:
    """The product's fitted camera (default CameraParams) at the block resolution, composed
    with the item's transform in float64, cast to float32."""
    world = positions.astype(np.float64) @ transform[:3, :3].T + transform[:3, 3]
    lo, hi = world.min(0), world.max(0)
    center = (lo + hi) / 2.0
    radius = float(np.max(np.linalg.norm(world - center, axis=1)))
    cam = fit_camera(CameraParams(), center, radius, (W, H), bounds=np.array([lo, hi]))
    return (cam.proj @ cam.view @ transform).astype(np.float32)


class Case:
    """One mesh's GPU objects for the three methods: hardware, compute (two atomic passes,
    exact float depth), packed (one atomic pass on a 32-bit key: the depth quantised to
    32 - ID_BITS bits above the triangle id)."""

    def __init__(self, ctx, name, pos, nrm, tris, mvp, rule):
        self.ctx, self.name, self.n = ctx, name, len(tris)
        self.mvp = mvp
        self.id_bits = max(1, int(self.n - 1).bit_length())
        prefix = (COMMON % {"W": W, "H": H}).strip().replace(
            "#version 430", f"#version 430\n#define RULE {rule}", 1)
        packed = prefix.replace("#version 430", f"#version 430\n#define PACKED 1\n"
                                f"#define ID_BITS {self.id_bits}", 1)
        self.nv = len(pos)
        self.cs = [ctx.compute_shader(prefix + s) for s in (PASS0, PASS1, PASS2)]
        self.cs_packed = ctx.compute_shader(packed + PASS1)
        for cs in self.cs + [self.cs_packed]:
            for k, v in (("ntri", self.n), ("nvert", self.nv)):
                if k in cs:
                    cs[k].value = v
            if "mvp" in cs:
                cs["mvp"].write(mvp.T.tobytes())
        self.bufs = [ctx.buffer(np.ascontiguousarray(pos, np.float32)),
                     ctx.buffer(np.ascontiguousarray(tris, np.uint32)),
                     ctx.buffer(b"\xff" * (4 * W * H)), ctx.buffer(b"\xff" * (4 * W * H)),
                     ctx.buffer(np.zeros(4 + self.n, np.uint32)),
                     ctx.buffer(np.ascontiguousarray(nrm, np.float32)),
                     ctx.buffer(reserve=16 * len(pos)), ctx.buffer(reserve=64 * self.n)]
        self.resolve = ctx.program(vertex_shader=RESOLVE_VS, fragment_shader=prefix + RESOLVE_FS)
        self.resolve_vao = ctx.vertex_array(self.resolve, [])
        self.resolve_packed = ctx.program(vertex_shader=RESOLVE_VS,
                                          fragment_shader=packed + RESOLVE_FS)
        self.resolve_packed_vao = ctx.vertex_array(self.resolve_packed, [])
        self.out = ctx.texture((W, H), 4, dtype="f4")
        self.out_fbo = ctx.framebuffer([self.out])
        self.prog = ctx.program(vertex_shader=VS, fragment_shader=FS)
        self.prog["mvp"].write(mvp.T.tobytes())
        self.vao = ctx.vertex_array(self.prog, [(self.bufs[0], "3f", "in_position"),
                                                (self.bufs[5], "3f", "in_normal")],
                                    self.bufs[1], index_element_size=4)
        self.hw = ctx.texture((W, H), 4, dtype="f4")
        self.hw_depth = ctx.depth_texture((W, H))
        self.fbo = ctx.framebuffer([self.hw], self.hw_depth)

    def packed(self, split=None):
        self.compute(split, packed=True)

    def compute(self, split=None, packed=False):
        ctx = self.ctx
        for i, b in enumerate(self.bufs):
            b.bind_to_storage_buffer(i)
        groups = ((self.nv + 63) // 64, (self.n + 63) // 64, (self.n + 63) // 64)
        for i in range(4):
            t0 = time.perf_counter()
            if i == 2 and packed:
                pass
            elif i < 3:
                (self.cs_packed if packed and i == 1 else self.cs[i]).run(groups[i])
                ctx.memory_barrier()
            else:
                self.out_fbo.use()
                ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
                (self.resolve_packed_vao if packed else self.resolve_vao).render(
                    moderngl.TRIANGLES, vertices=3)
                ctx.memory_barrier()
            if split is not None:
                ctx.finish()
                split[i].append(time.perf_counter() - t0)

    def hardware(self):
        ctx = self.ctx
        self.fbo.use()
        ctx.enable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        self.fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        self.vao.render()

    def images(self):
        get = lambda t: np.frombuffer(t.read(), np.float32).reshape(H, W, 4)
        return get(self.out), get(self.hw)

    def release(self):
        for o in self.cs + self.bufs + [self.cs_packed, self.resolve_packed,
                                        self.resolve_packed_vao,
                                        self.resolve, self.resolve_vao, self.out, self.out_fbo,
                                        self.prog, self.vao, self.hw, self.hw_depth, self.fbo]:
            o.release()


METHODS = ("hardware", "compute", "packed")


def time_methods(case: Case, frames: int):
    """Median frame of each method: batches of BATCH frames in turn, the order rotated every
    batch, ``ctx.finish()`` before and after each frame; then each compute method's passes
    (a finish after each pass)."""
    ctx = case.ctx
    fns = {m: getattr(case, m) for m in METHODS}
    for _ in range(3):
        for fn in fns.values():
            fn()
    ctx.finish()
    ts = {m: [] for m in METHODS}
    for b in range((frames + BATCH - 1) // BATCH):
        for m in METHODS[b % 3:] + METHODS[:b % 3]:
            for _ in range(BATCH):
                ctx.finish()
                t0 = time.perf_counter()
                fns[m]()
                ctx.finish()
                ts[m].append(time.perf_counter() - t0)
    splits = {}
    for m in ("compute", "packed"):
        split = [[], [], [], []]
        for _ in range(BATCH * 2):
            fns[m](split)
        splits[m] = [float(np.median(s)) * 1e3 if s else 0.0 for s in split]
    return {k: float(np.median(v)) * 1e3 for k, v in ts.items()}, splits


def agreement(case: Case, packed=False):
    case.bufs[4].write(np.zeros(2, np.uint32))
    case.compute(packed=packed); case.hardware(); case.ctx.finish()
    big = int(np.frombuffer(case.bufs[4].read(8), np.uint32)[1])
    c, h = case.images()
    cn, cd, hn, hd = c[..., :3], c[..., 3:], h[..., :3], h[..., 3:]
    ca, ha = np.linalg.norm(cn, axis=-1) > 0.5, np.linalg.norm(hn, axis=-1) > 0.5
    both, either = ca & ha, ca | ha
    dn = np.abs(cn[..., :3] - hn[..., :3]).max(-1)[both]
    dd = np.abs(cd[..., 0] - hd[..., 0])[both]
    dd_999 = float(np.quantile(dd, 0.999)) if dd.size else 0.0
    return {"big": big, "covered": int(either.sum()),
            "same": float(both.sum() / max(either.sum(), 1)),
            "only_c": int((ca & ~ha).sum()), "only_h": int((ha & ~ca).sum()),
            "dn": float(dn.max()) if dn.size else 0.0,
            "dn_999": float(np.quantile(dn, 0.999)) if dn.size else 0.0,
            "dd": float(dd.max()) if dd.size else 0.0, "dd_999": dd_999}


def tie_mesh():
    """Triangles whose edges pass through pixel centres (squares split on a diagonal, a fan
    around a centre), flat at z = 0.5 in NDC: what decides the fill rule."""
    pts, tris = [], []
    for x0, y0, x1, y1 in ((10.5, 10.5, 20.5, 20.5), (30.5, 10.5, 45.5, 18.5),
                           (60.5, 40.5, 61.5, 41.5)):
        b = len(pts)
        pts += [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        tris += [(b, b + 1, b + 2), (b, b + 2, b + 3)]
    c = len(pts)
    pts.append((100.5, 100.5))
    for k in range(8):
        a = 2.0 * np.pi * k / 8
        pts.append((100.5 + 10.0 * np.cos(a), 100.5 + 10.0 * np.sin(a)))
    tris += [(c, c + 1 + k, c + 1 + (k + 1) % 8) for k in range(8)]
    p = np.array(pts)
    ndc = np.c_[p[:, 0] / W * 2 - 1, p[:, 1] / H * 2 - 1, np.full(len(p), 0.5)]
    nrm = np.tile([0.0, 0.0, 1.0], (len(p), 1))
    return ndc.astype(np.float32), nrm.astype(np.float32), np.array(tris, np.uint32)


def meshes():
    sc = scenes.sphere_scene(1010)
    it = sc.items[0]
    yield "sphere", it.positions, it.normals, it.indices, it.transform
    it = load_scene(MODEL).items[0]
    pos = np.ascontiguousarray(it.positions, np.float32)
    nrm = np.ascontiguousarray(it.normals, np.float32)
    levels = L.build_levels(pos, np.ascontiguousarray(it.indices, np.uint32), nrm)
    for target in TARGETS:
        lv = min(levels[1:], key=lambda l: abs(l.triangle_count - target))
        yield "igea", pos[lv.vertices], nrm[lv.vertices], lv.local, it.transform


def uptime() -> str:
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def main(frames: int = 60) -> None:
    ctx = moderngl.create_context(standalone=True, backend="egl")
    print(ctx.info["GL_RENDERER"], "|", time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()))
    print("uptime before:", uptime())
    data = list(meshes())
    # Which tie rule matches llvmpipe: edges through pixel centres (the LOD levels have none).
    rules = {}
    for rule in range(4):
        c = Case(ctx, "ties", *tie_mesh(), np.eye(4, dtype=np.float32), rule)
        a = agreement(c)
        rules[rule] = (a["only_c"], a["only_h"], a["covered"])
        c.release()
    rule = min(rules, key=lambda r: sum(rules[r][:2]))
    print(f"tie rule: (only compute, only hardware, covered) on edges through centres {rules}"
          f" -> rule {rule}")
    rows, agree = [], []
    for name, pos, nrm, tris, tf in data:
        c = Case(ctx, name, pos, nrm, tris, mvp_for(pos, tf), rule)
        t, splits = time_methods(c, frames)
        rows.append((name, c.n, t, splits))
        for packed in (False, True):
            agree.append((name, c.n, "packed" if packed else "compute", c.id_bits,
                          agreement(c, packed)))
        c.release()
        print(f"  {name} {c.n}: " + ", ".join(f"{m} {t[m]:.2f} ms" for m in METHODS), flush=True)
    print(f"\n| mesh | triangles | hardware ms | compute ms (ratio) | packed ms (ratio) | "
          f"compute passes 0 / 1 / 2 / resolve ms | packed passes 0 / 1 / resolve ms |")
    print("|---|---|---|---|---|---|---|")
    for name, n, t, sp in rows:
        h, pk = t["hardware"], sp["packed"]
        print(f"| {name} | {n:,} | {h:.2f} | {t['compute']:.2f} ({t['compute'] / h:.2f}x) | "
              f"{t['packed']:.2f} ({t['packed'] / h:.2f}x) | "
              f"{' / '.join(f'{x:.2f}' for x in sp['compute'])} | "
              f"{' / '.join(f'{pk[i]:.2f}' for i in (0, 1, 3))} |")
    print("\n| mesh | triangles | method | left to hardware | covered px (either) | same coverage | "
          "only compute / only hardware | max abs normal diff (99.9th pct) | "
          "max abs depth diff (99.9th pct) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, n, m, bits, a in agree:
        label = m if m == "compute" else f"packed ({32 - bits}-bit depth, {bits}-bit id)"
        print(f"| {name} | {n:,} | {label} | {a['big']} | {a['covered']:,} | "
              f"{100 * a['same']:.3f} % | {a['only_c']} / {a['only_h']} | "
              f"{a['dn']:.4f} ({a['dn_999']:.4f}) | {a['dd']:.1e} ({a['dd_999']:.1e}) |")
    print("uptime after:", uptime())


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:2]))
