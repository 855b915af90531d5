"""Scores on hand-labelled animal joints (BADJA labels of DAVIS clips, ``../shared/data/joints``).

Shared by ``bench_tracking.py`` and the tuning runs, so every figure is computed one way:

- PCK-T: the fraction of labelled visible joints, on the labelled frames after the
  joint's query frame, within ``0.2 * sqrt(mask area)`` of the label (the mask being that
  frame's DAVIS object mask);
- candidate recall: on the same frames, the fraction of labelled joints with at least one
  candidate of the tracker within 4 px, 8 px and the PCK-T radius;
- oracle edits: a user who, while some labelled frame of a point is off by more than the
  PCK-T radius, drags that point to the label on its worst frame (every such point in one
  round), then re-solves; edits per point per 100 frames.

A joint's query is its first labelled frame where it is visible (joints seen on fewer than
two labelled frames are left out): the tracker is given that one keyframe.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
CLIPS = ("dog", "horsejump-high")


@dataclass
class LabelledClip:
    """Labels of one clip: frames (K,), gt (K, J, 2), visible (K, J), radius (K,)."""

    name: str
    frames: np.ndarray
    gt: np.ndarray
    visible: np.ndarray
    radius: np.ndarray
    joint_names: list

    def queries(self) -> list[tuple[int, int, np.ndarray]]:
        """(joint, query frame, (x, y)) of every joint labelled on two frames or more."""
        out = []
        for j in range(self.gt.shape[1]):
            ks = np.flatnonzero(self.visible[:, j])
            if len(ks) >= 2:
                out.append((j, int(self.frames[ks[0]]), self.gt[ks[0], j].copy()))
        return out

    def scored(self, queries) -> list[tuple[int, int, int]]:
        """(query index, label row k, frame) of every scored label."""
        return [(n, k, int(f)) for n, (j, f0, _) in enumerate(queries)
                for k, f in enumerate(self.frames) if f > f0 and self.visible[k, j]]


def available(clip: str) -> bool:
    return (DATA / "joints" / f"{clip}.json").exists() and \
        (DATA / "videos" / f"{clip}.mp4").exists()


def load_clip(clip: str) -> LabelledClip:
    d = json.loads((DATA / "joints" / f"{clip}.json").read_text())
    frames = np.asarray(d["frames"], dtype=np.int64)
    radius = []
    for f in frames:
        mask = cv2.imread(str(DATA / "masks" / clip / f"{int(f):05d}.png"),
                          cv2.IMREAD_GRAYSCALE)
        radius.append(0.2 * np.sqrt(float((mask > 0).sum())))
    return LabelledClip(clip, frames, np.asarray(d["points_xy"], dtype=np.float64),
                        np.asarray(d["visible"], dtype=bool), np.asarray(radius),
                        list(d["joint_names"]))


def errors(clip: LabelledClip, queries, tracks: np.ndarray) -> np.ndarray:
    """Error over radius of every scored label, (S,), order of ``clip.scored``."""
    return np.array([np.linalg.norm(tracks[f, n] - clip.gt[k, queries[n][0]]) / clip.radius[k]
                     for n, k, f in clip.scored(queries)])


def pck_t(clip: LabelledClip, queries, tracks: np.ndarray) -> float:
    """PCK-T of tracks (T, P, 2), P = len(queries)."""
    return float(np.mean(errors(clip, queries, tracks) <= 1.0))


def jaccard(clip: LabelledClip, queries, tracks: np.ndarray, visible: np.ndarray) -> float:
    """Jaccard of positions and visibility together at the PCK-T radius (TAP-Vid's
    average Jaccard at one threshold), over every label after each query frame, the
    joints labelled invisible included.

    A label is a true positive where the joint is labelled visible, reported visible
    and within the radius; a false positive where it is reported visible and is not
    both labelled visible and within; a false negative where it is labelled visible and
    is not both reported visible and within. Returns TP / (TP + FP + FN): hiding right
    positions costs as showing wrong ones does. ``tracks`` (T, P, 2), ``visible`` (T, P).
    """
    tp = fp = fn = 0
    for n, (j, f0, _) in enumerate(queries):
        for k, f in enumerate(clip.frames):
            if f <= f0:
                continue
            seen = bool(clip.visible[k, j])
            right = seen and np.linalg.norm(tracks[f, n] - clip.gt[k, j]) <= clip.radius[k]
            shown = bool(visible[f, n])
            tp += shown and right
            fp += shown and not right
            fn += seen and not (shown and right)
    return tp / max(tp + fp + fn, 1)


def pck_intervals(clip: LabelledClip, queries, tracks: np.ndarray, other: np.ndarray,
                  n_resamples: int = 2000, level: float = 0.90, seed: int = 0
                  ) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
    """How far PCK-T can be trusted: ``level`` bootstrap intervals, resampling the joints.

    A clip has about twenty joints, and a joint's labelled frames rise and fall
    together (a lost paw is lost on all of them), so the joint is the unit resampled:
    each resample draws as many joints as there are, with replacement, and scores all
    their labels. Returns the intervals of the PCK-T of ``tracks``, of ``other`` (both
    (T, P, 2)) and of their paired difference ``tracks - other``, all on the same
    resamples: a difference whose interval holds 0 is not one these labels can tell from
    chance.
    """
    owner = np.array([n for n, _, _ in clip.scored(queries)])
    hits = np.stack([errors(clip, queries, t) <= 1.0 for t in (tracks, other)])  # (2, S)
    rows = [np.flatnonzero(owner == n) for n in range(len(queries))]
    rng = np.random.default_rng(seed)
    scores = []  # (tracks, other) per resample
    for _ in range(n_resamples):
        pick = np.concatenate([rows[n] for n in rng.integers(0, len(queries), len(queries))])
        if len(pick):
            scores.append(hits[:, pick].mean(axis=1))
    if not scores:
        nan = (float("nan"), float("nan"))
        return nan, nan, nan
    scores = np.array(scores)
    tail = 50.0 * (1.0 - level)
    lo, hi = np.percentile(np.column_stack([scores, scores[:, 0] - scores[:, 1]]),
                           (tail, 100.0 - tail), axis=0)
    return tuple((float(lo[c]), float(hi[c])) for c in range(3))


def lost_notes(clip: LabelledClip, queries, tracks: np.ndarray,
               visible: np.ndarray) -> tuple[int, int, int]:
    """How well the app's lost-point notes (:func:`livesketch.tracking.lost.lost_note`)
    point at errors: the points named, those with a label in the stretch named (the
    labelled frame nearest the note's frame within it is the one looked at), and of
    those the ones off the PCK-T radius there. ``tracks`` (T, P, 2), ``visible`` (T, P)."""
    from livesketch.tracking.lost import LOST_FRAMES, hidden_stretches, lost_note

    named = checked = off = 0
    for n, (j, f0, _) in enumerate(queries):
        note = lost_note(str(n + 1), visible[:, n])
        if note is None:
            continue
        named += 1
        a, b = max(hidden_stretches(visible[:, n], LOST_FRAMES), key=lambda r: r[1] - r[0])
        labels = [(int(f), k) for k, f in enumerate(clip.frames)
                  if f > f0 and clip.visible[k, j] and a <= f < b]
        if not labels:
            continue
        f, k = min(labels, key=lambda fk: abs(fk[0] - note[1]))
        checked += 1
        off += bool(np.linalg.norm(tracks[f, n] - clip.gt[k, j]) > clip.radius[k])
    return named, checked, off


def candidate_recall(clip: LabelledClip, queries, candidates: list[np.ndarray]
                     ) -> tuple[float, float, float]:
    """Fractions of scored labels with a candidate within 4 px, 8 px, the PCK-T radius.

    ``candidates[n]`` is (T, K, 2) for query n, NaN where a slot holds no candidate.
    """
    hits = np.zeros(3)
    scored = clip.scored(queries)
    for n, k, f in scored:
        c = candidates[n][f]
        c = c[np.isfinite(c[:, 0])]
        if not len(c):
            continue
        d = np.min(np.linalg.norm(c - clip.gt[k, queries[n][0]], axis=1))
        hits += [d <= 4.0, d <= 8.0, d <= clip.radius[k]]
    return tuple(float(h) / max(len(scored), 1) for h in hits)


def run_klt(video, clip: LabelledClip, queries, keyframes=None,
            with_status: bool = False, window: int = 21):
    """KLT (winSize ``window``, 21 by default, maxLevel 3) forward from each point's
    query frame; (T, P, 2).

    ``keyframes`` {query index: {frame: (x, y)}}: the usual manual workaround for an edit,
    KLT restarted from each corrected frame (forward only). With ``with_status`` also
    the frames (T, P) bool on which the flow status is still 1 since the last restart
    (KLT's visibility)."""
    n = len(video)
    grays = [cv2.cvtColor(np.ascontiguousarray(video.frame(t)), cv2.COLOR_RGB2GRAY)
             for t in range(n)]
    out = np.zeros((n, len(queries), 2))
    alive = np.zeros((n, len(queries)), bool)
    for i, (_, f0, xy) in enumerate(queries):
        keys = {f0: tuple(xy)}
        keys.update((keyframes or {}).get(i, {}))
        p = np.array(keys[f0], np.float32).reshape(1, 1, 2)
        out[:f0 + 1, i] = keys[f0]
        alive[f0, i] = ok = True
        for t in range(f0 + 1, n):
            if t in keys:
                p = np.array(keys[t], np.float32).reshape(1, 1, 2)
                ok = True
            else:
                nxt, st, _ = cv2.calcOpticalFlowPyrLK(grays[t - 1], grays[t], p, None,
                                                      winSize=(window, window), maxLevel=3)
                if st[0, 0] == 1:
                    p = nxt
                else:
                    ok = False
            out[t, i] = p[0, 0]
            alive[t, i] = ok
    return (out, alive) if with_status else out


def run_dense(video, queries, method: str = "dis") -> np.ndarray:
    """Each point carried forward from its query frame through a dense flow field
    (bilinear at its position), (T, P, 2): OpenCV's DIS at its medium preset, or
    Farneback (5 levels of 0.5, 21 px window), what a user could take instead of KLT."""
    n = len(video)
    grays = [cv2.cvtColor(np.ascontiguousarray(video.frame(t)), cv2.COLOR_RGB2GRAY)
             for t in range(n)]
    if method == "dis":
        dis = cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_MEDIUM)
        flow = lambda a, b: dis.calc(a, b, None)  # noqa: E731
    elif method == "farneback":
        flow = lambda a, b: cv2.calcOpticalFlowFarneback(  # noqa: E731
            a, b, None, 0.5, 4, 21, 3, 7, 1.5, 0)
    else:
        raise ValueError(f"unknown dense flow {method!r}")
    here = np.array([xy for _, _, xy in queries], dtype=np.float64)
    first = np.array([f for _, f, _ in queries])
    out = np.repeat(here[None], n, axis=0)
    for t in range(1, n):
        field = flow(grays[t - 1], grays[t])
        moving = np.flatnonzero(first < t)
        if len(moving):
            pts = here[moving].astype(np.float32)
            dx = cv2.remap(field[..., 0], pts[:, 0:1], pts[:, 1:2], cv2.INTER_LINEAR,
                           borderMode=cv2.BORDER_REPLICATE)[:, 0]
            dy = cv2.remap(field[..., 1], pts[:, 0:1], pts[:, 1:2], cv2.INTER_LINEAR,
                           borderMode=cv2.BORDER_REPLICATE)[:, 0]
            here[moving] += np.column_stack([dx, dy])
        out[t] = here
    return out


def interpolated(n_frames: int, queries, keyframes=None) -> np.ndarray:
    """No tracker at all: each point's query and keyframes linearly interpolated in time
    (held before the first and after the last), (T, P, 2). What a user without a tracker
    does by hand, keyframing a point on every frame where it is off; beside the oracle, it
    says how many of those edits the tracker saves."""
    out = np.zeros((n_frames, len(queries), 2))
    frames = np.arange(n_frames)
    for i, (_, f0, xy) in enumerate(queries):
        keys = {f0: tuple(xy)}
        keys.update((keyframes or {}).get(i, {}))
        at = sorted(keys)
        xy = np.array([keys[f] for f in at], dtype=np.float64)
        for c in range(2):
            out[:, i, c] = np.interp(frames, at, xy[:, c])
    return out


def oracle(clip: LabelledClip, queries, solve, max_rounds: int = 12):
    """The oracle user: each round drags every point that is off on its worst frame.

    ``solve(keyframes)`` takes {query index: {frame: (x, y)}} (the new drags of this round
    added to all before) and returns tracks (T, P, 2). Returns (edits, rounds, seconds per
    re-solve list, final PCK-T, final tracks).
    """
    keys: dict[int, dict] = {i: {} for i in range(len(queries))}
    scored = clip.scored(queries)
    tracks = solve(keys)
    edits = rounds = 0
    times = []
    while rounds < max_rounds:
        err = errors(clip, queries, tracks)
        worst: dict[int, tuple] = {}
        for (n, k, f), e in zip(scored, err, strict=True):
            if e > 1.0 and (n not in worst or e > worst[n][0]):
                worst[n] = (e, k, f)
        if not worst:
            break
        for n, (_, k, f) in worst.items():
            keys[n][f] = tuple(clip.gt[k, queries[n][0]])
            edits += 1
        t0 = time.perf_counter()
        tracks = solve(keys)
        times.append(time.perf_counter() - t0)
        rounds += 1
    return edits, rounds, times, pck_t(clip, queries, tracks), tracks


def judge(clip: LabelledClip, queries, session) -> dict:
    """Whether Eq. 1 or the candidates stand between a solved ``session`` and the labels.

    For every joint, Eq. 1's cheapest path on the point's candidate graph (the session's
    last solve, before Eq. 2 and the visibility check) beside the cheapest path forced
    through a candidate within the PCK-T radius on each labelled frame that has one (see
    :func:`judge_targets`). Where the forced path costs more, Eq. 1 prefers a wrong path
    to the right one its candidates hold, and the terms say why.
    """
    targets = {n: [(int(f), clip.gt[k, j], float(clip.radius[k]))
                   for k, f in enumerate(clip.frames) if f > f0 and clip.visible[k, j]]
               for n, (j, f0, _) in enumerate(queries)}
    return judge_targets(session, targets)


def judge_targets(session, targets: dict) -> dict:
    """Eq. 1's own path against the one forced through the candidates near given truth.

    ``targets`` {point: [(frame, (x, y), radius), ...]}. For each point, the cheapest
    path on its candidate graph and the cheapest one forced through a candidate within
    ``radius`` of the truth on each target frame that has one (those frames made
    unskippable, their other candidates removed). Returns the targets, those forced,
    the targets within their radius on each path, and each path's energy summed over the
    points by term (``appearance``, ``velocity``, ``update``, ``occlusion``; see
    :func:`livesketch.tracking.shortest_path.energy_terms`).
    """
    from livesketch.tracking.shortest_path import energy_terms, shortest_paths

    weights = session.energy_weights()
    out = {"labels": 0, "forced": 0, "right": [0, 0],
           "terms": [dict.fromkeys(("appearance", "velocity", "update", "occlusion"), 0.0)
                     for _ in range(2)]}
    for n, rows in targets.items():
        pos, desc, node_w, kf = session.graph(n)
        forced_w, forced_kf = node_w.copy(), kf.copy()
        for f, xy, radius in rows:
            near = (np.linalg.norm(pos[f] - xy, axis=1) <= radius) & np.isfinite(node_w[f])
            if near.any():
                forced_w[f, ~near] = np.inf
                forced_kf[f] = True
                out["forced"] += 1
        out["labels"] += len(rows)
        for c, (w, key) in enumerate(((node_w, kf), (forced_w, forced_kf))):
            res = shortest_paths(pos[None], desc[None], w[None], key[None], **weights)
            nodes = res.nodes[0]
            at = np.maximum(nodes, 0)
            picked = np.arange(len(nodes))
            terms = energy_terms(res.positions[0], res.visible[0], desc[picked, at],
                                 node_w[picked, at], **weights)
            for name, value in terms.items():
                out["terms"][c][name] += value
            out["right"][c] += sum(bool(np.linalg.norm(res.positions[0][f] - xy) <= radius)
                                   for f, xy, radius in rows)
    return out


def single_drags(clip: LabelledClip, queries, drag, tracks, n_drags: int = 30):
    """A user who drags one point at a time: the worst scored label of all, to the
    label, then the next, ``n_drags`` times (or until none is off).

    ``drag(query index, frame, (x, y))`` sets the keyframe and re-solves; ``tracks()``
    returns (T, P, 2). Counts what each drag did to the *other* points: their labels
    that went from off to within the radius (fixed) and back (broken), and their
    frames that moved by more than 0.01 px. Returns (drags, fixed, broken, moved, final
    PCK-T).
    """
    scored = clip.scored(queries)
    owner = np.array([n for n, _, _ in scored])
    fixed = broken = moved = drags = 0
    now = tracks()
    for _ in range(n_drags):
        err = errors(clip, queries, now)
        if not np.any(err > 1.0):
            break
        n, k, f = scored[int(np.argmax(err))]
        drag(n, f, tuple(float(v) for v in clip.gt[k, queries[n][0]]))
        drags += 1
        after = tracks()
        err_after = errors(clip, queries, after)
        other = owner != n
        fixed += int(np.sum((err > 1.0) & (err_after <= 1.0) & other))
        broken += int(np.sum((err <= 1.0) & (err_after > 1.0) & other))
        shift = np.linalg.norm(after - now, axis=-1) > 0.01  # (T, P)
        shift[:, n] = False
        moved += int(shift.sum())
        now = after
    return drags, fixed, broken, moved, pck_t(clip, queries, now)


def nudges(keyframes: dict, shown: np.ndarray, nudge) -> tuple[int, int, int, int]:
    """A user's small corrections after the work is done: every other point nudged 3 px
    to the right, one after another, three frames after its last keyframe (on it, when
    that is the last frame).

    ``keyframes`` {query index: {frame: (x, y)}}; ``shown`` (T, P, 2) the tracks before;
    ``nudge(query index, frame, (x, y))`` sets the keyframe, re-solves and returns the
    tracks it changed {query index: (T, 2)} (what the app applies). Returns (nudges,
    nudges that moved another point, other points moved, their frames moved by more than
    0.01 px).
    """
    now = np.array(shown, dtype=np.float64, copy=True)
    n_frames, n_points = now.shape[:2]
    count = touched = points = frames = 0
    for i in range(0, n_points, 2):
        f = min(max(keyframes[i]) + 3, n_frames - 1)
        xy = (float(now[f, i, 0] + 3.0), float(now[f, i, 1]))
        before = now.copy()
        for j, track in nudge(i, f, xy).items():
            now[:, j] = track
        moved = np.linalg.norm(now - before, axis=-1) > 0.01  # (T, P)
        moved[:, i] = False
        count += 1
        touched += int(moved.any())
        points += int(moved.any(axis=0).sum())
        frames += int(moved.sum())
    return count, touched, points, frames


def per_100(edits: int, n_points: int, n_frames: int) -> float:
    return edits / max(n_points, 1) / n_frames * 100.0
