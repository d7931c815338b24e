"""The animation family of the render fuzzer (issue 23 item 4): structure-aware edits of
skinned and morphed glTF files, run through ``pixelview sprites`` (the path that poses every
frame), with the contract of :mod:`.fuzz_render`.

    python -m pixelview.testing.fuzz_render --animation --cases 120

Edits (1 to 3 per case, seeded): a skin's joint index out of range or negative, the mesh's own
node among its joints, inverse bind matrices all zero (an accessor without data) or of the
wrong count; a joint's or node's scale / translation / rotation made 0, huge (1e30, 1e308) or
negative; a cycle in the node graph, a deep chain of nodes above the roots (100 to 5,000
levels); a sampler's input or output accessor out of range, its key count inflated (up to
2^28, data-less keys) or its interpolation unknown; a channel aimed at a missing node or
path; morph targets emptied (``{}``), pointed at a missing accessor, their default weights
made huge or of the wrong length."""

from __future__ import annotations

#: animated models of the shared corpus used as seeds (missing ones are skipped)
SEEDS = ("animated/RiggedSimple/RiggedSimple.glb", "animated/simple_skin/simple_skin.gltf",
         "animated/simple_skin/quad_skin.glb", "animated/AnimatedMorphCube/AnimatedMorphCube.gltf",
         "animated/SimpleMorph/SimpleMorph.gltf",
         "animated/blender_skinned_cylinder/03_skinned_cylinder.gltf",
         "animated/threejs_SimpleSkinning/SimpleSkinning.gltf",
         "animated/luanti_simple_skin_step/gltf_simple_skin_step.gltf")
#: what a case runs: ``pixelview sprites MODEL -o OUT`` and these
SPRITES_ARGS = ("--size", "24", "--directions", "2", "--fps", "4")
HUGE = (0.0, 1e30, -1e30, 1e308, 1e-320, -1.0)


def _pick(rnd, seq):
    return rnd.randrange(len(seq)) if seq else None


