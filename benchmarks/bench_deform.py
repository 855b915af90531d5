"""Benchmark: Live Sketch's stroke-preserving ARAP beside libigl's ARAP, same meshes and handles.

Run: ``python benchmarks/bench_deform.py`` (needs ../shared/data and libigl). For each
sketch and each motion (a travelling wave, a wing flap) the same mesh (ours, ~2,500
vertices) and the same handles (mesh vertices, farthest-point spread over the strokes other
than the longest; for the heart, whose outline is two nested contours, spread over the
inside of the heart, which the mesh then fills) drive:

- ``libigl``: ``igl.arap_precomputation`` / ``igl.arap_solve`` with 10 iterations, each
  frame warm-started from the previous one;
- ``plain``: our two-step ARAP on the mesh alone;
- ``strokes``: our stroke-preserving ARAP (Eq. 3-4, gamma_l 0.01, gamma_s 1);
- ``rigid x10``: the same with the longest stroke's rigidity x10 (its sketch triangles
  weigh gamma_s * 10 and its coarse sketch triangles, samples 2, 4, 8, ... apart,
  gamma_s * 9 / span^2: see ``livesketch.deform.layers``; ``pre ms`` is then
  the slowest event of the slider drag 1 -> 2 -> 5 -> 10 with the stroke prepared: each
  an exact low-rank update; the preparation when the stroke is picked, a first event
  without it, the optional idle refactor and frames during the drag are printed below
  the table);
- ``layers``: strokes split into two layers at the drawing's middle, auto joints;
- ``one-joint layer``: the same two layers tied by one joint only (the first automatic
  one), the control points all on the left layer, so the right one is held by its joint
  alone; motions ``turn`` (the handles turned 30 degrees about their centre and moved,
  a rigid motion), ``wave`` and ``flap``. Since issue 16 every layer is solved in one
  system with its joints (before, this layer was solved after the other with the joint
  fixed: translation only).

Columns: precompute and per-frame solve time (ms) and libigl's time over ours; handle
error (max over frames and handles, sketch units); stroke residual = similarity-
Procrustes RMS / stroke length (mean over strokes and frames, max over them, and the
max for the rigidity stroke); MIPS of the mesh triangles (mean, max over frames); joint
gap (max over frames) for layers; follow err for the one-joint layer: the max distance
of its mesh vertices from where the left layer's rigid motion takes them (the best rigid
fit, per frame, of the left layer's vertices in the joint's overlap region), over frames, in sketch
units (openmoji 72 wide, Quick, Draw! 256), beside it in brackets the same for a layer
that only translates with its joint (the solve before issue 16).
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

# One BLAS thread: the per-frame products are small, and on a shared 2-core machine
# OpenBLAS worker threads spinning against other processes make them erratic. libigl
# (Eigen) is not affected by this setting.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from livesketch.deform.animate import build_rig, stroke_points  # noqa: E402
from livesketch.deform.mesh import build_mesh  # noqa: E402
from livesketch.deform.metrics import mips, procrustes_residual  # noqa: E402
from livesketch.deform.rig import mean_edge_length, precompute  # noqa: E402
from livesketch.deform.strokes import (  # noqa: E402
    SAMPLE_SPACING_EDGES,
    merge_with_samples,
    resample_stroke,
)
from livesketch.io.svg_import import load_svg  # noqa: E402

DATA = REPO.parent / "shared" / "data" / "sketches"
SKETCHES = ["openmoji/1F426_bird.svg", "openmoji/1F41F_fish.svg", "openmoji/1F408_cat.svg",
            "openmoji/2764_heart.svg", "quickdraw/svg/bird_5357674197680128.svg",
            "quickdraw/svg/butterfly_4817223078117376.svg"]
FRAMES = 48
N_HANDLES = 6
BUDGET = 3350  # the mesher stays below the budget: this gives meshes of about 2,500 vertices
# Sketches whose handles go inside the drawing: a seed point inside the enclosed area.
INSIDE = {"openmoji/2764_heart.svg": (36.0, 32.0)}


def farthest_points(P: np.ndarray, k: int) -> np.ndarray:
    idx = [int(np.argmin(P[:, 0]))]
    d = np.linalg.norm(P - P[idx[0]], axis=1)
    for _ in range(k - 1):
        idx.append(int(np.argmax(d)))
        d = np.minimum(d, np.linalg.norm(P - P[idx[-1]], axis=1))
    return np.array(idx)


def wave(H, size, T=FRAMES):
    lo, hi = H.min(0), H.max(0)
    w = max(hi[0] - lo[0], 1e-9)
    t = np.arange(T)[:, None]
    phase = 2 * np.pi * (2 * t / T - (H[None, :, 0] - lo[0]) / w)
    out = np.repeat(H[None], T, 0).copy()
    out[:, :, 1] += 0.12 * size * np.sin(phase) * (H[None, :, 0] - lo[0]) / w
    return out


def flap(H, size, T=FRAMES):
    cx, cy = H[:, 0].mean(), H[:, 1].mean()
    out = np.repeat(H[None], T, 0).copy()
    spread = max(np.ptp(H[:, 0]), 1e-9)
    for f in range(T):
        theta = 0.6 * np.sin(2 * np.pi * 2 * f / T)
        for side in (-1, 1):
            sel = side * (H[:, 0] - cx) > 0.1 * spread
            pivot = np.array([cx + side * 0.1 * spread, cy])
            a = side * theta
            R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
            out[f, sel] = (H[sel] - pivot) @ R.T + pivot
    del size
    return out


def turn(H, size, T=FRAMES):
    """A rigid motion: the handles turned up to 30 degrees about their centre, and moved."""
    c = H.mean(0)
    out = np.empty((T, *H.shape))
    for f in range(T):
        a = np.radians(30.0) * f / (T - 1)
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        out[f] = (H - c) @ R.T + c + [0.1 * size * f / (T - 1), 0.0]
    return out


def rigid_fit(P, Q):
    """Best rotation and translation taking points P (n, 2) onto Q (n, 2)."""
    pc, qc = P.mean(0), Q.mean(0)
    u, _, vt = np.linalg.svd((P - pc).T @ (Q - qc))
    R = (u @ vt).T
    if np.linalg.det(R) < 0:
        vt[-1] *= -1
        R = (u @ vt).T
    return R, qc - pc @ R.T


def one_joint_rows(short, strokes, closed, widths, layer, size):
    """Table rows of the one-joint layer (see the module notes), and its joint gaps."""
    from livesketch.deform.locate import locate

    probe, info = build_rig(strokes, np.zeros((0, 2)), layers=layer, closed=closed,
                            widths=widths, vertex_budget=BUDGET)
    if len(info["joints"]) == 0 or len(probe.layers) < 2:
        return [], []
    (a, b, joint) = info["joints"][0]
    La, Lb = probe.layers[a], probe.layers[b]
    pool = np.vstack([p for s, p in enumerate(strokes) if layer[s] == info["layer_ids"][a]])
    pool = pool[locate(Lb.V, Lb.F, pool)[0] < 0]  # on the left layer only
    H = pool[farthest_points(pool, N_HANDLES)]
    t0 = time.perf_counter()
    rig, _ = build_rig(strokes, H, layers=layer, closed=closed, widths=widths,
                       joints=joint[None], vertex_budget=BUDGET)
    pre = time.perf_counter() - t0
    # the left layer's vertices under the joint's overlap links: where the right layer is held
    overlap = np.unique(rig.couplings[0][1])
    rows, gaps = [], []
    for motion_name, motion in (("turn", turn), ("wave", wave), ("flap", flap)):
        targets = motion(H, size)
        frame, Us = run_ours(rig, targets)
        err = base = gap = herr = 0.0
        for U, bc in zip(Us, targets, strict=True):
            R, t = rigid_fit(La.V[overlap], U[a][: La.n_mesh][overlap])
            want = Lb.V @ R.T + t
            err = max(err, float(np.linalg.norm(U[b][: Lb.n_mesh] - want, axis=1).max()))
            moved = Lb.V + (rig.joints[0][0].position(U[a]) - joint)  # translation only
            base = max(base, float(np.linalg.norm(moved - want, axis=1).max()))
            gap = max(gap, float(rig.joint_gaps(U).max()))
            herr = max(herr, float(np.abs(rig.handle_positions(U) - bc).max()))
        gaps.append(gap)
        rows.append([short, motion_name, "one-joint layer", str(La.n_mesh + Lb.n_mesh),
                     f"{1000 * pre:.1f}", f"{1000 * frame:.3f}", "-", "-", f"{herr:.1e}",
                     "-", "-", "-", "-", "-", f"{gap:.1e}", f"{err:.2e} ({base:.2f})"])
    return rows, gaps


def bary_map(V, F, pts):
    from livesketch.deform.locate import nearest_in_mesh

    t, b, _ = nearest_in_mesh(V, F, pts)
    return F[t], b


def residuals(strokes_rest, strokes_frames):
    """(frames, strokes) residual matrix."""
    return np.array([[procrustes_residual(r, f[s]) for s, r in enumerate(strokes_rest)]
                     for f in strokes_frames])


def run_igl(V, F, b, targets):
    import igl

    data = igl.ARAPData()
    data.max_iter = 10
    t0 = time.perf_counter()
    igl.arap_precomputation(V, F.astype(np.int64), 2, b.astype(np.int32), data)
    pre = time.perf_counter() - t0
    U = V.copy()
    out, times = [], []
    for bc in targets:
        t0 = time.perf_counter()
        U = igl.arap_solve(bc, data, U)
        times.append(time.perf_counter() - t0)
        out.append(np.asarray(U)[:, :2].copy())
    return pre, float(np.mean(times)), out


def run_ours(rig, targets):
    out, times = [], []
    for bc in targets:
        t0 = time.perf_counter()
        U = rig.solve(bc)
        times.append(time.perf_counter() - t0)
        out.append(U)
    return float(np.mean(times)), out


def row(cells):
    return " | ".join(cells)


def main() -> int:
    if not DATA.is_dir():
        print(f"benchmark material missing: {DATA}")
        return 1
    load_start = os.getloadavg()[0]
    header = ["sketch", "motion", "method", "verts", "pre ms", "frame ms", "igl/ours pre",
              "igl/ours frame", "handle err", "res mean", "res max", "rigid-stroke res max",
              "MIPS mean", "MIPS max", "joint gap", "follow err (translate only)"]
    lines = [row(header), row(["---"] * len(header))]
    bars = {"speedup": [], "frame_ms_2500": [], "reweight_ms": [], "rigid_ratio": [],
            "handle_err": [], "joint_gap": []}
    for name in SKETCHES:
        sk = load_svg(DATA / name)
        strokes = [np.asarray(s.points, dtype=np.float64) for s in sk.strokes]
        closed = [bool(s.closed) for s in sk.strokes]
        widths = np.array([s.width for s in sk.strokes])
        allp = np.vstack(strokes)
        lengths = [np.linalg.norm(np.diff(p, axis=0), axis=1).sum() for p in strokes]
        rigid_s = int(np.argmax(lengths))
        radius = max(float(widths.max()), 0.025 * float(np.hypot(*np.ptp(allp, axis=0))))
        if name in INSIDE:
            # handles inside the drawing, away from the rigidity stroke
            seed = np.array([INSIDE[name]])
            V, F = build_mesh(strokes, widths, vertex_budget=BUDGET, closed=closed,
                              fill_points=seed)
            gap = np.min(np.linalg.norm(V[:, None] - strokes[rigid_s][None], axis=2), axis=1)
            pool = V[gap > 4 * radius]
        else:
            V, F = build_mesh(strokes, widths, vertex_budget=BUDGET, closed=closed)
            # handles on the other strokes, so the rigidity stroke is driven through the
            # mesh (the bird's body in the paper's Fig. 7)
            pool = np.vstack([p for s, p in enumerate(strokes) if s != rigid_s] or strokes)
        size = float(np.max(V.max(0) - V.min(0)))
        h = SAMPLE_SPACING_EDGES * mean_edge_length(V, F)
        samples = [resample_stroke(p, h, c) for p, c in zip(strokes, closed, strict=True)]
        drawn = [merge_with_samples(p, s, c)
                 for p, s, c in zip(strokes, samples, closed, strict=True)]
        maps = [bary_map(V, F, d) for d in drawn]
        hp = pool[farthest_points(pool, N_HANDLES)]
        b = np.unique(np.argmin(np.linalg.norm(V[None] - hp[:, None], axis=2), axis=1))
        H = V[b]
        short = Path(name).stem.split("_")[-1] if "openmoji" in name else "qd-" + \
            Path(name).stem.split("_")[0]
        for motion_name, motion in (("wave", wave), ("flap", flap)):
            targets = motion(H, size)
            results = {}
            pre, frame, Ulist = run_igl(V, F, b, targets)
            results["libigl"] = (pre, frame, Ulist,
                                 [[np.einsum("nk,nkd->nd", w, U[v]) for v, w in maps]
                                  for U in Ulist], None)
            t0 = time.perf_counter()
            rig_plain = precompute(V, F, H)
            pre = time.perf_counter() - t0
            frame, Us = run_ours(rig_plain, targets)
            Ulist = [U[0] for U in Us]
            results["plain"] = (pre, frame, Ulist,
                                [[np.einsum("nk,nkd->nd", w, U[v]) for v, w in maps]
                                 for U in Ulist], rig_plain)
            rig_s, info = build_rig_same_mesh(V, F, strokes, closed, H, samples, drawn, radius)
            t0 = time.perf_counter()
            rig_s.set_rigidity(np.ones(len(strokes)))
            pre = time.perf_counter() - t0 + rig_s.build_seconds
            frame, Us = run_ours(rig_s, targets)
            results["strokes"] = (pre, frame, [U[0][: len(V)] for U in Us],
                                  [[stroke_points(rig_s, info, U, s) for s in range(len(strokes))]
                                   for U in Us], rig_s)
            rr = np.ones(len(strokes))
            t0 = time.perf_counter()
            rig_s.prepare_rigidity([rigid_s])  # the stroke is picked before the drag
            prepare = time.perf_counter() - t0
            drag = []
            for value in (2.0, 5.0, 10.0):  # a slider drag, every event a low-rank update
                rr[rigid_s] = value
                t0 = time.perf_counter()
                rig_s.set_rigidity(rr)
                drag.append(time.perf_counter() - t0)
            frame_drag, Us = run_ours(rig_s, targets)  # no refactor after the release
            results["rigid x10"] = (max(drag), frame_drag, [U[0][: len(V)] for U in Us],
                                    [[stroke_points(rig_s, info, U, s)
                                      for s in range(len(strokes))] for U in Us], rig_s)
            t0 = time.perf_counter()
            rig_s.refactor()  # optional, at an idle moment: drops the caches too
            idle = time.perf_counter() - t0
            rr[rigid_s] = 2.0  # a drag on a stroke that was not prepared
            t0 = time.perf_counter()
            rig_s.set_rigidity(rr)
            unprepared = time.perf_counter() - t0
            bars["reweight_ms"].append((len(V), 1000 * prepare, 1000 * max(drag),
                                        1000 * unprepared, 1000 * idle, 1000 * frame_drag))
            igl_pre, igl_frame = results["libigl"][0], results["libigl"][1]
            rig_res = {}
            for method, (pre, frame, Umesh, sframes, _rig) in results.items():
                res = residuals(drawn, sframes)
                herr = max(float(np.abs(U[b] - bc).max()) for U, bc in zip(Umesh, targets,
                                                                          strict=True))
                m = np.array([mips(V, F, U) for U in Umesh])
                finite = m[np.isfinite(m)]
                flipped = int(np.sum(~np.isfinite(m)))
                rig_res[method] = float(res[:, rigid_s].max())
                ratio_pre = "-" if method == "libigl" else f"{igl_pre / pre:.2f}"
                ratio_frame = "-" if method == "libigl" else f"{igl_frame / frame:.1f}"
                mips_max = f"{finite.max():.3f}" + (f" ({flipped} flipped)" if flipped else "")
                lines.append(row([short, motion_name, method, str(len(V)), f"{1000 * pre:.1f}",
                                  f"{1000 * frame:.3f}", ratio_pre, ratio_frame, f"{herr:.1e}",
                                  f"{res.mean():.2e}", f"{res.max():.2e}",
                                  f"{rig_res[method]:.2e}", f"{finite.mean():.4f}", mips_max,
                                  "-", "-"]))
                if method != "libigl":
                    bars["speedup"].append((method, igl_frame / frame))
                    bars["handle_err"].append(herr)
                if method == "plain":
                    bars["frame_ms_2500"].append((len(V), 1000 * frame))
            bars["rigid_ratio"].append(rig_res["rigid x10"] / rig_res["plain"])
            # layers: left / right halves of the drawing, auto joints
            cx = np.median(allp[:, 0])
            layer = [0 if p[:, 0].mean() < cx else 1 for p in strokes]
            t0 = time.perf_counter()
            rig_l, info_l = build_rig(strokes, H, layers=layer, closed=closed, widths=widths,
                                      vertex_budget=BUDGET)
            pre = time.perf_counter() - t0
            frame, Us = run_ours(rig_l, targets)
            gap = max((rig_l.joint_gaps(U).max() if len(rig_l.joints) else 0.0) for U in Us)
            herr = max(float(np.abs(rig_l.handle_positions(U) - bc).max())
                       for U, bc in zip(Us, targets, strict=True))
            sf = [[stroke_points(rig_l, info_l, U, s) for s in range(len(strokes))] for U in Us]
            res = residuals([info_l["mapping"][s][3] for s in range(len(strokes))], sf)
            nverts = sum(L.n_mesh for L in rig_l.layers)
            lines.append(row([short, motion_name, f"layers ({len(rig_l.joints)} joints)",
                              str(nverts), f"{1000 * pre:.1f}", f"{1000 * frame:.3f}", "-", "-",
                              f"{herr:.1e}", f"{res.mean():.2e}", f"{res.max():.2e}", "-", "-",
                              "-", f"{gap:.1e}", "-"]))
            bars["joint_gap"].append(gap)
        rows, gaps = one_joint_rows(short, strokes, closed, widths, layer, size)
        lines += [row(r) for r in rows]
        bars["joint_gap"] += gaps
    print("\n".join(lines))
    print()
    sp = [s for _, s in bars["speedup"]]
    print(f"frame speed-up over libigl (10 iterations): min {min(sp):.1f}x, "
          f"median {np.median(sp):.1f}x")
    fm = bars["frame_ms_2500"]
    print("plain frame ms by mesh size: " + ", ".join(f"{v}v {t:.3f}" for v, t in fm))
    print("rigidity slider ms (verts: prepare on stroke pick or rig build / slowest prepared "
          "drag event / first event on an unprepared stroke / optional idle refactor / "
          "frame ms after the drag, no refactor): "
          + ", ".join(f"{v}v {p:.1f}/{a:.1f}/{b:.1f}/{c:.1f}/{d:.2f}"
                      for v, p, a, b, c, d in bars["reweight_ms"]))
    print(f"rigid x10 / plain residual of that stroke: max {max(bars['rigid_ratio']):.3f}, "
          f"all {[round(r, 3) for r in bars['rigid_ratio']]}")
    print(f"handle error max {max(bars['handle_err']):.1e}; "
          f"joint gap max {max(bars['joint_gap']):.1e}")
    print(f"machine load average (1 min) at start {load_start:.1f}, "
          f"at end {os.getloadavg()[0]:.1f}, {os.cpu_count()} cores")
    return 0


def build_rig_same_mesh(V, F, strokes, closed, H, samples, drawn, radius):
    """Stroke-preserving rig on the benchmark's mesh (the same V, F as libigl's).

    Strokes within the dilation ``radius`` of each other are tied by contact triangles,
    as :func:`build_rig` does.
    """
    from livesketch.deform.layers import LayeredRig, LayerMesh
    from livesketch.deform.strokes import segment_frames

    t0 = time.perf_counter()
    layer = LayerMesh(V, F, samples, list(range(len(strokes))), list(closed), contact=radius)
    rig = LayeredRig([layer], H)
    rig.build_seconds = time.perf_counter() - t0
    mapping, off = {}, len(V)
    for s, (smp, d, c) in enumerate(zip(samples, drawn, closed, strict=True)):
        seg, coords = segment_frames(d, smp, c)
        mapping[s] = ("segments", 0, (seg + off, coords), d)
        off += len(smp)
    # build_seconds includes one factorisation; the caller's set_rigidity adds another,
    # so report only the construction
    return rig, {"mapping": mapping}


if __name__ == "__main__":
    sys.exit(main())
