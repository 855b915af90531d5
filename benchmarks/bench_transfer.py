"""Control-point transfer benchmark: one table, ours beside what a user would otherwise use.

Rows:

- GrabCut outline vs the DAVIS first-frame masks (``../shared/data/masks``), IoU per clip.
  Points are "clicked" automatically: spread over the eroded mask by farthest-point
  sampling (8 points, as a user covers an object, requirement R1). Alternative: plain
  OpenCV GrabCut from the same grown box (``GC_INIT_WITH_RECT``), largest component.
  Ours is given frame 1 as well (the motion cue); a second row is ours on frame 0 alone.
  Bar: median IoU >= 0.80.
- Mapping exactness: the sketch outline is a similarity image (rotated, scaled, moved,
  resampled from another start) of a real GrabCut outline; max error of the mapped
  points. Alternative: placing points by their relative position in the bounding boxes.
  Bar: <= 1 px.
- Sketch outline on the OpenMoji drawings: IoU with the filled line art, raster outline
  vs an active contour (scikit-image snake shrunk from the bounding ellipse); time.
- End to end (``--pipeline OUT_DIR``): the bundled fish, the OpenMoji heart on pillow.mp4
  and the swan on blackswan.mp4: seconds per stage, a GIF and a contact sheet of 6 frames
  each in OUT_DIR, and the temporal smoothness: mean second difference of the deformed
  stroke points over that of the handle targets (bar: <= 1.0); beside it, the frames on
  which the targets' own arrangement folds over (tracks crossing each other, where the
  drawing has to fold too) and the ratio over the frames away from them; and the same
  ratio for the rest strokes carried by each frame's least-squares affine fit of the
  targets (no deformation at all): a drawing spread wider than its handles exceeds 1.0
  there under any rotation or scaling, so this is the part the geometry alone gives;
  and the ratio of a pure rotation of the drawing about its handles' centre (the same
  for every sequence of angles), which a pipeline that gives back rigid motions exactly
  cannot go below on a rotating object.

Run: ``python benchmarks/bench_transfer.py`` (``--quick`` for two clips only).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import cv2
import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
DATA = REPO.parent / "shared" / "data"

from livesketch.io.sketch_file import load_sketch  # noqa: E402
from livesketch.transfer.folds import fold_report  # noqa: E402
from livesketch.transfer.mapping import transfer_points  # noqa: E402
from livesketch.transfer.sketch_contour import RESOLUTION, sketch_contour  # noqa: E402
from livesketch.transfer.video_contour import (  # noqa: E402
    _grown_box,
    polygon_mask,
    video_object_contour,
)

CLIPS = ["blackswan", "goat", "kite-surf", "dance-twirl", "libby"]


def first_frames(name: str, n: int = 2) -> list[np.ndarray]:
    """The clip's first ``n`` frames, RGB."""
    cap = cv2.VideoCapture(str(DATA / "videos" / f"{name}.mp4"))
    out = []
    for _ in range(n):
        ok, frame = cap.read()
        if not ok:
            raise SystemExit(f"cannot read {name}.mp4")
        out.append(np.ascontiguousarray(frame[..., ::-1]))
    cap.release()
    return out


def clicked_points(mask: np.ndarray, k: int = 8) -> np.ndarray:
    """k points inside the eroded mask, spread by farthest-point sampling from its centre."""
    eroded = cv2.erode(mask.astype(np.uint8), np.ones((15, 15), np.uint8))
    ys, xs = np.nonzero(eroded)
    cand = np.column_stack([xs, ys]).astype(np.float64)
    chosen = [int(np.argmin(((cand - cand.mean(0)) ** 2).sum(1)))]
    dist = ((cand - cand[chosen[0]]) ** 2).sum(1)
    for _ in range(k - 1):
        i = int(np.argmax(dist))
        chosen.append(i)
        dist = np.minimum(dist, ((cand - cand[i]) ** 2).sum(1))
    return cand[chosen]


