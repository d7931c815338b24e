"""Skinning and morph targets (issue 10, docs/animation.md): the frame of a skinned character
against the same mesh unskinned (goal <= 1.15x), a generated 60k-vertex tube with 128 joints,
and the CPU time per frame to evaluate a clip and its joint matrices.

A skinned frame is what the viewer does each frame: ``set_pose`` (sample the clip, compose the
joint matrices in float64, write the joint rows) and then the chain, whose G-buffer pass first
runs the deform pass (compute on GL 4.3, transform feedback on 3.3); the unskinned twin is the
same vertex data drawn with the static program (no deform pass, no joint rows).
The two are timed in pairs (a skinned frame, then an unskinned one) over several sweeps, and
the ratio is the median of the pairs' ratios, so load from other processes falls on both
(``measure_pairs``).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from ..chain.pipeline import Pipeline
from ..chain.request import RenderRequest
from ..scene.animation import Poser, pose, trs_matrix
from ..scene.readers.context import LoadContext
from ..scene.readers.load import load_scene
from ..scene.mesh import MeshPart, finalize
from ..scene.model import Animation, AnimationChannel, Material, Node, Scene, Skin
from . import cases as C
from .scenes import testdata_dir
from .timing import Stats, loadavg, measure

#: the real character (testdata/models/animated) and its clip
CHARACTER = ("lumberjack/lumberjack.glb", "Walk")
GOAL_RATIO = 1.15
#: sweeps of paired frames per row (at least; ``--batches`` more)
PAIRED_BATCHES = 4


def measure_pairs(fa, fb, finish, warmup: int, pairs: int) -> tuple[Stats, Stats, list]:
    """``pairs`` frames of ``fa`` and of ``fb`` timed alternately (a, b, a, b, ...), each
    followed by ``finish()`` inside its timed region: (Stats of a, Stats of b, the ratio a / b
    of each pair). Another process's burst falls on both frames of a pair, so the pairs'
    ratios hold still where two separately timed batches do not (on the 2 shared cores one
    batch can have a core to itself and the next none)."""
    for _ in range(warmup):
        for f in (fa, fb):
            f()
            finish()
    sa, sb = Stats(load_before=loadavg()), Stats(load_before=loadavg())
    for _ in range(pairs):
        for f, st in ((fa, sa), (fb, sb)):
            c0 = time.process_time()
            t0 = time.perf_counter()
            f()
            finish()
            st.wall.append((time.perf_counter() - t0) * 1e3)
            st.cpu.append((time.process_time() - c0) * 1e3)
    sa.load_after = sb.load_after = loadavg()
    return sa, sb, [a / b for a, b in zip(sa.wall, sb.wall)]


def skinned_tube(rings: int = 600, segments: int = 100, joints: int = 128) -> Scene:
    """A tube of ``rings x segments`` vertices along +y, skinned to a chain of ``joints`` joints
    (4 influences per vertex), with a 1 s looping clip that bends every joint about z."""
    h = 4.0
    y = np.linspace(0.0, h, rings)
    a = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    pos = np.stack([np.repeat(y * 0 + 0.3, segments) * np.tile(np.cos(a), rings),
                    np.repeat(y, segments), 0.3 * np.tile(np.sin(a), rings)], axis=1)
    nrm = np.stack([np.tile(np.cos(a), rings), np.zeros(rings * segments),
                    np.tile(np.sin(a), rings)], axis=1)
    r, s = np.meshgrid(np.arange(rings - 1), np.arange(segments), indexing="ij")
    v0 = r * segments + s
    v1 = r * segments + (s + 1) % segments
    faces = np.concatenate([np.stack([v0, v1 + segments, v1], -1).reshape(-1, 3),
                            np.stack([v0, v0 + segments, v1 + segments], -1).reshape(-1, 3)])
    step = h / (joints - 1)
    f = pos[:, 1] / step                                   # joint coordinate of each vertex
    j0 = np.clip(np.floor(f).astype(int), 0, joints - 1)
    cand = np.clip(j0[:, None] + np.array([-1, 0, 1, 2]), 0, joints - 1)
    w = np.maximum(0.0, 1.5 - np.abs(f[:, None] - cand))
    w /= w.sum(axis=1, keepdims=True)
    part = MeshPart(name="tube", positions=pos, faces=faces, transform=np.eye(4),
                    material=_material(), normals=nrm, skin_joints=cand, skin_weights=w)
    item = finalize(part, LoadContext("generated tube"))
    nodes = {0: Node(parent=None)}
    for j in range(1, joints):
        nodes[j] = Node(parent=j - 1, translation=np.array([0.0, step, 0.0]))
    mesh_node = joints
    nodes[mesh_node] = Node(parent=None)
    ibm = np.array([np.linalg.inv(trs_matrix([0, j * step, 0], [0, 0, 0, 1], [1, 1, 1]))
                    for j in range(joints)])
    times = np.linspace(0.0, 1.0, 13)
    chans = []
    for j in range(joints):
        ang = 0.04 * np.sin(2 * np.pi * times + j / 10.0)
        q = np.stack([np.zeros_like(ang), np.zeros_like(ang), np.sin(ang / 2),
                      np.cos(ang / 2)], axis=1)
        chans.append(AnimationChannel(node=j, path="rotation", times=times, values=q))
    item = dataclasses.replace(item, skin=dataclasses.replace(item.skin, skin=0),
                               node=mesh_node, offset=item.transform, object_id=1)
    scene = Scene(items=[item], source="generated tube", nodes=nodes,
                  node_order=list(range(joints + 1)),
                  animations=[Animation("bend", chans, 1.0)],
                  skins=[Skin("chain", list(range(joints)), ibm, 0)])
    return pose(scene, None, 0.0)


def _material():
    return Material(name="tube", base_color=(0.7, 0.55, 0.4, 1.0), double_sided=False)


def unskinned(scene: Scene) -> Scene:
    """The same vertex data without skin or morph targets, in its bind pose."""
    items = [dataclasses.replace(it, skin=None, morph=None, joint_matrices=None,
                                 morph_weights=None, posed_bounds=None, node=None,
                                 transform=it.offset) for it in scene.items]
    return Scene(items=items, source=scene.source + " (unskinned)")


def baked(pipe: Pipeline) -> Scene:
    """The pose ``pipe`` shows now, baked into static items: every deforming item's vertices
    as its own deform pass wrote them (read back by ``SceneGPU.capture`` in the item's frame),
    drawn with the static program under the same transform. With the same framing this is the
    skinned frame's geometry and camera without the skinning work."""
    sc = pipe.scene
    items = []
    for i, g in enumerate(sc.items):
        it = g.item
        if it.deforms:
            p, n = sc.capture(i, np.linalg.inv(it.transform))
            n = n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)
            it = dataclasses.replace(it, positions=p.astype(np.float32),
                                     normals=n.astype(np.float32), skin=None, morph=None,
                                     joint_matrices=None, morph_weights=None,
                                     posed_bounds=None, node=None)
        items.append(it)
    return Scene(items=items, source=sc.scene.source + " (baked pose)")


