"""Tracking quality, interaction cost, speed and memory: ours beside OpenCV's KLT.

KLT is ``cv2.calcOpticalFlowPyrLK`` frame to frame (winSize 21, maxLevel 3) on the same
points; a point is reported visible where its flow status is 1. In one run:

- synthetic clips with exact ground truth (``livesketch.tracking.synthetic``): a
  deforming textured object over a scikit-image photo, a bar occluding points for about
  7 frames, two look-alike discs crossing. TAP-Vid metrics (query frame excluded):
  ``delta_avg`` (mean over 1, 2, 4, 8, 16 px of the fraction of visible ground-truth
  positions within the threshold), median error over visible frames, occlusion accuracy,
  average Jaccard (positions and visibility together; also with the visibility rule
  before ``report_consistent``); and whether the look-alikes swap or collapse (also for
  the look-alike pair alone); beside them, ``1 - delta_avg`` of KLT (the most any
  tracker can lead it by on this clip) and both trackers' ``delta_avg`` on the frames
  after each point's first occlusion, where finding the point again is what counts;
- a walking body on two look-alike legs that swing 35 degrees either way and cross, at
  one, two and three times the speed (``synthetic.limb_clip``): ``delta_avg`` over all
  points, the legs and the body, Eq. 1's own path on the legs beside the one forced
  through the candidates within 4 px of the truth (``joints_eval.judge_targets``),
  whether the leg tips stay apart, average Jaccard (and with ``report_consistent``
  off), and the edits of the 4 px oracle below (where it
  stops at its limit with frames still off, it says so); the tracker was not tuned on
  it;
- two look-alike discs that meet and turn back (``synthetic.bounce_clip``, 12
  configurations of size, length and how far they overlap): whether each keeps its
  identity, also with ``crossing_by_looks`` off;
- the same look-alike pairs (36) and bounces (24) at sizes, lengths and seeds the
  crossing rules were not written against (``variants``): how many keep their
  identities without collapsing, and what the others did; and the synthetic object and
  the limb clip (at 1x and 2x) at 256x192 and 400x300 with seeds 2 and 3, their mean
  delta_avg and average Jaccard; on each, how much longer a track's one-frame step is
  than the truth's at most (where the drawing kicks), median and largest over the
  variants;
- real DAVIS clips of ``../shared/data`` with masks: 20 points picked on frame 0 by
  ``goodFeaturesToTrack`` inside the mask eroded by 8 px; the fraction of visible
  tracked positions inside the mask dilated by 5 px; beside it, the fraction of
  positions each tracker reports visible and the fraction of all positions (visible or
  not) inside the mask, so hiding doubtful frames cannot pass for tracking them;
- hand-labelled animal joints (BADJA labels of DAVIS ``dog`` and ``horsejump-high``,
  ``../shared/data/joints``; scoring in ``benchmarks/joints_eval.py``): PCK-T with no
  edits, candidate recall within 4 px, 8 px and the PCK-T radius (all sources, then each
  source alone, then with the optional dense-flow chains), Eq. 1's own path on each
  point's candidates beside the cheapest one forced through the candidates near the
  labels, with both energies by term (``joints_eval.judge``), the fraction of labelled
  visible joints reported visible (of those shown, how many are right; of those hidden,
  how many are off; and whether the app's lost-point notes point at points that are
  off, ``joints_eval.lost_notes``), the Jaccard of positions and visibility at the PCK-T
  radius (the joints labelled hidden count too; also with ``report_consistent`` off),
  30 drags one at a time (each on the worst label) with what they did to the other
  points' labels and frames (also with ``keep_untouched`` off), and the oracle user's
  edits per point per 100 frames (drag every point that is off on its worst labelled
  frame, re-solve, repeat; KLT restarted from each drag), then ten 3 px nudges in that
  session and in a new one with the same keyframes (a reopened project), with and
  without the shown tracks adopted, counting the other points they moved; the oracle
  also with the optional sources switched on and with no tracker at all (the keyframes
  linearly interpolated, ``joints_eval.interpolated``: what keyframing by hand costs);
  and 90% bootstrap
  intervals (joints resampled) of PCK-T and of ours minus KLT, with KLT at 15 and 31 px
  windows and dense-flow tracking (DIS, Farneback) beside it: what these few labels can
  resolve;
- a real clip's speed: goat.mp4, 20 points from ``goodFeaturesToTrack`` in its mask,
  cold seconds per frame, and the re-solve after one drag (median and worst of 8);
- an oracle user on a 150-frame synthetic clip: while a visible frame is more than 4 px
  off, drag the worst frame of the worst point to the ground truth and re-solve; edits
  per point per 100 frames, and the re-solve time per edit (KLT has no edit: its
  "edits" column restarts KLT from the corrected frame, the usual manual workaround);
- seconds per frame for 20 points at 854x480, cold (new session) and warm (every point
  re-solved from the session's caches);
- peak RSS tracking 10 points through a 1000-frame 1080p video generated on the fly
  (run in a child process so the figure is its own).

Run: ``python benchmarks/bench_tracking.py [--quick]``. Timings are wall-clock on whatever
else the machine runs; the tracker itself switches OpenBLAS to one thread while it solves
(``livesketch.tracking.blas_threads``).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import cv2  # noqa: E402
import joints_eval  # noqa: E402
import numpy as np  # noqa: E402

from livesketch.io.video import ArrayVideo, open_video  # noqa: E402
from livesketch.tracking import TrackerSession  # noqa: E402
from livesketch.tracking.params import TrackerParams  # noqa: E402
from livesketch.tracking.synthetic import bounce_clip, limb_clip, object_clip  # noqa: E402

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
DAVIS = ("blackswan", "goat", "kite-surf", "dance-twirl", "libby")
THRESHOLDS = (1, 2, 4, 8, 16)


# ------------------------------------------------------------------ the two trackers
def run_ours(video, queries, params=None):
    """Track points given on frame 0; returns tracks (T, P, 2), visible (T, P), seconds."""
    t0 = time.perf_counter()
    s = TrackerSession(video, params)
    for i, q in enumerate(queries):
        s.add_point(i, {0: (float(q[0]), float(q[1]))})
    res = s.solve()
    dt = time.perf_counter() - t0
    tracks = np.stack([res[i].positions for i in range(len(queries))], axis=1)
    vis = np.stack([res[i].visible for i in range(len(queries))], axis=1)
    return tracks, vis, dt, s


def run_klt(video, queries, start=0, start_pts=None):
    t0 = time.perf_counter()
    n = len(video)
    pts = np.asarray(queries if start_pts is None else start_pts, np.float32).reshape(-1, 1, 2)
    tracks = np.zeros((n, len(pts), 2))
    vis = np.zeros((n, len(pts)), bool)
    tracks[start] = pts[:, 0]
    vis[start] = True
    prev = cv2.cvtColor(np.ascontiguousarray(video.frame(start)), cv2.COLOR_RGB2GRAY)
    alive = np.ones(len(pts), bool)
    for t in range(start + 1, n):
        cur = cv2.cvtColor(np.ascontiguousarray(video.frame(t)), cv2.COLOR_RGB2GRAY)
        nxt, st, _ = cv2.calcOpticalFlowPyrLK(prev, cur, pts, None, winSize=(21, 21),
                                              maxLevel=3)
        alive &= st.ravel() == 1
        pts = np.where(alive[:, None, None], nxt, pts)
        tracks[t] = pts[:, 0]
        vis[t] = alive
        prev = cur
    return tracks, vis, time.perf_counter() - t0


# ------------------------------------------------------------------ metrics
def tapvid(pred, pred_vis, gt, gt_vis, where=None):
    """delta_avg, median error, occlusion accuracy (query frame 0 excluded).

    ``where`` (T, P) bool, optional, restricts the scores to those positions.
    """
    err = np.linalg.norm(pred[1:] - gt[1:], axis=-1)
    gv = gt_vis[1:] if where is None else gt_vis[1:] & where[1:]
    deltas = [np.mean(err[gv] < th) for th in THRESHOLDS]
    oa = np.mean(pred_vis[1:] == gv)
    return float(np.mean(deltas)), float(np.median(err[gv])), float(oa)


def average_jaccard(pred, pred_vis, gt, gt_vis, where=None) -> float:
    """TAP-Vid's average Jaccard (query frame 0 excluded): for each threshold of
    ``THRESHOLDS``, TP / (TP + FP + FN), where a true positive is reported visible,
    visible in the truth and within the threshold, a false positive reported visible
    and not both, a false negative visible in the truth and not both; averaged over the
    thresholds. Positions and visibility together: hiding right positions costs as
    showing wrong ones does. ``where`` (T, P) bool, optional, restricts it to those."""
    err = np.linalg.norm(pred[1:] - gt[1:], axis=-1)
    keep = np.ones(err.shape, bool) if where is None else where[1:]
    shown, seen = pred_vis[1:] & keep, gt_vis[1:] & keep
    out = []
    for th in THRESHOLDS:
        right = seen & (err < th)
        tp = np.sum(shown & right)
        out.append(tp / max(tp + np.sum(shown & ~right) + np.sum(seen & ~(shown & right)), 1))
    return float(np.mean(out))


def worst_jump(pred, gt) -> float:
    """How much longer a track's one-frame step is than the truth's, px, at most over
    every frame (shown or hidden: the drawing follows both) and point: where the drawing
    kicks. A track that stands still or lags where its part moves is not counted here
    (delta_avg counts it). pred, gt: (T, N, 2)."""
    own = np.linalg.norm(np.diff(pred, axis=0), axis=-1)
    true = np.linalg.norm(np.diff(gt, axis=0), axis=-1)
    return float(max((own - true).max(), 0.0))


def _jump_text(jumps) -> str:
    return f"{np.median(jumps):.1f} / {np.max(jumps):.1f}"


def lookalike_outcome(pred, pred_vis, gt, pair, gt_vis=None):
    """"ok", or what went wrong with the two look-alike tracks ``pair``.

    "collapse": both reported visible less than 3 px apart on some frame. "on the other
    disc k/T": on k frames where the discs are apart (both visible in the ground truth)
    a track is more than 8 px from its own disc and nearer the other one: it has
    jumped onto its look-alike, even while the two tracks stay a few px apart. "swap": the
    tracks end on each other's disc.
    """
    a, b = pair
    gap = np.linalg.norm(pred[:, a] - pred[:, b], axis=-1)
    both = pred_vis[:, a] & pred_vis[:, b]
    collapse = bool(np.any(gap[both] < 3.0))
    apart = np.ones(len(gt), bool) if gt_vis is None else gt_vis[:, a] & gt_vis[:, b]
    wrong = np.zeros(len(gt), bool)
    for own, other in ((a, b), (b, a)):
        e_own = np.linalg.norm(pred[:, own] - gt[:, own], axis=-1)
        e_other = np.linalg.norm(pred[:, own] - gt[:, other], axis=-1)
        wrong |= (e_own > 8.0) & (e_other < e_own) & apart
    end_a = np.linalg.norm(pred[-1, a] - gt[-1, a])
    end_b = np.linalg.norm(pred[-1, b] - gt[-1, b])
    swap_a = np.linalg.norm(pred[-1, a] - gt[-1, b])
    swap = bool(swap_a < end_a and end_b > 8.0)
    what = []
    if collapse:
        what.append("collapse")
    if swap:
        what.append("swap")
    elif wrong.any():
        what.append(f"on the other disc {int(wrong.sum())}/{len(gt)}")
    return " ".join(what) or "ok"


# ------------------------------------------------------------------ sections
def synthetic_section(rows, quick):
    size = (320, 240) if not quick else (192, 144)
    n_frames = 60 if not quick else 36
    sc = object_clip(*size, n_frames=n_frames, n_points=12, seed=1)
    video = ArrayVideo(sc.frames)
    q = sc.tracks[0]
    ours, ovis, _, _ = run_ours(video, q)
    klt, kvis, _ = run_klt(video, q)
    o = tapvid(ours, ovis, sc.tracks, sc.visible)
    k = tapvid(klt, kvis, sc.tracks, sc.visible)
    label = f"synthetic {size[0]}x{size[1]}x{n_frames}, {len(q)} pts"
    rows.append((label, "delta_avg (>= 0.90, >= KLT + 0.30)", o[0], k[0],
                 o[0] >= 0.90 and o[0] >= k[0] + 0.30))
    rows.append((label, "median error px", o[1], k[1], None))
    # The gap to KLT is capped by the frames before any occlusion, which both track
    # alike: the best delta_avg KLT can be beaten by is 1 - KLT. The frames after each
    # point's first occlusion are where re-finding it counts.
    rows.append((label, "  most ours can lead KLT by (1 - KLT)", 1.0 - k[0], float("nan"), None))
    after = np.cumsum(~sc.visible, axis=0) > 0
    oa = tapvid(ours, ovis, sc.tracks, sc.visible, after)
    ka = tapvid(klt, kvis, sc.tracks, sc.visible, after)
    rows.append((label, "  delta_avg after a point's occlusion", oa[0], ka[0], None))
    rows.append((label, "occlusion accuracy", o[2], k[2], None))
    rows.append((label, "average Jaccard (positions and visibility)",
                 average_jaccard(ours, ovis, sc.tracks, sc.visible),
                 average_jaccard(klt, kvis, sc.tracks, sc.visible), None))
    # What is reported visible does not move positions: the same tracks, the old rule.
    _, hvis, _, _ = run_ours(video, q, TrackerParams(report_consistent=False))
    rows.append((label, "  with report_consistent off: average Jaccard; occlusion acc.",
                 f"{average_jaccard(ours, hvis, sc.tracks, sc.visible):.3f}; "
                 f"{tapvid(ours, hvis, sc.tracks, sc.visible)[2]:.3f}", "", None))
    ours_pair = lookalike_outcome(ours, ovis, sc.tracks, sc.lookalike, sc.visible)
    rows.append((label, "look-alikes (never swap/collapse)", ours_pair,
                 lookalike_outcome(klt, kvis, sc.tracks, sc.lookalike, sc.visible),
                 ours_pair == "ok"))
    # The optional fill of unverified frames by the point's own flow (off by default).
    ff, ffvis, _, _ = run_ours(video, q, TrackerParams(fill_by_flow=4.0))
    rows.append((label, "  with fill_by_flow=4: delta_avg; after occlusion; look-alikes",
                 f"{tapvid(ff, ffvis, sc.tracks, sc.visible)[0]:.3f}; "
                 f"{tapvid(ff, ffvis, sc.tracks, sc.visible, after)[0]:.3f}; "
                 f"{lookalike_outcome(ff, ffvis, sc.tracks, sc.lookalike, sc.visible)}",
                 "", None))


def _judge_rows(rows, label, jd, what, indent):
    """Two rows of a ``joints_eval.judge_targets`` result: the fraction right on Eq. 1's
    path and on the forced one, then both energies by term (``indent`` before it)."""
    rows.append((label, what, f"{jd['right'][0] / jd['labels']:.3f} / "
                 f"{jd['right'][1] / jd['labels']:.3f} ({jd['forced']} of {jd['labels']} forced)",
                 "", None))
    rows.append((label, f"{indent}its energy, chosen -> forced: app. / vel. / update / occl.",
                 " / ".join(f"{jd['terms'][0][t]:.0f} -> {jd['terms'][1][t]:.0f}"
                            for t in ("appearance", "velocity", "update", "occlusion")),
                 "", None))


def limbs_section(rows, quick):
    """Swinging look-alike legs under a walking body (``synthetic.limb_clip``), at one,
    two and three times the speed: patches that turn by up to 70 degrees, thin parts, a
    crossing. Not tuned on (a clip of the kind the issue's kept-aside ones describe)."""
    for speed in (1.0,) if quick else (1.0, 2.0, 3.0):
        sc = limb_clip(320, 240, n_frames=48, speed=speed)
        video = ArrayVideo(sc.frames)
        q = sc.tracks[0]
        ours, ovis, _, session = run_ours(video, q)
        klt, kvis, _ = run_klt(video, q)
        legs = np.zeros_like(sc.visible)
        legs[:, len(q) - 4:] = True
        label = f"limbs 320x240x48 at {speed:g}x, {len(q)} pts"
        for what, where in (("delta_avg", None), ("  on the legs (4 pts)", legs),
                            ("  on the body (6 pts)", ~legs)):
            rows.append((label, what, tapvid(ours, ovis, sc.tracks, sc.visible, where)[0],
                         tapvid(klt, kvis, sc.tracks, sc.visible, where)[0], None))
        # Eq. 1 as the judge on the legs, with exact truth on every visible frame.
        jd = joints_eval.judge_targets(session, {
            i: [(t, sc.tracks[t, i], 4.0) for t in range(1, len(sc.frames))
                if sc.visible[t, i]] for i in range(len(q) - 4, len(q))})
        _judge_rows(rows, label, jd, "  Eq. 1 alone on the legs, within 4 px: chosen / forced",
                    "    ")
        rows.append((label, "  leg tips (look-alikes)",
                     lookalike_outcome(ours, ovis, sc.tracks, sc.lookalike, sc.visible),
                     lookalike_outcome(klt, kvis, sc.tracks, sc.lookalike, sc.visible), None))
        rows.append((label, "average Jaccard (positions and visibility)",
                     average_jaccard(ours, ovis, sc.tracks, sc.visible),
                     average_jaccard(klt, kvis, sc.tracks, sc.visible), None))
        _, hvis, _, _ = run_ours(video, q, TrackerParams(report_consistent=False))
        rows.append((label, "  with report_consistent off: average Jaccard",
                     average_jaccard(ours, hvis, sc.tracks, sc.visible), float("nan"), None))
        # What a user pays for the legs: the 4 px oracle of the oracle section.
        per100, k_per100, _ = _oracle_edits(sc, session, video, q)
        rows.append((label, "  oracle edits / point / 100 frames", per100, k_per100, None))


def lookalike_section(rows, quick):
    """The two look-alike discs alone (no other points to group them with)."""
    outcomes = {}
    for size, n_frames in (((192, 144), 36), ((320, 240), 48)):
        sc = object_clip(*size, n_frames=n_frames, n_points=2, occluder=False, seed=0)
        video = ArrayVideo(sc.frames)
        pair = list(sc.lookalike)
        q = sc.tracks[0, pair]
        ours, ovis, _, _ = run_ours(video, q)
        klt, kvis, _ = run_klt(video, q)
        gt, gt_vis = sc.tracks[:, pair], sc.visible[:, pair]
        outcomes[f"{size[0]}x{size[1]}x{n_frames}"] = (
            lookalike_outcome(ours, ovis, gt, (0, 1), gt_vis),
            lookalike_outcome(klt, kvis, gt, (0, 1), gt_vis))
    for label, (o, k) in outcomes.items():
        rows.append((f"look-alike pair alone {label}", "never swap/collapse", o, k, o == "ok"))


def _mask(clip, k):
    m = cv2.imread(str(DATA / "masks" / clip / f"{k:05d}.png"), cv2.IMREAD_GRAYSCALE)
    return m > 0


def davis_section(rows, quick):
    clips = DAVIS[:2] if quick else DAVIS
    tot_o = tot_k = 0.0
    n_o = n_k = 0
    # Beside the bar: how many positions each tracker reports visible at all, and how
    # many of all its positions (visible or not) are inside, so a tracker cannot look
    # good by calling its doubtful frames hidden without that showing.
    shown = [[0, 0], [0, 0]]
    inside_all = [[0, 0], [0, 0]]
    per = []
    for clip in clips:
        path = DATA / "videos" / f"{clip}.mp4"
        if not path.exists():
            continue
        video = open_video(path)
        m0 = _mask(clip, 0)
        inner = cv2.erode(m0.astype(np.uint8), np.ones((17, 17), np.uint8))
        gray = cv2.cvtColor(np.ascontiguousarray(video.frame(0)), cv2.COLOR_RGB2GRAY)
        q = cv2.goodFeaturesToTrack(gray, 20, 0.01, 10, mask=inner).reshape(-1, 2)
        ours, ovis, _, _ = run_ours(video, q)
        klt, kvis, _ = run_klt(video, q)
        n = len(video)
        n_masks = len(list((DATA / "masks" / clip).glob("*.png")))
        counts = [[0, 0], [0, 0]]
        clip_shown = [[0, 0], [0, 0]]
        clip_inside = [[0, 0], [0, 0]]
        for t in range(1, min(n, n_masks)):
            # Each mask is read and dilated once, for both trackers.
            dil = cv2.dilate(_mask(clip, t).astype(np.uint8), np.ones((11, 11), np.uint8))
            for c, (pred, vis) in enumerate(((ours, ovis), (klt, kvis))):
                p = np.rint(pred[t]).astype(int)
                p[:, 0] = np.clip(p[:, 0], 0, dil.shape[1] - 1)
                p[:, 1] = np.clip(p[:, 1], 0, dil.shape[0] - 1)
                inside = dil[p[:, 1], p[:, 0]] > 0
                counts[c][0] += int(inside[vis[t]].sum())
                counts[c][1] += int(vis[t].sum())
                for acc, hits in ((shown, vis[t]), (clip_shown, vis[t]),
                                  (inside_all, inside), (clip_inside, inside)):
                    acc[c][0] += int(hits.sum())
                    acc[c][1] += len(p)

        def pair(fractions):
            return "/".join(f"{a / max(b, 1):.3f}" for a, b in fractions)

        per.append(f"  {clip:12s} visible inside {pair(counts)}, reported visible "
                   f"{pair(clip_shown)}, all positions inside {pair(clip_inside)}")
        tot_o += counts[0][0]
        n_o += counts[0][1]
        tot_k += counts[1][0]
        n_k += counts[1][1]
        video.close()
    if n_o:
        rows.append((f"DAVIS {len(per)} clips, 20 pts", "visible inside dilated mask (>= 0.95)",
                     tot_o / n_o, tot_k / n_k, tot_o / n_o >= 0.95))
        rows.append((f"DAVIS {len(per)} clips, 20 pts", "positions reported visible",
                     shown[0][0] / shown[0][1], shown[1][0] / shown[1][1], None))
        rows.append((f"DAVIS {len(per)} clips, 20 pts", "all positions inside dilated mask",
                     inside_all[0][0] / inside_all[0][1], inside_all[1][0] / inside_all[1][1],
                     None))
        print("DAVIS per clip (ours/KLT):\n" + "\n".join(per))
    else:
        rows.append(("DAVIS", "clips absent", float("nan"), float("nan"), None))


def _oracle_edits(sc, session, video, q):
    """The 4 px oracle on a synthetic scene: while a visible frame is more than 4 px off,
    drag the worst frame of the worst point to the truth and re-solve. Returns edits per
    point per 100 frames for ours and for KLT (restarted from each corrected frame,
    forward only), each as a number or, where the oracle stopped at its limit of edits
    with frames still off, a string saying so; and the re-solve seconds of our edits."""
    n_frames = len(sc.frames)
    edits = 0
    times = []
    limit = 10 * len(q) * n_frames // 100 + 10
    while edits < limit:
        worst = (0.0, None, None)
        for i in range(len(q)):
            tr = session.track(i)
            err = np.linalg.norm(tr.positions - sc.tracks[:, i], axis=1)
            err[~sc.visible[:, i]] = 0.0
            f = int(np.argmax(err))
            if err[f] > worst[0]:
                worst = (float(err[f]), i, f)
        if worst[0] <= 4.0:
            break
        _, i, f = worst
        session.set_keyframe(i, f, *map(float, sc.tracks[f, i]))
        t0 = time.perf_counter()
        session.solve()
        times.append(time.perf_counter() - t0)
        edits += 1
    k_edits = 0
    klt, kvis, _ = run_klt(video, q)
    while k_edits < limit:
        err = np.linalg.norm(klt - sc.tracks, axis=-1)
        err[~sc.visible] = 0.0
        f, i = np.unravel_index(np.argmax(err), err.shape)
        if err[f, i] <= 4.0:
            break
        sub, _, _ = run_klt(video, None, start=int(f), start_pts=sc.tracks[f, i][None])
        klt[f:, i] = sub[f:, 0]
        k_edits += 1
    scale = 100.0 / len(q) / n_frames

    def figure(n):
        return n * scale if n < limit else f"{n * scale:.3f}, stopped there, still off"

    return figure(edits), figure(k_edits), times


def oracle_section(rows, quick):
    n_frames = 150 if not quick else 60
    sc = object_clip(854, 480, n_frames=n_frames, n_points=8, seed=2)
    video = ArrayVideo(sc.frames)
    q = sc.tracks[0]
    _, _, _, session = run_ours(video, q)
    per100, k_per100, times = _oracle_edits(sc, session, video, q)
    label = f"oracle 854x480x{n_frames}, {len(q)} pts"
    rows.append((label, "edits / point / 100 frames (<= 2)", per100, k_per100,
                 isinstance(per100, float) and per100 <= 2.0))
    if times:
        rows.append((label, "re-solve per edit, median s (<= 0.1)", float(np.median(times)),
                     float("nan"), float(np.median(times)) <= 0.1))
        rows.append((label, "re-solve per edit, max s", float(np.max(times)), float("nan"),
                     None))


def speed_section(rows, quick):
    n_frames = 150 if not quick else 40
    sc = object_clip(854, 480, n_frames=n_frames, n_points=18, seed=3)
    video = ArrayVideo(sc.frames)
    q = sc.tracks[0][:20]
    _, _, cold, session = run_ours(video, q)
    for pt in session._points.values():
        pt.best = None
    session._dirty.update(session.point_ids)
    t0 = time.perf_counter()
    session.solve()
    warm = time.perf_counter() - t0
    _, _, k = run_klt(video, q)
    label = f"speed 854x480x{n_frames}, {len(q)} pts"
    rows.append((label, "cold s / frame (<= 0.050)", cold / n_frames, k / n_frames,
                 cold / n_frames <= 0.050))
    rows.append((label, "warm s / frame", warm / n_frames, k / n_frames, None))


def _labelled_session(video, queries, params=None):
    """A session with each joint's query as its one keyframe, solved; (session, seconds)."""
    t0 = time.perf_counter()
    s = TrackerSession(video, params)
    for i, (_, f0, xy) in enumerate(queries):
        s.add_point(i, {f0: (float(xy[0]), float(xy[1]))})
    s.solve()
    return s, time.perf_counter() - t0


def _session_tracks(s, n):
    return np.stack([s.track(i).positions for i in range(n)], axis=1)


def _nudge_figures(video, s, queries, reopen: bool, adopt: bool = False) -> str:
    """``joints_eval.nudges`` after the oracle's drags: in the oracle's own session (which
    they change, so call it last there), or in a new session with the same keyframes (a
    reopened project), which may first adopt the tracks shown."""
    n = len(queries)
    keys = {i: s.keyframes(i) for i in range(n)}
    shown = _session_tracks(s, n)
    r = s
    if reopen:
        r = TrackerSession(video)
        for i in range(n):
            r.add_point(i, keys[i])
            if adopt:
                r.adopt(i, s.track(i).positions, s.track(i).visible)

    def nudge(i, f, xy):
        r.set_keyframe(i, f, *xy)
        return {j: t.positions for j, t in r.solve(point_ids=[i]).items()}

    count, touched, points, frames = joints_eval.nudges(keys, shown, nudge)
    return f"{touched} of {count}; {points}; {frames}"


def _session_solver(s, n):
    """``solve(keyframes)`` of the oracle on a live session (drags are set, not re-made)."""
    def solve(keys):
        for i, frames in keys.items():
            have = s.keyframes(i)
            for f, xy in frames.items():
                if have.get(f) != tuple(map(float, xy)):
                    s.set_keyframe(i, f, float(xy[0]), float(xy[1]))
        s.solve()
        return _session_tracks(s, n)
    return solve


def _recall(clip, q, s, sources=None):
    return joints_eval.candidate_recall(clip, q, [s.candidates(i, sources)
                                                  for i in range(len(q))])


def joints_section(rows, quick):
    """PCK-T, candidate recall and oracle edits on the hand-labelled joints (BADJA)."""
    clips = [c for c in joints_eval.CLIPS if joints_eval.available(c)]
    if not clips:
        rows.append(("joints", "labelled clips absent", float("nan"), float("nan"), None))
        return
    pcks = []
    for name in clips[:1] if quick else clips:
        clip = joints_eval.load_clip(name)
        q = clip.queries()
        video = open_video(DATA / "videos" / f"{name}.mp4")
        n = len(video)
        label = f"{name} {n} fr, {len(q)} joints"
        s, _ = _labelled_session(video, q)
        ours = _session_tracks(s, len(q))
        klt, klt_alive = joints_eval.run_klt(video, clip, q, with_status=True)
        p_o, p_k = joints_eval.pck_t(clip, q, ours), joints_eval.pck_t(clip, q, klt)
        pcks.append((p_o, p_k))
        rows.append((label, "PCK-T, no edits (avg >= 0.60, each >= 0.50)", p_o, p_k,
                     p_o >= 0.50))
        # What these few joints can resolve: KLT's own window moves it as much as many
        # of the changes tried on the tracker.
        (lo, hi), (klo, khi), (dlo, dhi) = joints_eval.pck_intervals(clip, q, ours, klt)
        rows.append((label, "  PCK-T 90% interval, joints resampled", f"{lo:.3f} to {hi:.3f}",
                     f"{klo:.3f} to {khi:.3f}", None))
        rows.append((label, "  ours - KLT, 90% interval", f"{dlo:+.3f} to {dhi:+.3f}", "",
                     None))
        k_windows = [joints_eval.pck_t(clip, q, joints_eval.run_klt(video, clip, q,
                                                                     window=w))
                     for w in (15, 31)]
        rows.append((label, "  KLT with a 15 / 31 px window: PCK-T", "",
                     f"{k_windows[0]:.3f} / {k_windows[1]:.3f}", None))
        dense = [joints_eval.pck_t(clip, q, joints_eval.run_dense(video, q, m))
                 for m in ("dis", "farneback")]
        rows.append((label, "  dense flow, DIS medium / Farneback: PCK-T", "",
                     f"{dense[0]:.3f} / {dense[1]:.3f}", None))
        # KLT's candidates are its one track.
        rec_k = joints_eval.candidate_recall(clip, q, [klt[:, i, None] for i in range(len(q))])
        rec = _recall(clip, q, s)
        for c, (what, bar) in enumerate((("4 px", None), ("8 px (>= 0.90)", 0.90),
                                         ("PCK-T radius (>= 0.98)", 0.98))):
            rows.append((label, f"candidate recall {what}", rec[c], rec_k[c],
                         None if bar is None else rec[c] >= bar))
        for src in ("appearance", "lk"):
            r = _recall(clip, q, s, [src])
            rows.append((label, f"  recall of '{src}' alone, 4 / 8 / radius",
                         f"{r[0]:.3f} / {r[1]:.3f} / {r[2]:.3f}", "", None))
        # Eq. 1 as the judge: its path against the one forced through the candidates
        # near the labels, on the same graphs.
        jd = joints_eval.judge(clip, q, s)
        _judge_rows(rows, label, jd,
                    "Eq. 1 alone, right: chosen / forced through the labels' cands", "  ")
        # The optional sources (off by default, see TrackerParams): what they would add.
        sf, _ = _labelled_session(video, q, TrackerParams(flow_chains=True))
        r = _recall(clip, q, sf)
        r1 = _recall(clip, q, sf, ["flow"])
        rows.append((label, "  with flow_chains: recall 4 / 8 / radius; PCK-T",
                     f"{r[0]:.3f} / {r[1]:.3f} / {r[2]:.3f}; "
                     f"{joints_eval.pck_t(clip, q, _session_tracks(sf, len(q))):.3f}", "",
                     None))
        rows.append((label, "  recall of 'flow' alone, 4 / 8 / radius",
                     f"{r1[0]:.3f} / {r1[1]:.3f} / {r1[2]:.3f}", "", None))
        del sf
        for name, kw in (("fill_by_flow=4", {"fill_by_flow": 4.0}),
                         ("colour_weight=0.015", {"colour_weight": 0.015})):
            so, _ = _labelled_session(video, q, TrackerParams(**kw))
            rows.append((label, f"  with {name}: PCK-T",
                         joints_eval.pck_t(clip, q, _session_tracks(so, len(q))), p_k, None))
            del so
        # Labelled visible joints the tracker reports visible (KLT: its flow status).
        vis_o = np.stack([s.track(i).visible for i in range(len(q))], axis=1)
        shown = [np.mean([v[f, i] for i, _, f in clip.scored(q)]) for v in
                 (vis_o, klt_alive)]
        rows.append((label, "labelled visible reported visible", shown[0], shown[1], None))
        # And whether what is shown is right: hiding the wrong frames is the check's job.
        err = joints_eval.errors(clip, q, ours)
        err_k = joints_eval.errors(clip, q, klt)
        right = [np.mean([e <= 1.0 for (i, _, f), e in zip(clip.scored(q), es, strict=True)
                          if v[f, i]] or [np.nan])
                 for es, v in ((err, vis_o), (err_k, klt_alive))]
        rows.append((label, "  of those shown, within the PCK-T radius", right[0], right[1],
                     None))
        hidden_off = [np.mean([e > 1.0 for (i, _, f), e in zip(clip.scored(q), es, strict=True)
                               if not v[f, i]] or [np.nan])
                      for es, v in ((err, vis_o), (err_k, klt_alive))]
        rows.append((label, "  of those hidden, off the PCK-T radius", hidden_off[0],
                     hidden_off[1], None))
        # The app's notes on points not found for a while: do they point at errors?
        named, checked, off_there = joints_eval.lost_notes(clip, q, ours, vis_o)
        rows.append((label, "  lost-point notes: points named; off at the note's frame",
                     f"{named} of {len(q)}; {off_there} of {checked}", "", None))
        rows.append((label, "Jaccard at the PCK-T radius (positions and visibility)",
                     joints_eval.jaccard(clip, q, ours, vis_o),
                     joints_eval.jaccard(clip, q, klt, klt_alive), None))
        # The rule before report_consistent: hidden wherever the check could not verify.
        sh, _ = _labelled_session(video, q, TrackerParams(report_consistent=False))
        vis_h = np.stack([sh.track(i).visible for i in range(len(q))], axis=1)
        rows.append((label, "  with report_consistent off: shown; Jaccard",
                     f"{np.mean([vis_h[f, i] for i, _, f in clip.scored(q)]):.3f}; "
                     f"{joints_eval.jaccard(clip, q, _session_tracks(sh, len(q)), vis_h):.3f}",
                     "", None))
        del sh
        # One drag at a time, as a user works: what each drag does to the other points.
        for off, kw in ((False, {}), (True, {"keep_untouched": False})):
            sd, _ = _labelled_session(video, q, TrackerParams(**kw))
            n_points = len(q)

            def drag(n, f, xy, sd=sd):
                sd.set_keyframe(n, f, *xy)
                sd.solve()

            d, fixed, broken, moved, after = joints_eval.single_drags(
                clip, q, drag, lambda sd=sd, n=n_points: _session_tracks(sd, n))
            what = ("  with keep_untouched off: the same" if off else
                    f"{d} single drags: others' labels broken / fixed; moved; PCK-T")
            rows.append((label, what, f"{broken} / {fixed}; {moved} frames; {after:.3f}", "",
                         None))
            del sd
        edits, rounds, times, final, _ = joints_eval.oracle(clip, q, _session_solver(s, len(q)))
        k_edits, _, _, k_final, _ = joints_eval.oracle(
            clip, q, lambda keys, v=video, c=clip, qq=q: joints_eval.run_klt(v, c, qq, keys))
        e_o = joints_eval.per_100(edits, len(q), n)
        e_k = joints_eval.per_100(k_edits, len(q), n)
        rows.append((label, "oracle edits / point / 100 frames (<= 2.0)", e_o, e_k, e_o <= 2.0))
        rows.append((label, "  oracle: rounds; final PCK-T ours / KLT",
                     f"{rounds}; {final:.3f} / {k_final:.3f}", "", None))
        # Small corrections once the work is done: after reopening (read first, the
        # oracle's session unchanged), then in the oracle's own session.
        reopened = [_nudge_figures(video, s, q, True, adopt) for adopt in (False, True)]
        rows.append((label, "  then 3 px nudges: moved others (nudges; points; frames)",
                     _nudge_figures(video, s, q, False), "", None))
        rows.append((label, "  the same after reopening (a new session)", reopened[0], "",
                     None))
        rows.append((label, "  the same after reopening, tracks adopted", reopened[1], "",
                     None))
        i_edits = joints_eval.oracle(
            clip, q, lambda keys, qq=q, nn=n: joints_eval.interpolated(nn, qq, keys))[0]
        rows.append((label, "  no tracker (keyframes interpolated): oracle edits",
                     joints_eval.per_100(i_edits, len(q), n), e_k, None))
        for flag in ("drift_correction", "flow_chains"):
            sd, _ = _labelled_session(video, q, TrackerParams(**{flag: True}))
            e_d, _, _, f_d, _ = joints_eval.oracle(clip, q, _session_solver(sd, len(q)))
            rows.append((label, f"  with {flag}: oracle edits / pt / 100 fr",
                         joints_eval.per_100(e_d, len(q), n), e_k, None))
            del sd
        video.close()
    if len(pcks) == len(joints_eval.CLIPS):
        avg = tuple(float(np.mean([p[c] for p in pcks])) for c in range(2))
        rows.append(("joints, both clips", "PCK-T average (>= 0.60)", avg[0], avg[1],
                     avg[0] >= 0.60))


def goat_speed_section(rows, quick):
    """Cold tracking and one-drag re-solves on a real clip: goat, 20 points."""
    path = DATA / "videos" / "goat.mp4"
    if not path.exists():
        rows.append(("goat", "clip absent", float("nan"), float("nan"), None))
        return
    video = open_video(path)
    n = len(video)
    inner = cv2.erode(_mask("goat", 0).astype(np.uint8), np.ones((17, 17), np.uint8))
    gray = cv2.cvtColor(np.ascontiguousarray(video.frame(0)), cv2.COLOR_RGB2GRAY)
    q = cv2.goodFeaturesToTrack(gray, 20, 0.01, 10, mask=inner).reshape(-1, 2)
    _, _, cold, s = run_ours(video, q)
    _, _, k = run_klt(video, q)
    label = f"goat.mp4 {n} fr, {len(q)} pts"
    rows.append((label, "cold s / frame (<= 0.050)", cold / n, k / n, cold / n <= 0.050))
    # A user's drag: a point moved 6 px on a frame far from its keyframe, then re-solved.
    times = []
    drags = 3 if quick else 8
    for d in range(drags):
        i = (3 * d) % len(q)
        f = int(n - 1 - (d * 7) % (n // 2))
        x, y = s.track(i).positions[f]
        s.set_keyframe(i, f, float(np.clip(x + 6, 0, video.width - 1)),
                       float(np.clip(y - 4, 0, video.height - 1)))
        t0 = time.perf_counter()
        s.solve()
        times.append(time.perf_counter() - t0)
    rows.append((label, "re-solve after one drag, median s (<= 0.150)",
                 float(np.median(times)), float("nan"), float(np.median(times)) <= 0.150))
    rows.append((label, "re-solve after one drag, max s (<= 0.300)", float(np.max(times)),
                 float("nan"), float(np.max(times)) <= 0.300))
    video.close()


class GeneratedVideo:
    """A 1080p video whose frames are made on demand (a photo drifting), never stored."""

    def __init__(self, n_frames=1000, width=1920, height=1080):
        from skimage import data

        self.n_frames, self.width, self.height, self.fps = n_frames, width, height, 24.0
        self._base = cv2.resize(data.astronaut(), (width + 200, height + 200))

    def __len__(self):
        return self.n_frames

    def frame(self, k):
        dx = 100 + 60 * np.sin(k / 50.0)
        dy = 100 + 40 * np.cos(k / 70.0)
        m = np.float32([[1, 0, -dx], [0, 1, -dy]])
        return cv2.warpAffine(self._base, m, (self.width, self.height))


def memory_child(n_frames):
    import resource

    video = GeneratedVideo(n_frames)
    rng = np.random.default_rng(0)
    q = np.column_stack([rng.uniform(300, 1600, 10), rng.uniform(200, 880, 10)])
    t0 = time.perf_counter()
    run_ours(video, q)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    # On Linux ru_maxrss survives exec: a child of a bench that grew to gigabytes would
    # report the parent's peak. VmHWM belongs to the child's own address space.
    status = Path("/proc/self/status")
    if status.exists():
        for line in status.read_text().splitlines():
            if line.startswith("VmHWM:"):
                peak = float(line.split()[1]) / 1024.0
    print(json.dumps({"peak_mb": peak, "seconds": time.perf_counter() - t0}))


def memory_section(rows, quick):
    n_frames = 1000 if not quick else 100
    out = subprocess.run([sys.executable, __file__, "--memory-child", str(n_frames)],
                         capture_output=True, text=True, check=True)
    res = json.loads(out.stdout.strip().splitlines()[-1])
    rows.append((f"memory 1920x1080x{n_frames}, 10 pts", "peak RSS MB (<= 1536)",
                 res["peak_mb"], float("nan"), res["peak_mb"] <= 1536))
    rows.append((f"memory 1920x1080x{n_frames}, 10 pts", "seconds / frame",
                 res["seconds"] / n_frames, float("nan"), None))


def _fmt(v):
    if isinstance(v, str):
        return v
    if v != v:
        return "-"
    return f"{v:.3f}"


def bounce_section(rows, quick):
    """Two look-alike discs that meet and turn back (``synthetic.bounce_clip``): each
    must keep its identity (the issue: "a bounce must not swap identities"). Sizes 192x144
    and 320x240, 36 and 48 frames, the centres 0.5, 1 and 1.5 disc radii apart where they
    meet; ours, ours with ``crossing_by_looks`` off, and KLT."""
    configs = [(size, n, gap) for size in ((192, 144), (320, 240)) for n in (36, 48)
               for gap in (0.5, 1.0, 1.5)]
    if quick:
        configs = configs[:3]
    kept = {"ours": [], "off": [], "klt": []}
    for (w, h), n, gap in configs:
        sc = bounce_clip(w, h, n_frames=n, gap=gap)
        video = ArrayVideo(sc.frames)
        name = f"{w}x{h}x{n} gap {gap:g}"
        for key, params in (("ours", None), ("off", TrackerParams(crossing_by_looks=False))):
            pred, pvis, _, _ = run_ours(video, sc.tracks[0], params)
            kept[key].append((name, lookalike_outcome(pred, pvis, sc.tracks, (0, 1),
                                                      sc.visible)))
        klt, kvis, _ = run_klt(video, sc.tracks[0])
        kept["klt"].append((name, lookalike_outcome(klt, kvis, sc.tracks, (0, 1), sc.visible)))

    def score(key):
        return f"{sum(o == 'ok' for _, o in kept[key])} / {len(configs)}"

    label = f"bounce, {len(configs)} clips"
    rows.append((label, "identities kept (all)", score("ours"), score("klt"),
                 all(o == "ok" for _, o in kept["ours"])))
    for name, outcome in kept["ours"]:
        if outcome != "ok":
            rows.append((label, f"  {name}", outcome, dict(kept["klt"])[name], None))
    rows.append((label, "  with crossing_by_looks off: identities kept", score("off"), "",
                 None))


def variants_section(rows, quick):
    """The look-alike pairs and bounces at sizes, lengths and seeds the tracker was not
    tuned on: 160x120, 256x192 and 400x300; pairs (``object_clip``) on 30, 40 and 60
    frames, seeds 1 and 2, alone and with the bar and eight body points; bounces
    (``bounce_clip``) on 30 and 60 frames, the centres 0.25, 0.75, 1.25 and 2 radii apart
    at the meeting. The rows above are the configurations the crossing rules were
    written against; these say whether the rules hold off them. Ours and KLT."""
    sizes = ((160, 120), (256, 192), (400, 300))
    pairs = [(size, n, seed, bar) for size in sizes for n in (30, 40, 60) for seed in (1, 2)
             for bar in (False, True)]
    bounces = [(size, n, gap) for size in sizes for n in (30, 60)
               for gap in (0.25, 0.75, 1.25, 2.0)]
    if quick:
        pairs, bounces = pairs[:2], bounces[:2]
    kinds = ("collapse", "on the other disc", "swap")
    for label, configs in ((f"look-alike pairs, {len(pairs)} variants", pairs),
                           (f"bounces, {len(bounces)} variants", bounces)):
        ok = {"ours": 0, "klt": 0}
        failed = {"ours": dict.fromkeys(kinds, 0), "klt": dict.fromkeys(kinds, 0)}
        jumps = {"ours": [], "klt": []}
        for config in configs:
            if len(config) == 4:
                (w, h), n, seed, bar = config
                sc = object_clip(w, h, n_frames=n, n_points=8 if bar else 2, occluder=bar,
                                 seed=seed)
                pair = list(sc.lookalike)
                # With the body points the pair's columns are its own; alone, the first two.
                q, keep = (sc.tracks[0], pair) if bar else (sc.tracks[0, pair], [0, 1])
            else:
                (w, h), n, gap = config
                sc = bounce_clip(w, h, n_frames=n, gap=gap)
                pair = keep = [0, 1]
                q = sc.tracks[0]
            video = ArrayVideo(sc.frames)
            ours, ovis, _, _ = run_ours(video, q)
            klt, kvis, _ = run_klt(video, q)
            gt, gt_vis = sc.tracks[:, pair], sc.visible[:, pair]
            for key, pred, vis in (("ours", ours, ovis), ("klt", klt, kvis)):
                outcome = lookalike_outcome(pred[:, keep], vis[:, keep], gt, (0, 1), gt_vis)
                ok[key] += outcome == "ok"
                for kind in kinds:
                    failed[key][kind] += kind in outcome
                jumps[key].append(worst_jump(pred[:, keep], gt))
        rows.append((label, "identities kept, never collapsed",
                     f"{ok['ours']} / {len(configs)}", f"{ok['klt']} / {len(configs)}", None))
        rows.append((label, "  failed by: collapse / on the other disc / swap",
                     " / ".join(str(failed["ours"][k]) for k in kinds),
                     " / ".join(str(failed["klt"][k]) for k in kinds), None))
        rows.append((label, "  a step longer than the truth's, px, at most: median / max",
                     _jump_text(jumps["ours"]), _jump_text(jumps["klt"]), None))
    # The synthetic object and the limb clip off their benchmark configurations: the mean
    # delta_avg and average Jaccard over the variants.
    configs = [((256, 192), 2), ((256, 192), 3), ((400, 300), 2), ((400, 300), 3)]
    clips = [("synthetic object", lambda w, h, seed: object_clip(w, h, n_frames=60,
                                                                 n_points=12, seed=seed))]
    clips += [(f"limbs at {speed:g}x", lambda w, h, seed, speed=speed: limb_clip(
        w, h, n_frames=48, speed=speed, seed=seed)) for speed in (1.0, 2.0)]
    if quick:
        clips, configs = clips[:1], configs[:1]
    for name, make in clips:
        label = f"{name}, {len(configs)} variants"
        scores = {"ours": [], "klt": []}
        jumps = {"ours": [], "klt": []}
        for (w, h), seed in configs:
            sc = make(w, h, seed)
            video = ArrayVideo(sc.frames)
            ours, ovis, _, _ = run_ours(video, sc.tracks[0])
            klt, kvis, _ = run_klt(video, sc.tracks[0])
            for key, pred, vis in (("ours", ours, ovis), ("klt", klt, kvis)):
                scores[key].append((tapvid(pred, vis, sc.tracks, sc.visible)[0],
                                    average_jaccard(pred, vis, sc.tracks, sc.visible)))
                jumps[key].append(worst_jump(pred, sc.tracks))
        o, k = np.mean(scores["ours"], axis=0), np.mean(scores["klt"], axis=0)
        rows.append((label, "delta_avg, mean", float(o[0]), float(k[0]), None))
        rows.append((label, "  average Jaccard, mean", float(o[1]), float(k[1]), None))
        rows.append((label, "  a step longer than the truth's, px, at most: median / max",
                     _jump_text(jumps["ours"]), _jump_text(jumps["klt"]), None))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller inputs, for a smoke run")
    ap.add_argument("--only", help="comma-separated sections: synthetic,limbs,lookalike,"
                                   "bounce,variants,davis,joints,oracle,speed,goat,"
                                   "memory")
    ap.add_argument("--memory-child", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.memory_child:
        memory_child(args.memory_child)
        return 0
    sections = {"synthetic": synthetic_section, "limbs": limbs_section,
                "lookalike": lookalike_section, "bounce": bounce_section,
                "variants": variants_section,
                "davis": davis_section, "joints": joints_section,
                "oracle": oracle_section, "speed": speed_section, "goat": goat_speed_section,
                "memory": memory_section}
    wanted = args.only.split(",") if args.only else list(sections)
    rows = []
    t0 = time.perf_counter()
    for name in wanted:
        s0 = time.perf_counter()
        sections[name](rows, args.quick)
        print(f"[{name} took {time.perf_counter() - s0:.1f} s]", file=sys.stderr)
    header = ("input", "measure (bar)", "ours", "KLT", "ours/KLT", "bar")
    lines = []
    for label, what, ours, klt, ok in rows:
        ratio = "-"
        if isinstance(ours, float) and isinstance(klt, float) and klt == klt and klt != 0:
            ratio = f"{ours / klt:.2f}"
        bar = "" if ok is None else ("met" if ok else "MISSED")
        lines.append((label, what, _fmt(ours), _fmt(klt), ratio, bar))
    widths = [max(len(str(r[c])) for r in [header, *lines]) for c in range(6)]
    for r in [header, tuple("-" * w for w in widths), *lines]:
        print(" | ".join(str(v).ljust(w) for v, w in zip(r, widths, strict=True)))
    print(f"total {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