def plain_grabcut(frame: np.ndarray, pts: np.ndarray) -> np.ndarray:
    h, w = frame.shape[:2]
    x0, y0, x1, y1 = _grown_box(pts, 0.15, w, h)
    mask = np.zeros((h, w), np.uint8)
    bgd, fgd = np.zeros((1, 65)), np.zeros((1, 65))
    cv2.setRNGSeed(0)
    cv2.grabCut(np.ascontiguousarray(frame[..., ::-1]), mask, (x0, y0, x1 - x0, y1 - y0),
                bgd, fgd, 5, cv2.GC_INIT_WITH_RECT)
    fg = ((mask == cv2.GC_FGD) | (mask == cv2.GC_PR_FGD)).astype(np.uint8)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(fg)
    if n <= 1:
        return np.zeros((h, w), bool)
    region = (labels == 1 + np.argmax(stats[1:, cv2.CC_STAT_AREA])).astype(np.uint8)
    contours, _ = cv2.findContours(region, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    out = np.zeros((h, w), np.uint8)
    cv2.drawContours(out, contours, -1, 1, -1)
    return out.astype(bool)


def iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max((a | b).sum(), 1))


def grabcut_rows(clips: list[str]) -> tuple[list[tuple], dict]:
    rows, ours_all, still_all, outlines = [], [], [], {}
    for name in clips:
        truth = cv2.imread(str(DATA / "masks" / name / "00000.png"), cv2.IMREAD_GRAYSCALE) > 0
        frame, neighbour = first_frames(name)
        pts = clicked_points(truth)
        t0 = time.perf_counter()
        ours = video_object_contour(frame, pts, neighbour_frame=neighbour)
        t_ours = time.perf_counter() - t0
        # The same without the motion cue (frame 0 alone), to show what motion adds.
        still_all.append(iou(video_object_contour(frame, pts).mask, truth))
        t0 = time.perf_counter()
        plain = plain_grabcut(frame, pts)
        t_plain = time.perf_counter() - t0
        a, b = iou(ours.mask, truth), iou(plain, truth)
        ours_all.append(a)
        outlines[name] = (ours.contour, pts)
        rows.append((f"GrabCut IoU {name}", f"{a:.3f}", f"{b:.3f}", _ratio(a, b),
                     f"{t_ours:.2f}s vs {t_plain:.2f}s"))
    med = float(np.median(ours_all))
    rows.append(("GrabCut IoU median (bar >= 0.80)", f"{med:.3f}",
                 f"{np.median([float(r[2]) for r in rows]):.3f}",
                 _ratio(med, np.median([float(r[2]) for r in rows])),
                 "met" if med >= 0.80 else "MISSED"))
    still = float(np.median(still_all))
    rows.append(("GrabCut IoU median, frame 0 only (no motion)", f"{still:.3f}",
                 rows[-1][2], _ratio(still, float(rows[-1][2])),
                 " ".join(f"{v:.3f}" for v in still_all)))
    return rows, outlines


def bbox_mapping(video_c: np.ndarray, sketch_c: np.ndarray, pts: np.ndarray) -> np.ndarray:
    vlo, vhi = video_c.min(0), video_c.max(0)
    slo, shi = sketch_c.min(0), sketch_c.max(0)
    return slo + (pts - vlo) / (vhi - vlo) * (shi - slo)


def _densify(poly: np.ndarray, k: int) -> np.ndarray:
    """The same closed curve with k - 1 extra vertices on every edge."""
    u = np.arange(k)[None, :, None] / k
    return (poly[:, None, :] * (1 - u) + np.roll(poly, -1, axis=0)[:, None, :] * u).reshape(-1, 2)


def mapping_rows(outlines: dict) -> list[tuple]:
    rows = []
    rng = np.random.default_rng(0)
    worst_ours, worst_alt = 0.0, 0.0
    for contour, pts in outlines.values():
        for angle, scale in ((0.0, 0.15), (0.5, 0.1), (2.4, 0.3)):
            c, s = np.cos(angle), np.sin(angle)
            lin = scale * np.array([[c, -s], [s, c]])
            shift = rng.uniform(-20, 20, 2)
            # Another start point and another vertex density: what a different tracer gives.
            start = int(rng.integers(len(contour)))
            sketch = _densify(np.roll(contour, -start, axis=0), 3) @ lin.T + shift
            truth = pts @ lin.T + shift
            mapped = transfer_points(contour, sketch, pts).sketch_points
            # Errors in sketch units of a sketch drawn at video scale (/ scale): pixels.
            e_ours = float(np.abs(mapped - truth).max()) / scale
            e_alt = float(np.abs(bbox_mapping(contour, sketch, pts) - truth).max()) / scale
            worst_ours, worst_alt = max(worst_ours, e_ours), max(worst_alt, e_alt)
    rows.append(("mapping max error, px (bar <= 1)", f"{worst_ours:.3f}", f"{worst_alt:.1f}",
                 _ratio(worst_ours, worst_alt), "met" if worst_ours <= 1.0 else "MISSED"))
    return rows