def _same_pose_row(b, scene, clip, params) -> dict:
    """The skinned frame at one fixed pose (the clip sampled, the joints written and the
    deform pass run again every frame) against that pose baked into a static mesh under the
    skinned frame's camera: the skinning work alone, without the bind pose's other shape and
    framing (the issue's yardstick, the rows' 'unskinned', differs in both)."""
    cs = b.cases
    anim = scene.animations[clip]
    t0 = anim.duration / 3.0
    skinned, static = Pipeline(b.gpu), Pipeline(b.gpu)
    try:
        skinned.set_scene(scene)
        skinned.set_pose(clip, t0)
        skinned.render(params, RenderRequest())
        static.set_scene(baked(skinned))
        static.scene.frame(skinned.scene.bounds)

        def frame_skinned():
            skinned.set_pose(clip, t0)
            skinned.render(params, RenderRequest())

        ratios = []
        for _ in range(cs.batches if cs.quick else max(PAIRED_BATCHES, cs.batches)):
            ratios += measure_pairs(frame_skinned, lambda: static.render(params),
                                    b.gpu.finish, cs.warmup, cs.frames)[2]
    finally:
        skinned.release()
        static.release()
    q1, q3 = np.percentile(ratios, [25, 75])
    return {"t": t0, "ratio": round(float(np.median(ratios)), 3),
            "ratio_iqr": round(float(q3 - q1), 3), "pairs": len(ratios)}


def _character():
    root = testdata_dir()
    path = None if root is None else root / "animated" / CHARACTER[0]
    if path is None or not path.is_file():
        return None
    scene = load_scene(path)
    names = [a.name for a in scene.animations]
    return scene, names.index(CHARACTER[1]) if CHARACTER[1] in names else 0