def animation_edit(rnd, doc: dict) -> str:
    """One edit of a glTF document (in place); what was done, in words."""
    nodes = doc.setdefault("nodes", [])
    skins, anims, meshes = doc.get("skins") or [], doc.get("animations") or [], \
        doc.get("meshes") or []
    kinds = ["trs", "cycle", "chain"]
    kinds += ["joint", "own_joint", "ibm"] * bool(skins)
    kinds += ["sampler", "keys", "channel"] * bool(anims)
    kinds += ["target", "weights"] * any(
        p.get("targets") for m in meshes for p in m.get("primitives", []) if isinstance(p, dict))
    kind = rnd.choice(kinds)
    if kind == "trs" and nodes:
        i = rnd.randrange(len(nodes))
        node = nodes[i]
        node.pop("matrix", None)
        path = rnd.choice(("scale", "translation", "rotation"))
        v = rnd.choice(HUGE)
        node[path] = [v] * (4 if path == "rotation" else 3)
        return f"node {i} {path} all {v:g}"
    if kind == "cycle" and len(nodes) > 1:
        i, j = rnd.randrange(len(nodes)), rnd.randrange(len(nodes))
        nodes[i].setdefault("children", []).append(j)
        return f"node {j} made a child of node {i}"
    if kind == "chain":
        depth = rnd.choice((100, 1000, 5000))
        scene = (doc.get("scenes") or [{"nodes": []}])[doc.get("scene", 0)
                                                        if isinstance(doc.get("scene"), int)
                                                        and 0 <= doc.get("scene") < len(
                                                            doc.get("scenes") or [1]) else 0]
        roots = list(scene.get("nodes", []))
        first = len(nodes)
        for k in range(depth):
            nodes.append({"children": [first + k + 1] if k < depth - 1 else roots})
        scene["nodes"] = [first]
        doc["scenes"] = doc.get("scenes") or [scene]
        return f"a chain of {depth} nodes above the roots"
    if kind == "joint":
        s = skins[rnd.randrange(len(skins))]
        if s.get("joints"):
            k = rnd.randrange(len(s["joints"]))
            s["joints"][k] = rnd.choice((len(nodes) + 5, -1, 2 ** 31))
            return f"a skin's joint {k} = {s['joints'][k]}"
    if kind == "own_joint":
        mesh_nodes = [i for i, n in enumerate(nodes) if "skin" in n]
        if mesh_nodes and skins[0].get("joints") is not None:
            i = rnd.choice(mesh_nodes)
            s = skins[nodes[i]["skin"]] if isinstance(nodes[i]["skin"], int) and \
                0 <= nodes[i]["skin"] < len(skins) else skins[0]
            s.setdefault("joints", []).append(i)
            return f"mesh node {i} among its skin's joints"
    if kind == "ibm":
        s = skins[rnd.randrange(len(skins))]
        acc = s.get("inverseBindMatrices")
        accs = doc.get("accessors") or []
        if isinstance(acc, int) and 0 <= acc < len(accs):
            if rnd.random() < 0.5:
                accs[acc].pop("bufferView", None)
                accs[acc].pop("byteOffset", None)
                return "inverse bind matrices all zero"
            accs[acc]["count"] = rnd.choice((1, accs[acc].get("count", 1) + 1, 2 ** 28))
            return f"inverse bind matrix count {accs[acc]['count']}"
    if kind in ("sampler", "keys"):
        a = anims[rnd.randrange(len(anims))]
        samplers = a.get("samplers") or []
        k = _pick(rnd, samplers)
        if k is not None:
            smp = samplers[k]
            accs = doc.get("accessors") or []
            if kind == "keys" and isinstance(smp.get("input"), int) and \
                    0 <= smp["input"] < len(accs):
                acc = accs[smp["input"]]
                acc.pop("bufferView", None)
                acc.pop("byteOffset", None)
                acc["count"] = rnd.choice((10 ** 5, 10 ** 6, 2 ** 28))
                acc.pop("min", None), acc.pop("max", None)
                return f"sampler {k} with {acc['count']} data-less keys"
            field = rnd.choice(("input", "output", "interpolation"))
            smp[field] = "QUADRATIC" if field == "interpolation" else rnd.choice(
                (len(accs) + 3, -1))
            return f"sampler {k} {field} = {smp[field]!r}"
    if kind == "channel":
        a = anims[rnd.randrange(len(anims))]
        chans = a.get("channels") or []
        k = _pick(rnd, chans)
        if k is not None and isinstance(chans[k].get("target"), dict):
            if rnd.random() < 0.5:
                chans[k]["target"]["node"] = len(nodes) + 7
            else:
                chans[k]["target"]["path"] = "pointer"
            return f"channel {k} target {chans[k]['target']}"
    if kind in ("target", "weights"):
        m = rnd.choice([m for m in meshes if any(
            isinstance(p, dict) and p.get("targets") for p in m.get("primitives", []))])
        if kind == "weights":
            n = len(next(p["targets"] for p in m["primitives"] if p.get("targets")))
            m["weights"] = [rnd.choice(HUGE)] * rnd.choice((n, n + 1, 1))
            return f"mesh weights {m['weights'][:2]}... ({len(m['weights'])})"
        prim = next(p for p in m["primitives"] if isinstance(p, dict) and p.get("targets"))
        t = rnd.randrange(len(prim["targets"]))
        if rnd.random() < 0.5:
            prim["targets"][t] = {}
            return f"morph target {t} empty"
        prim["targets"][t]["POSITION"] = len(doc.get("accessors") or []) + 2
        return f"morph target {t} POSITION out of range"
    v = rnd.choice(HUGE)
    node = nodes[rnd.randrange(len(nodes))] if nodes else {}
    node["scale"] = [v, v, v]
    return f"a node's scale {v:g}"