def _snake_outline(strokes, widths, closed) -> np.ndarray:
    from skimage.filters import gaussian
    from skimage.segmentation import active_contour

    allp = np.vstack(strokes)
    lo, hi = allp.min(0), allp.max(0)
    px = (RESOLUTION - 1) / float(np.max(hi - lo))
    pad = 20
    shape = (int((hi[1] - lo[1]) * px) + 2 * pad + 1, int((hi[0] - lo[0]) * px) + 2 * pad + 1)
    origin = lo - pad / px
    ink = np.zeros(shape, np.uint8)
    for p, w, c in zip(strokes, widths, closed, strict=True):
        q = np.round((p - origin) * px).astype(np.int32)[:, None]
        cv2.polylines(ink, [q], bool(c), 1, max(1, int(round(w * px))))
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    init = np.column_stack([shape[0] / 2 + (shape[0] / 2 - 2) * np.sin(t),
                            shape[1] / 2 + (shape[1] / 2 - 2) * np.cos(t)])
    snake = active_contour(gaussian(ink.astype(float), 3), init, alpha=0.01, beta=0.5,
                           gamma=0.01, w_line=5, w_edge=0, max_num_iter=2500,
                           boundary_condition="periodic")
    return snake[:, ::-1] / px + origin


def sketch_rows() -> list[tuple]:
    ious_r, ious_s, t_r, t_s = [], [], 0.0, 0.0
    files = sorted((DATA / "sketches" / "openmoji").glob("*.svg"))
    wins = 0
    for f in files:
        sk = load_sketch(f)
        strokes = [s.points for s in sk.strokes]
        widths = [s.width for s in sk.strokes]
        closed = [s.closed for s in sk.strokes]
        t0 = time.perf_counter()
        raster = sketch_contour(strokes, widths, (sk.width, sk.height), closed)
        t_r += time.perf_counter() - t0
        t0 = time.perf_counter()
        snake = _snake_outline(strokes, widths, closed)
        t_s += time.perf_counter() - t0
        # Reference silhouette: the closed subpaths filled, the ink drawn, holes filled.
        scale, size = 8.0, (int(sk.height * 8) + 1, int(sk.width * 8) + 1)
        ref = np.zeros(size, np.uint8)
        for p, w, c in zip(strokes, widths, closed, strict=True):
            q = np.round(p * scale).astype(np.int32)[:, None]
            if c:
                cv2.fillPoly(ref, [q], 1)
            cv2.polylines(ref, [q], bool(c), 1, max(1, int(round(w * scale))))
        flood = ref.copy()
        cv2.floodFill(flood, np.zeros((size[0] + 2, size[1] + 2), np.uint8), (0, 0), 2)
        ref = flood != 2
        a = iou(polygon_mask(raster * scale, size[1], size[0]), ref)
        b = iou(polygon_mask(snake * scale, size[1], size[0]), ref)
        ious_r.append(a)
        ious_s.append(b)
        wins += a > b
    a, b = float(np.mean(ious_r)), float(np.mean(ious_s))
    return [
        (f"sketch outline IoU, OpenMoji mean ({len(files)})", f"{a:.3f}", f"{b:.3f}",
         _ratio(a, b), f"raster better on {wins}/{len(files)}"),
        ("sketch outline time per drawing, ms", f"{1000 * t_r / len(files):.0f}",
         f"{1000 * t_s / len(files):.0f}", _ratio(t_r, t_s), ""),
    ]


PILLOW_POINTS = [(150, 140), (270, 210), (40, 210), (185, 420), (160, 280), (80, 340),
                 (250, 320), (110, 170)]