def animation_rows(b) -> dict:
    cs = b.cases
    size, P = cs.main_size, cs.main_P
    models = []
    ch = _character()
    if ch is not None:
        models.append(("lumberjack (53 joints)", ch[0], ch[1]))
    tube = skinned_tube(*((600, 100, 128) if not cs.quick else (120, 50, 128)))
    models.append((f"generated tube ({tube.vertex_count:,} vertices, 128 joints)", tube, 0))
    rows = []
    for name, scene, clip in models:
        anim = scene.animations[clip]
        for path, fn in C.PATHS.items():
            params = fn(C.base_params(size, P))
            row = {"model": name, "path": path, "size": list(size), "P": P,
                   "vertices": scene.vertex_count, "joints": len(scene.skins[0].joints),
                   "load_before": loadavg()}
            skinned, static = Pipeline(b.gpu), Pipeline(b.gpu)
            try:
                skinned.set_scene(scene)
                static.set_scene(unskinned(scene))
                clock = {"t": 0.0}

                def frame_skinned():
                    clock["t"] = (clock["t"] + 1.0 / 30.0) % max(anim.duration, 1e-6)
                    skinned.set_pose(clip, clock["t"])
                    skinned.render(params, RenderRequest())

                skinned.set_pose(clip, 0.0)                    # the clip bounds, once
                ratios = []
                for _ in range(cs.batches if cs.quick else max(PAIRED_BATCHES, cs.batches)):
                    sk, st, r = measure_pairs(frame_skinned, lambda: static.render(params),
                                              b.gpu.finish, cs.warmup, cs.frames)
                    ratios += r
                    for key, t in (("skinned", sk), ("unskinned", st)):
                        t = t.to_dict()
                        if key not in row or t["median_ms"] < row[key]["median_ms"]:
                            row[key] = t
            finally:
                skinned.release()
                static.release()
            row["ratio_best_batches"] = round(row["skinned"]["median_ms"]
                                              / row["unskinned"]["median_ms"], 3)
            row["ratio"] = round(float(np.median(ratios)), 3)
            q1, q3 = np.percentile(ratios, [25, 75])
            row["ratio_iqr"] = round(float(q3 - q1), 3)
            row["pairs"] = len(ratios)
            row["same_pose"] = _same_pose_row(b, scene, clip, params)
            row["load_after"] = loadavg()
            b.say(f"animation {name} {path}: same pose baked and framed alike "
                  f"{row['same_pose']['ratio']:.3f}x")
            b.say(f"animation {name} {path}: skinned {row['skinned']['median_ms']:.2f} ms, "
                  f"unskinned {row['unskinned']['median_ms']:.2f} ms, {row['ratio']:.3f}x "
                  f"(paired; best batches {row['ratio_best_batches']:.3f}x)")
            rows.append(row)
    cpu = []
    for name, scene, clip in models:
        anim = scene.animations[clip]
        ts = iter(np.linspace(0.0, anim.duration, 10 * cs.frames + 10 * cs.warmup + 10))
        poser = Poser(scene)          # as a pipeline's PoseCache: the tables made once
        st = measure(lambda: poser.pose(anim, float(next(ts)), bounds=False), lambda: None,
                     cs.warmup * 10, cs.frames * 10).to_dict()
        cpu.append({"model": name, "joints": len(scene.skins[0].joints),
                    "channels": len(anim.channels), "pose_ms": st})
        b.say(f"animation {name}: pose (clip + joint matrices) {st['median_ms']:.3f} ms")
    return {"rows": rows, "cpu": cpu, "goal_ratio": GOAL_RATIO}


def _same(r: dict) -> str:
    s = r.get("same_pose")
    return "" if not s else f"{s['ratio']:.3f}x ({s['ratio_iqr']:.3f})"


def animation_block(res: dict) -> str | None:
    a = res.get("animation")
    if not a:
        return None

    def t(x):
        return f"{x['median_ms']:.2f} ({x['iqr_ms']:.2f})"

    head = ["model", "path", "size", "P", "skinned ms (IQR)", "unskinned ms (IQR)",
            "ratio, paired (IQR)", "ratio, best batches", f"<= {a['goal_ratio']:g}x",
            "same pose and camera, static: ratio (IQR)", "load before / after"]
    body = [[r["model"], r["path"], f"{r['size'][0]}x{r['size'][1]}", r["P"], t(r["skinned"]),
             t(r["unskinned"]), f"{r['ratio']:.3f}x ({r.get('ratio_iqr', float('nan')):.3f})",
             f"{r.get('ratio_best_batches', r['ratio']):.3f}x",
             "yes" if r["ratio"] <= a["goal_ratio"] else "**no**", _same(r),
             f"{r['load_before']:.2f} / {r['load_after']:.2f}"] for r in a["rows"]]
    cpu = [[c["model"], c["joints"], c["channels"], f"{c['pose_ms']['median_ms']:.3f}",
            f"{c['pose_ms']['cpu_median_ms']:.3f}"] for c in a["cpu"]]
    lines = ["## Skinning and morph targets (issue 10)", "",
             "A skinned frame (the clip sampled, the joint matrices composed in float64 and "
             "written to the joint rows, the deform pass, then the chain on the posed mesh) "
             "against the same vertex data drawn unskinned with the static program, in one "
             "run (`pixelview/bench/animation_rows.py`; docs/animation.md). The two are timed "
             "in pairs, a skinned frame then an unskinned one, in several sweeps: the ratio is "
             "the median of the pairs' ratios (what the goal is checked on); the ms columns "
             "are each kind's least disturbed sweep, and their quotient the 'best batches' "
             "ratio. The last ratio column takes the other shape and framing out: the "
             "skinned frame at one fixed pose (a third into the clip; the clip sampled, the "
             "joints written and the deform pass run again every frame) against that pose "
             "baked into a static mesh (read back from the deform pass) drawn under the "
             "skinned frame's camera.", ""]
    lines.append("| " + " | ".join(head) + " |")
    lines.append("|" + "---|" * len(head))
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in body]
    lines += ["", "CPU time per frame to evaluate the clip and the joint matrices "
              "(`scene.animation.pose`, vectorised numpy, no per-vertex Python):", "",
              "| model | joints | channels | pose wall ms | pose CPU ms |",
              "|---|---|---|---|---|"]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in cpu]
    return "\n".join(lines)
