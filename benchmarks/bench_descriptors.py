"""How well an appearance descriptor tells a labelled joint from what surrounds it.

The tracker's appearance term (the paper's 9x9 SIFT descriptor, ``tracking/descriptors.py``)
is what Eq. 1 judges candidates by. This probe asks of a descriptor the question that
decides whether it can carry that judgement: on the hand-labelled joints of DAVIS
``dog`` and ``horsejump-high`` (``../shared/data/joints``), with each joint's first
labelled frame as its query, what fraction of positions 15-45 px from the joint on its
other labelled frames look more like the query than the joint itself does (0 is a
perfect descriptor, 0.5 chance). Forty such positions per label, drawn with a fixed
seed; the same positions for every descriptor; labels within 30 px of the frame's border
are left out.

Beside ours: OpenCV's own descriptors at the given keypoint size (SIFT at larger sizes,
the learned VGG of Simonyan et al. and BinBoost, TEBLID, DAISY), the CIE Lab mean over a
17x17 window, and sums of two (each distance divided by its median over the clip's
distractors). Prints one table. Run: ``python benchmarks/bench_descriptors.py``.
"""

from __future__ import annotations

import sys
import time

import cv2
import joints_eval
import numpy as np

from livesketch.io.video import open_video

#: Distractors per label, and their distance from the joint, px.
N_OTHERS = 40
NEAR, FAR = 15.0, 45.0
#: Labels and distractors this far inside the frame only, px: the largest descriptors
#: here (TEBLID at size 24, DAISY at radius 15) would otherwise be cut by the border.
MARGIN = 30


def _keypoints(points, size: float) -> list:
    return [cv2.KeyPoint(float(x), float(y), size, 0.0) for x, y in points]


def _opencv(extractor, size: float):
    def describe(rgb, points):
        gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
        _, desc = extractor.compute(gray, _keypoints(points, size))
        return desc
    return describe


def _lab(radius: int):
    def describe(rgb, points):
        lab = cv2.blur(cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB).astype(np.float32),
                       (2 * radius + 1, 2 * radius + 1))
        xy = np.rint(np.asarray(points)).astype(int)
        return lab[xy[:, 1], xy[:, 0]]
    return describe


def descriptors() -> dict:
    """name -> (describe(rgb, points) -> (N, D) array, binary?)."""
    x = cv2.xfeatures2d
    return {
        "ours: SIFT 9x9 (size 1.5)": (_opencv(cv2.SIFT_create(), 1.5), False),
        "SIFT size 3": (_opencv(cv2.SIFT_create(), 3.0), False),
        "SIFT size 6": (_opencv(cv2.SIFT_create(), 6.0), False),
        "VGG-120 size 6": (_opencv(x.VGG_create(), 6.0), False),
        "VGG-120 size 12": (_opencv(x.VGG_create(), 12.0), False),
        "BinBoost-256 size 24": (_opencv(x.BoostDesc_create(), 24.0), True),
        "TEBLID-512 size 24": (_opencv(x.TEBLID_create(6.75, x.TEBLID_SIZE_512_BITS),
                                       24.0), True),
        "DAISY radius 15": (_opencv(x.DAISY_create(radius=15), 1.0), False),
        "Lab mean 17x17": (_lab(8), False),
    }


#: Sums of two entries of :func:`descriptors`, each distance over its clip median.
PAIRS = (("ours: SIFT 9x9 (size 1.5)", "Lab mean 17x17"),
         ("VGG-120 size 6", "Lab mean 17x17"))


def _distance(a: np.ndarray, b: np.ndarray, binary: bool) -> np.ndarray:
    if binary:
        return np.unpackbits(np.bitwise_xor(a, b), axis=-1).sum(-1).astype(np.float64)
    return ((a.astype(np.float64) - b.astype(np.float64)) ** 2).sum(-1)


def distances(name: str, describers: dict, seed: int = 0) -> dict[str, list[np.ndarray]]:
    """Per label: the query's distance to the joint (entry 0), then to each distractor."""
    clip = joints_eval.load_clip(name)
    out: dict[str, list[np.ndarray]] = {d: [] for d in describers}
    rng = np.random.default_rng(seed)
    with open_video(joints_eval.DATA / "videos" / f"{name}.mp4") as video:
        frames = {int(f): video.frame(int(f)) for f in clip.frames}
        h, w = video.height, video.width
    def inside(xy) -> bool:  # 30 px in: every descriptor here has its whole support
        return bool(np.all((xy > MARGIN) & (xy < (w - MARGIN, h - MARGIN))))

    for j, f0, query in clip.queries():
        if not inside(query):
            continue
        for k, f in enumerate(clip.frames):
            if f <= f0 or not clip.visible[k, j] or not inside(clip.gt[k, j]):
                continue
            truth = clip.gt[k, j]
            angle = rng.uniform(0, 2 * np.pi, 3 * N_OTHERS)
            r = rng.uniform(NEAR, FAR, 3 * N_OTHERS)
            others = truth + np.column_stack([np.cos(angle) * r, np.sin(angle) * r])
            keep = [inside(xy) for xy in others]
            at = np.vstack([truth, others[keep][:N_OTHERS]])
            for d, (describe, binary) in describers.items():
                q = describe(frames[f0], [query])
                desc = describe(frames[int(f)], at)
                out[d].append(_distance(desc, q[0][None], binary))
    return out


def fraction_closer(rows: list[np.ndarray]) -> float:
    """Mean over labels of the fraction of distractors nearer the query than the joint."""
    return float(np.mean([np.mean(r[1:] < r[0]) for r in rows]))


def main() -> int:
    clips = [c for c in joints_eval.CLIPS if joints_eval.available(c)]
    if not clips:
        print(f"skipped: the labelled clips are not in {joints_eval.DATA}")
        return 0
    describers = descriptors()
    table: dict[str, list[float]] = {}
    for name in clips:
        t0 = time.perf_counter()
        rows = distances(name, describers)
        for d in describers:
            table.setdefault(d, []).append(fraction_closer(rows[d]))
        scale = {d: np.median(np.concatenate([r[1:] for r in rows[d]])) for d in rows}
        for a, b in PAIRS:
            summed = [ra / scale[a] + rb / scale[b] for ra, rb in zip(rows[a], rows[b],
                                                                    strict=True)]
            table.setdefault(f"{a} + {b}", []).append(fraction_closer(summed))
        print(f"[{name} took {time.perf_counter() - t0:.1f} s]", file=sys.stderr)
    ours = table["ours: SIFT 9x9 (size 1.5)"]
    head = ["descriptor"] + [f"{c}: closer than the joint" for c in clips] + \
        [f"{c}: / ours" for c in clips]
    lines = [[d] + [f"{v:.3f}" for v in vals] + [f"{v / o:.2f}" for v, o in
                                                 zip(vals, ours, strict=True)]
             for d, vals in table.items()]
    widths = [max(len(r[i]) for r in [head] + lines) for i in range(len(head))]
    for r in [head, ["-" * n for n in widths]] + lines:
        print(" | ".join(c.ljust(n) for c, n in zip(r, widths, strict=True)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