def _pairs(work: Path) -> list[tuple[str, Path, Path, Path]]:
    """(name, video, sketch, points) for the end-to-end runs; points files go in ``work``."""
    import json

    fish = REPO / "examples" / "fish"
    pairs = [("fish (example)", fish / "video.mp4", fish / "sketch.svg", fish / "points.json")]
    pillow = work / "pillow_points.json"
    pillow.write_text(json.dumps({"points": [
        {"id": i, "frame": 0, "x": float(x), "y": float(y)}
        for i, (x, y) in enumerate(PILLOW_POINTS)]}))
    pairs.append(("heart on pillow", DATA / "videos" / "pillow.mp4",
                  DATA / "sketches" / "openmoji" / "2764_heart.svg", pillow))
    truth = cv2.imread(str(DATA / "masks" / "blackswan" / "00000.png"), cv2.IMREAD_GRAYSCALE) > 0
    swan = work / "blackswan_points.json"
    swan.write_text(json.dumps({"points": [
        {"id": i, "frame": 0, "x": float(x), "y": float(y)}
        for i, (x, y) in enumerate(clicked_points(truth))]}))
    pairs.append(("swan on blackswan", DATA / "videos" / "blackswan.mp4",
                  DATA / "sketches" / "openmoji" / "1F9A2_swan.svg", swan))
    return pairs


def _second_difference(x: np.ndarray, where: np.ndarray | None = None) -> float:
    """Mean |x[t+1] - 2 x[t] + x[t-1]| over points and frames (t in ``where``, (T-2,))."""
    d = np.linalg.norm(np.diff(x, 2, axis=0), axis=-1)
    return float((d if where is None else d[where]).mean())


def rest_handles(geo) -> np.ndarray:
    """Where the handles rest, (H, 2): their targets on the reference frame, frame 0 here
    (no displacement yet, no adjustment). ``geo.handle_vertices`` name the mesh vertex
    nearest each handle only (a handle sits inside a triangle, up to 0.8 px off one)."""
    return geo.handle_targets[0]


def affine_carried(geo) -> np.ndarray:
    """The rest strokes carried by the least-squares affine map of the handles' rest
    positions onto each frame's targets (T, N, 2): no mesh, no deformation.

    A drawing spread wider than its handles has larger second differences than the
    handles under any rotation or scaling, so the smoothness ratio of this motion is
    the part of the pipeline's ratio that the geometry alone gives.
    """
    rest = rest_handles(geo)
    ones = np.ones((len(rest), 1))
    # One least-squares solve for every frame: [rest 1] @ A_t = targets_t, A_t (3, 2).
    rhs = np.concatenate(list(geo.handle_targets), axis=1)  # (H, 2T)
    maps = np.linalg.lstsq(np.hstack([rest, ones]), rhs, rcond=None)[0]
    carried = np.hstack([geo.rest_points, np.ones((len(geo.rest_points), 1))]) @ maps
    return carried.reshape(len(geo.rest_points), -1, 2).transpose(1, 0, 2)


def rotation_ratio(geo) -> float:
    """The smoothness ratio of a rigid rotation of the whole drawing about the handles'
    centroid, by any sequence of angles: the floor the bar meets on this drawing.

    Every point's second difference is ``(R_{t+1} - 2 R_t + R_{t-1}) (x - c)``, and a sum
    of rotations is a rotation times a scale, so it is ``s_t |x - c|``: the ratio is
    the strokes' mean distance from ``c`` over the handles'. A pipeline that gives back
    rigid motions exactly (the deformation's tests ask it to) has this ratio on them.
    """
    rest = rest_handles(geo)
    c = rest.mean(axis=0)
    return float(np.linalg.norm(geo.rest_points - c, axis=1).mean()
                 / np.linalg.norm(rest - c, axis=1).mean())


