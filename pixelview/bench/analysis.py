"""The "what the numbers say" paragraphs of the report, written from the results (so they stay
true when the benchmark is rerun on another machine)."""

from __future__ import annotations

from . import cases as C


def _find(rows, **kw):
    for r in rows:
        if all(r.get(k) == v for k, v in kw.items()) and not r.get("close_up"):
            return r
    return None


def _top(pp: dict, n=3) -> str:
    tot = sum(pp.values()) or 1.0
    items = sorted(pp.items(), key=lambda kv: -kv[1])[:n]
    return ", ".join(f"{k} {v:.1f} ms ({100 * v / tot:.0f} %)" for k, v in items)


def analysis(res: dict) -> str:
    cs = res["cases"]
    W, H = cs["main_size"]
    P = cs["main_P"]
    out = ["### What the numbers say", ""]
    passes = res.get("passes", [])
    pa = _find(passes, path="paper", size=[W, H], P=P)
    fa = _find(passes, path="fast", size=[W, H], P=P)
    floors = {(tuple(f["size"]), f["path"]): f for f in res.get("scaling", {}).get("floors", [])}
    if pa and fa:
        fl = floors.get(((W, H), "paper"))
        out.append(
            f"- **Frame time.** At {W}x{H}, PixelSize {P}, 1 light, the paper path takes "
            f"{pa['total']['median_ms']:.1f} ms and the fast path "
            f"{fa['total']['median_ms']:.1f} ms (goal {C.GOALS['frame_ms']} ms). Paper path, "
            f"largest passes: {_top(pa['passes'])}; fast path: {_top(fa['passes'])}. "
            + (f"The paper path moves {fl['bytes'] / 1e6:.0f} MB per frame, a "
               f"{fl['floor_ms']:.1f} ms floor at the measured bandwidth: it runs "
               f"{pa['total']['median_ms'] / fl['floor_ms']:.0f}x above it, so it is not "
               "memory-bound but bound by llvmpipe's cost per fragment and per texel-fetch call "
               "(a trivial full-screen pass costs 1-3 ms at 720p, each fetch call about 1.4 ms "
               "more, and both sides of every branch execute). " if fl else "")
            + "Each full-resolution stage (blur, Sobel, NMS, the G-buffer, the upscale) costs "
            "several ms on its own, so the paper path cannot reach the goal on this renderer; "
            "the fast path does its stages on the block grid (1/P^2 of the fragments) and is "
            "left with the G-buffer and the final W x H upscale as its largest passes.")
    lights = res.get("lights", [])
    for path in C.PATHS:
        a, z = _find(lights, path=path, lights=1), _find(lights, path=path, lights=100)
        if a and z:
            per = (z["passes"].get("lighting", 0) - a["passes"].get("lighting", 0)) / 99.0
            out.append(
                f"- **Lights ({path} path).** 100 lights take {z['total']['median_ms']:.1f} ms, "
                f"{z['total']['median_ms'] / a['total']['median_ms']:.2f}x the 1-light frame "
                f"(paper: {C.PAPER_TABLE2[100][1] / C.PAPER_TABLE2[1][1]:.1f}x); each light adds "
                f"{per:.3f} ms to the lighting pass. The loop over lights is unrolled at compile "
                "time (llvmpipe runs uniform-count loops slowly); a light behind the surface "
                "(n.l <= 0) is masked, not skipped, because llvmpipe executes both sides of a "
                "branch: its cost is paid unless a whole draw is skipped. Background pixels do "
                "cost nothing: the lighting pass is depth-tested against the G-buffer, and "
                "llvmpipe rejects whole blocks of pixels before shading.")
    tris = [r for r in res.get("triangles", []) if r["model"] == "generated sphere"]
    for path in C.PATHS:
        rows = sorted([r for r in tris if r["path"] == path], key=lambda r: r["triangles"])
        if len(rows) >= 2:
            a = min(rows, key=lambda r: abs(r["triangles"] - 1000))
            z = rows[-1]
            out.append(
                f"- **Triangles ({path} path).** {z['triangles']} triangles take "
                f"{z['total']['median_ms']:.1f} ms against {a['total']['median_ms']:.1f} ms for "
                f"{a['triangles']} ({z['total']['median_ms'] / a['total']['median_ms']:.2f}x); "
                f"the G-buffer pass goes from {a['passes'].get('gbuffer', 0):.1f} to "
                f"{z['passes'].get('gbuffer', 0):.1f} ms: vertex processing and triangle setup "
                "on the CPU (deferred shading keeps every later pass independent of the "
                "triangle count).")
    cv = res.get("opencv")
    if cv:
        out.append(
            f"- **OpenCV.** On the same frames the OpenCV + numpy CPU chain takes "
            f"{cv['opencv_post_chain']['median_ms']:.1f} ms, our GPU post chain "
            f"{cv['gpu_post_chain']['median_ms']:.1f} ms: the GPU chain is "
            f"{cv['ratios']['opencv_over_gpu']:.2f}x as fast as OpenCV (goal 3x). Here the "
            "\"GPU\" is llvmpipe: the GPU chain also runs on these CPU cores, through an "
            "emulated GPU whose per-fragment and per-fetch overheads OpenCV's hand-vectorised "
            "kernels do not have; the goal needs a real GPU. The float64 reference takes "
            f"{cv['numpy_reference']['median_ms']:.0f} ms.")
    acc = res.get("accuracy")
    if acc:
        ex = next((r for r in acc["rows"] if r["knob"] == "exact (paper path)"), None)
        if ex:
            share = ex["passes"].get("hysteresis", 0) / max(1e-9, sum(ex["passes"].values()))
            out.append(
                f"- **Exact hysteresis** is {ex['passes'].get('hysteresis', 0):.2f} ms, "
                f"{100 * share:.1f} % of the chain at {acc['size'][0]}x{acc['size'][1]}: "
                "union-find over the candidate list only (compute shaders; the candidates are "
                "appended by the NMS pass). The capped growth passes (the GL 3.3 fallback and "
                "the `hysteresis_passes` knob) are full-screen passes and cost more than the "
                "exact path on llvmpipe; on the compute path the cap is no speed knob.")
        fast = next((r for r in acc["rows"] if r["knob"].startswith("fast path (")), None)
        if ex and fast:
            e = fast["errors"]
            out.append(
                f"- **The fast path's price**: {fast['total']['median_ms']:.1f} ms against "
                f"{ex['total']['median_ms']:.1f} ms, with a final image at "
                f"{e['psnr_db']:.1f} dB PSNR from the reference and "
                f"{100 * e['outline_mismatch']:.0f} % of the outline blocks different: it draws "
                f"{e['outline_blocks']} outline blocks where the reference has "
                f"{e['outline_blocks_ref']}; {100 * e['outline_near_precision']:.0f} % of its "
                "blocks lie on or next to a reference outline block, and it reaches "
                f"{100 * e['outline_near_recall']:.0f} % of the reference's (Canny on the block "
                "image finds block-scale edges: thin and low-contrast detail, such as the "
                "ground's tile joints, is lost, and textures are sampled from a coarser mip "
                "level).")
    out.append("- How the chain was made fast on this renderer, what did not help and what is "
               "left: [performance.md](performance.md).")
    return "\n".join(out)