def contact_sheet(gif: Path, video: Path, out: Path) -> None:
    """Six frames, each the video frame beside the animation frame, as one PNG."""
    import imageio.v3 as iio

    anim = iio.imread(gif, index=None)
    cap = cv2.VideoCapture(str(video))
    frames = []
    while True:
        ok, f = cap.read()
        if not ok:
            break
        frames.append(f[..., ::-1])
    cap.release()
    tiles = []
    for i in np.linspace(0, len(anim) - 1, 6).round().astype(int):
        a = _fit_height(anim[i][..., :3], 220)
        v = _fit_height(frames[min(i, len(frames) - 1)], 220)
        cv2.putText(a, f"frame {i}", (6, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (200, 0, 0), 2)
        tiles.append(np.hstack([v, a]))
    w = max(t.shape[1] for t in tiles)
    tiles = [np.pad(t, ((0, 4), (0, w - t.shape[1] + 4), (0, 0)), constant_values=255)
             for t in tiles]
    iio.imwrite(out, np.vstack([np.hstack(tiles[k:k + 2]) for k in (0, 2, 4)]))


def _fit_height(im: np.ndarray, h: int) -> np.ndarray:
    s = h / im.shape[0]
    return cv2.resize(np.ascontiguousarray(im), (max(1, int(im.shape[1] * s)), h))


def pipeline_rows(out_dir: Path) -> list[tuple]:
    from livesketch.io.writers import ExportOptions, write_animation
    from livesketch.pipeline import run_pipeline
    from livesketch.project_builder import project_from_files

    rows = []
    for name, video, sketch, points in _pairs(out_dir):
        t0 = time.perf_counter()
        project = project_from_files(video, sketch, points)
        t_load = time.perf_counter() - t0
        result = run_pipeline(project)
        stem = name.split()[0]
        gif = out_dir / f"{stem}.gif"
        t0 = time.perf_counter()
        write_animation(result.geometry, gif, options=ExportOptions(width=300))
        t_write = time.perf_counter() - t0
        sheet = out_dir / f"{stem}_sheet.png"
        contact_sheet(gif, video, sheet)
        sec = result.seconds
        geo = result.geometry
        ratio = _second_difference(geo.frames) / _second_difference(geo.handle_targets)
        # Where the targets' own arrangement folds over (tracks crossing), the drawing
        # must fold too; the ratio over the frames around which nothing folds tells
        # whether the pipeline itself amplifies jitter.
        folds = fold_report(geo.handle_targets).folded
        calm = ~(folds[:-2] | folds[1:-1] | folds[2:])
        calm_ratio = (
            _second_difference(geo.frames, calm) / _second_difference(geo.handle_targets, calm)
            if calm.any() else float("nan")
        )
        rows.append((
            f"e2e {name}: load/track/transfer/deform/write s",
            f"{t_load:.1f}/{sec['tracking']:.1f}/{sec['transfer']:.1f}/"
            f"{sec['deforming']:.1f}/{t_write:.1f}", "", "",
            f"{geo.n_frames} frames, sheet {sheet}",
        ))
        rows.append((f"smoothness ratio {name} (bar <= 1.0)", f"{ratio:.3f}", "", "",
                     "met" if ratio <= 1.0 else "MISSED"))
        carried = affine_carried(geo)
        carried_sd = _second_difference(carried)
        rows.append((f"  {name}: same ratio, strokes carried by the targets' affine fit",
                     f"{carried_sd / _second_difference(geo.handle_targets):.3f}", "", "",
                     f"deformed / carried {_second_difference(geo.frames) / carried_sd:.3f}"))
        rows.append((f"  {name}: same ratio for any rotation about the handles' centre",
                     f"{rotation_ratio(geo):.3f}", "", "",
                     "what an exact pipeline gives (rigid motions reproduced)"))
        rows.append((f"  {name}: frames whose targets fold over", f"{int(folds.sum())}",
                     "", "", f"of {geo.n_frames}; ratio on the {int(calm.sum())} "
                     f"second differences away from folds {calm_ratio:.3f}"))
        for note in result.notes:
            print(f"note ({name}): {note}", file=sys.stderr)
    return rows


def _ratio(a: float, b: float) -> str:
    return f"{a / b:.2f}" if b else "-"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="two clips only")
    parser.add_argument("--pipeline", metavar="OUT_DIR", type=Path,
                        help="also run the whole pipeline on three pairs; GIFs and contact "
                             "sheets go to OUT_DIR")
    args = parser.parse_args()
    if not DATA.exists():
        raise SystemExit(f"the real test material is absent: {DATA}")
    clips = CLIPS[:2] if args.quick else CLIPS
    rows, outlines = grabcut_rows(clips)
    rows += mapping_rows(outlines)
    rows += sketch_rows()
    if args.pipeline:
        args.pipeline.mkdir(parents=True, exist_ok=True)
        rows += pipeline_rows(args.pipeline)
    header = ("measure", "ours", "alternative", "ratio", "note")
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(5)]
    print("alternative: plain GrabCut (rect) / bounding-box mapping / active contour")
    for r in [header, tuple("-" * w for w in widths), *rows]:
        print(" | ".join(str(c).ljust(w) for c, w in zip(r, widths, strict=True)))


if __name__ == "__main__":
    main()
