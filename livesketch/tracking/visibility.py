"""Which frames of a solved track are reported visible (an addition to the paper).

Eq. 1 picks a position on every frame it does not skip, and a skip edge spans at most m
frames, so a point that is lost for longer (a dancer's dress turning away, a dog behind
a fence) is still given a "visible" position: typically a background texture that stays
steady from frame to frame (small ``u``) and so makes a cheap path. TAP-Vid asks a
tracker to say "not found" there instead. We decide visibility by the evidence behind
each position of the path, as trackers with a failure detector do (Kalal et al.,
"Forward-Backward Error", ICPR 2010; TLD, TPAMI 2012), and give the frames left without
evidence the motion of the point's neighbours where the path departs from it
(:func:`neighbour_fill`):

- **flow**: the step from the previous frame's position agrees with the local tracker:
  Lucas-Kanade from ``x_{t-1}`` lands within ``tolerance`` px of ``x_t`` and its
  backward flow returns within ``tolerance`` px of ``x_{t-1}``; a run of such steps
  from a keyframe carries the keyframe's certainty along;
- **re-acquisition** (after a skipped frame or a failed flow step): the position looks
  like the point, either like a keyframe about as well as its verified positions did
  recently (``min_k a(p_t, c_k)`` at most ``ratio`` times the median over the last
  ``memory`` verified frames, never above ``limit``) or like its last verified position
  (``||p_t - p_last||^2 <= update_limit``), *and* it moved since that last verified
  frame as its neighbours did (the other points' verified tracks, see
  :func:`neighbour_check`);
- **re-lock by the flow** (after a failed flow step, with no skipped frame since the last
  verified one): the step into the frame agrees with the local tracker again and the
  position moved since the last verified frame as its neighbours did, within a fixed
  distance (``relock`` of :func:`verified_visibility`; the neighbours are those verified
  without this rule, and with the session's ``flow_voters`` by their flow runs alone, so
  points that drifted onto the background together cannot vouch for each other). On
  fur, a deforming object's points fail one flow step now and then
  (DAVIS goat: 48 of the 57 failed steps start and end on the goat, median gap 2.6 px,
  median forward-backward error 1.6 px) and their appearance is far from any keyframe
  (``min_k a`` 1.2-1.7 on the goat's correctly placed positions, the keyframe test asks
  at most 0.5), so without this a single failed step hid the rest of the track.

Measured on the five DAVIS clips of the benchmark (20 points each, positions of the
default tracker): every run of positions outside the object mask begins at such a
break, with a skip edge landing on the crowd behind the dancer or a flow step whose
backward check misses; within a run of verified flow steps the positions stay on the
object. Appearance alone cannot reject the crowd (a spinning dress matches its keyframe
no better than the crowd does), the neighbours' motion does: the crowd moves with the
panning camera, the points still on the dancer do not. The neighbours must be there to
vote, though: when the other points are lost too, an empty vote let a dance-twirl
point back in on the crowd for 60 frames (:func:`neighbour_check`, ``min_neighbours``).

Two rules come before and around the sweep:

- **bridges** (:func:`bridge_skips`): a skip edge of the path that a chain of agreeing
  Lucas-Kanade steps crosses, from the position before it to within the flow tolerance
  of the one after it, is no occlusion; its frames become path frames on the flow's
  positions. Eq. 1 skips whenever the skipped node weights cost more than ``lambda_o``,
  which on changing fur is often: DAVIS goat had 0.170 of its positions on skipped
  frames, 0.063 after the bridges (a dearer skip, ``lambda_o`` 40, costs the synthetic
  clip 0.912 -> 0.806 delta_avg and a swap). On libby (fence) and the synthetic
  occluder the flow does not cross: 2 of libby's 87 skips are bridged.
- **voters**: the neighbour tests count a neighbour only where an unbroken run of flow
  steps from its keyframe verifies it. A point re-acquired by its looks alone may be on
  the crowd behind a dancer, and such points let each other back in there (DAVIS
  dance-twirl with the bridges: visible positions inside the mask 0.680 with the
  looks-only voters, 0.964 with these).

What stays hidden on DAVIS goat (visible 0.754 of its positions; 0.958 of all its
positions inside the mask): a failed re-lock, 0.092 (head points whose nearest
neighbours are 120 px away on the body and move 10-100 px differently: the neighbour
vote cannot tell them from a jump, and on the frames where they are off the goat they
depart by 30-200 px as well), skips the flow does not cross, 0.063, and flow steps after
them, 0.048 (0.25 of those on the goat). Re-locks whose distance grows with the square
root of the gap, or re-locks allowed after a skip, show goat 0.770 / 0.754 but let the
dance-twirl crowd back in (visible inside 0.757 / 0.742, all positions inside 0.576 /
0.610).
"""

from __future__ import annotations

from collections.abc import Callable

import cv2
import numpy as np

from livesketch.tracking.candidates import lk_flow, lk_flow_crop
from livesketch.tracking.runs import true_runs

#: Below this many steps on one frame pair, Lucas-Kanade runs on crops around each point
#: (building pyramids of two whole frames costs more than a few crops).
CROP_BELOW = 3
#: Margin in px of such a crop around the step (the crop spans the step's start and end
#: and this much more each side: room for the window at the pyramid levels that fit).
CROP_MARGIN = 64


def flow_steps(prev_gray: np.ndarray, next_gray: np.ndarray, starts: np.ndarray,
               ends: np.ndarray, *, window: int,
               levels: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lucas-Kanade steps from ``starts`` to the next frame, and their backward error.

    Parameters
    ----------
    prev_gray, next_gray : ndarray, shape (H, W), uint8
    starts, ends : ndarray, shape (N, 2)
        Positions on the earlier frame, and where the steps are expected to end (only
        the size of a crop reads them, see ``CROP_BELOW``).
    window, levels : int
        Lucas-Kanade window and pyramid levels.

    Returns
    -------
    moved : ndarray, shape (N, 2)
    fb : ndarray, shape (N,)
        Forward-backward error in px.
    ok : ndarray of bool, shape (N,)
        The flow converged both ways and stayed inside the frame.
    """
    starts = np.asarray(starts, dtype=np.float64).reshape(-1, 2)
    ends = np.asarray(ends, dtype=np.float64).reshape(-1, 2)
    if len(starts) >= CROP_BELOW:
        return lk_flow(prev_gray, next_gray, starts, window, levels)
    moved = np.zeros_like(starts)
    fb = np.zeros(len(starts))
    ok = np.zeros(len(starts), bool)
    for n, (x, y) in enumerate(starts):
        reach = CROP_MARGIN + int(np.ceil(np.linalg.norm(ends[n] - starts[n])))
        moved[n, 0], moved[n, 1], fb[n], ok[n] = lk_flow_crop(prev_gray, next_gray, float(x),
                                                              float(y), reach, window, levels)
    return moved, fb, ok


def steps_agree(prev_gray: np.ndarray, next_gray: np.ndarray, starts: np.ndarray,
                ends: np.ndarray, *, window: int, levels: int,
                tolerance: float) -> np.ndarray:
    """The flow test of a track's steps from one frame to the next.

    Parameters
    ----------
    prev_gray, next_gray : ndarray, shape (H, W), uint8
    starts, ends : ndarray, shape (N, 2)
        Track positions on the earlier and the later frame.
    window, levels : int
        Lucas-Kanade window and pyramid levels.
    tolerance : float
        Largest gap in px between the flow's end and ``ends``, and largest
        forward-backward error.

    Returns
    -------
    ok : ndarray of bool, shape (N,)
    """
    ends = np.asarray(ends, dtype=np.float64).reshape(-1, 2)
    moved, fb, ok = flow_steps(prev_gray, next_gray, starts, ends, window=window,
                               levels=levels)
    gap = np.linalg.norm(moved - ends, axis=1)
    return ok & (gap <= tolerance) & (fb <= tolerance)


def bridge_skips(gray: Callable[[int], np.ndarray], spans: list[tuple[int, int, np.ndarray,
                                                                         np.ndarray]],
                 *, window: int, levels: int, tolerance: float,
                 check: Callable[[], None] = lambda: None) -> list[np.ndarray | None]:
    """Skip edges of Eq. 1 that the local tracker crosses: the point was not hidden.

    Eq. 1 skips frames whenever their node weights cost more than a skip: on a
    deforming object whose appearance drifts from the keyframe (DAVIS goat: ``min_k a``
    1.2-1.7 on correctly placed positions), a skip of m frames is cheaper than walking
    through them, and the skipped frames are reported occluded although the point is in
    plain view. A skip from ``x_a`` (frame ``a``) to ``x_b`` (frame ``b``) is bridged
    when a chain of Lucas-Kanade steps from ``x_a`` passes the flow test of
    :func:`steps_agree` on every step (forward-backward error within ``tolerance``) and
    its step into frame ``b`` ends within ``tolerance`` of ``x_b``: the same evidence as
    a run of agreeing flow steps. A point that is really covered fails it: its flow
    follows the occluder, or breaks, and does not come out where the path lands.

    Parameters
    ----------
    gray : callable ``t -> ndarray (H, W) uint8``
        The gray frames (read in increasing order).
    spans : list of ``(a, b, x_a, x_b)``
        Skip edges, ``b - a >= 2``; ``x_a``, ``x_b`` of shape (2,).
    window, levels : int
        Lucas-Kanade window and pyramid levels.
    tolerance : float
        px, as in :func:`steps_agree`.
    check : callable, optional
        Called once per frame (cancellation).

    Returns
    -------
    bridges : list of (ndarray, shape (b - a - 1, 2)) or None
        Per span, the chain's positions on frames ``a + 1 .. b - 1``, or None where the
        flow does not bridge it.
    """
    if not spans:
        return []
    cur = np.array([np.asarray(s[2], dtype=np.float64) for s in spans]).reshape(-1, 2)
    alive = np.ones(len(spans), bool)
    chains = [[] for _ in spans]
    lo = np.array([s[0] for s in spans])
    hi = np.array([s[1] for s in spans])
    prev = None
    for t in range(int(lo.min()) + 1, int(hi.max()) + 1):
        active = np.flatnonzero(alive & (lo < t) & (t <= hi))
        if len(active) == 0:
            prev = None
            continue
        check()
        prev = gray(t - 1) if prev is None else prev
        nxt = gray(t)
        moved, fb, ok = flow_steps(prev, nxt, cur[active], cur[active], window=window,
                                   levels=levels)
        ok &= fb <= tolerance
        for j, n in enumerate(active):
            b, xb = spans[n][1], spans[n][3]
            if not ok[j] or (t == b and np.linalg.norm(moved[j] - xb) > tolerance):
                alive[n] = False
                continue
            cur[n] = moved[j]
            if t < b:
                chains[n].append(moved[j].copy())
        prev = nxt
    return [np.array(chains[n]).reshape(-1, 2) if alive[n] else None
            for n in range(len(spans))]


def neighbour_check(index: int, positions: np.ndarray, visible: np.ndarray, radius: float,
                    neighbours: int = 5, grow: bool = True,
                    min_neighbours: int = 3, alone: bool = True) -> Callable[[int, int], bool]:
    """The coherence test of a re-acquisition for point ``index``.

    Parameters
    ----------
    index : int
        The point's row in ``positions``.
    positions : ndarray, shape (P, T, 2)
        Every point's track.
    visible : ndarray of bool, shape (P, T)
        Every point's verified frames (row ``index`` is ignored).
    radius : float
        Largest difference in px between the point's displacement and its neighbours'
        over one frame; over ``g`` frames ``radius * sqrt(g)`` (a deforming object's
        points drift apart like a random walk, not at a steady speed).
    neighbours : int
        How many of the nearest other points (on the earlier frame) vote.
    grow : bool
        False: the allowed distance stays ``radius`` however long the gap (the stricter
        test of a re-lock by the flow, see :func:`verified_visibility`).
    min_neighbours : int
        With at least this many other points, fewer than this many verified on both
        frames is no support and the test fails: the other points are lost as well
        (DAVIS dance-twirl: a point let back in on the crowd by the empty vote then
        kept re-acquiring the crowd, 60 frames outside the dancer). With fewer other
        points than this at all (a lone point, a pair) and none of them verified on
        both frames, there is nothing to compare with and the answer is ``alone``.
    alone : bool
        That answer: True for a re-acquisition that looks like the point, False for a
        re-lock by the flow, whose only support is the neighbours.

    Returns
    -------
    check : callable ``(t0, t1) -> bool``
        True when the point's displacement from frame ``t0`` to ``t1`` is within the
        allowed distance of the median displacement of the nearest other points verified on
        both frames (see ``min_neighbours`` for too few of them).
    """
    positions = np.asarray(positions, dtype=np.float64)
    visible = np.asarray(visible, dtype=bool)
    others = np.flatnonzero(np.arange(len(positions)) != index)

    def check(t0: int, t1: int) -> bool:
        both = others[visible[others, t0] & visible[others, t1]]
        if len(others) < min_neighbours:
            if len(both) == 0:
                return alone
        elif len(both) < min_neighbours:
            return False
        gap = np.linalg.norm(positions[both, t0] - positions[index, t0], axis=1)
        near = both[np.argsort(gap, kind="stable")[:neighbours]]
        moved = positions[near, t1] - positions[near, t0]
        own = positions[index, t1] - positions[index, t0]
        # Neighbours drift apart as the object deforms, more the longer the gap.
        allowed = radius * np.sqrt(abs(t1 - t0)) if grow else radius
        return bool(np.linalg.norm(own - _column_median(moved)) <= allowed)

    return check


def _column_median(values: np.ndarray) -> np.ndarray:
    """``np.median(values, axis=0)`` of a few rows, (N, 2) -> (2,), N >= 1: the same
    figures (the middle value, or half the sum of the two middle ones) without
    ``np.median``'s generic machinery, which cost more than the rest of a neighbour test
    (about 300 tests per re-solve after an edit)."""
    if not np.isfinite(values).all():
        return np.median(values, axis=0)  # NaN propagates as np.median has it
    ordered = np.sort(values, axis=0)
    n = len(ordered)
    return 0.5 * (ordered[(n - 1) // 2] + ordered[n // 2])


def verified_visibility(visible: np.ndarray, appearance: np.ndarray, desc: np.ndarray,
                        step_ok: np.ndarray, keyframes: np.ndarray, *, ratio: float,
                        limit: float, update_limit: float, memory: int,
                        coherent: Callable[[int, int], bool] | None = None,
                        relock: Callable[[int, int], bool] | None = None) -> np.ndarray:
    """Frames of one track that the evidence supports.

    One sweep runs forward from the first keyframe to the last frame, and one backward
    from each keyframe to the keyframe before it (or frame 0); a frame is verified when a
    sweep verifies it. Every keyframe is visible and starts a verified run.

    Parameters
    ----------
    visible : ndarray of bool, shape (T,)
        The path's visibility (False where a skip edge jumps over the frame).
    appearance : ndarray, shape (T,)
        ``min_k a(p_t, c_k)`` at the track's positions (read only where visible).
    desc : ndarray, shape (T, D)
        Descriptors at the track's positions (read only where visible).
    step_ok : ndarray of bool, shape (T,)
        ``step_ok[t]``: the step between frames ``t - 1`` and ``t`` passes the flow check
        (``step_ok[0]`` is unused).
    keyframes : ndarray of bool, shape (T,)
    ratio, limit : float
        Re-acquisition by the keyframes:
        ``a <= min(limit, ratio * median of recent verified a)``.
    update_limit : float
        Re-acquisition by the last verified frame: ``||p_t - p_last||^2 <= update_limit``.
    memory : int
        Verified frames the median is taken over (the most recent ones).
    coherent : callable ``(t_last, t) -> bool``, optional
        Also required of a re-acquisition (:func:`neighbour_check`); None skips it.
    relock : callable ``(t_last, t) -> bool``, optional
        Re-lock by the flow: a frame that does not look like the point, reached by a
        step that passes the flow check, is verified when ``relock(t_last, t)`` is True
        and the sweep skipped no frame since ``t_last`` (the point's last verified
        frame). A skip edge lands anywhere, a failed flow step stays near the track;
        None: no re-lock.

    Returns
    -------
    verified : ndarray of bool, shape (T,)
        A subset of ``visible`` that contains every keyframe.
    """
    visible = np.asarray(visible, dtype=bool)
    keyframes = np.asarray(keyframes, dtype=bool)
    desc = np.asarray(desc, dtype=np.float64)
    n = len(visible)
    out = np.zeros(n, bool)
    kf = np.flatnonzero(keyframes)
    if len(kf) == 0:
        return visible.copy()
    sweeps = [(range(int(kf[0]), n), 0)]
    bounds = np.concatenate([[-1], kf])
    sweeps += [(range(int(k), int(lo), -1), 1) for lo, k in zip(bounds[:-1], kf, strict=True)]
    for frames, offset in sweeps:
        recent: list[float] = []
        locked = skipped = False
        prev = last = -1
        for t in frames:
            if keyframes[t]:
                out[t] = True
                locked, skipped, prev, last = True, False, t, t
                recent.append(0.0)
                continue
            if not visible[t]:
                locked = False  # a skipped frame breaks the run of flow steps
                skipped = True
                continue
            # The step between t and its neighbour in the sweep: step_ok[t] going forward,
            # step_ok[t + 1] going backward.
            flow = abs(t - prev) == 1 and bool(step_ok[t + offset])
            ok = locked and flow
            if not ok:
                recent_a = sorted(recent[-memory:])
                median = 0.5 * (recent_a[(len(recent_a) - 1) // 2] + recent_a[len(recent_a) // 2])
                looks = appearance[t] <= min(limit, ratio * median) or \
                    float(np.sum((desc[t] - desc[last]) ** 2)) <= update_limit
                if looks:
                    ok = coherent is None or coherent(last, t)
                else:
                    ok = relock is not None and flow and not skipped and relock(last, t)
            if ok:
                out[t] = True
                locked, skipped, last = True, False, t
                recent.append(float(appearance[t]))
            else:
                locked = False
            prev = t
    return out & (visible | keyframes)


def masked_median(values: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Median over axis 0 of the valid entries, 0 where none is (as ``np.nanmedian``
    of the values with the invalid ones NaN, without its masked-array cost).

    Parameters
    ----------
    values : ndarray, shape (K, L, 2)
    valid : ndarray of bool, shape (K, L)

    Returns
    -------
    median : ndarray, shape (L, 2)
    """
    ordered = np.sort(np.where(valid[:, :, None], values, np.inf), axis=0)  # invalid last
    count = valid.sum(axis=0)  # (L,)
    lo = np.maximum(count - 1, 0) // 2
    hi = count // 2
    take = np.arange(values.shape[1])
    low = ordered[np.minimum(lo, len(values) - 1), take]
    high = ordered[np.minimum(hi, len(values) - 1), take]
    med = 0.5 * (low + high)
    return np.where((count > 0)[:, None], med, 0.0)


def neighbour_fill(positions: np.ndarray, verified: np.ndarray, radius: float,
                   neighbours: int = 5, min_neighbours: int = 3,
                   rows: np.ndarray | None = None,
                   with_agreement: bool = False):
    """Positions of the frames a track is not verified on, carried by its neighbours.

    A stretch of unverified frames between verified frames ``a`` and ``b`` is filled
    from both ends: forward, ``x_a`` plus the summed per-frame median step of the
    ``neighbours`` points nearest to it on frame ``a`` (each step over the neighbours
    verified on both of its frames; none: no motion); backward the same from ``x_b``
    with the neighbours nearest on frame ``b``; the two are blended linearly in time. A
    stretch at the start or end of the clip is filled from its one verified end. The
    path's own position is kept where it lies within ``radius * sqrt(g)`` of that
    estimate (``g`` frames from the nearer verified end, as :func:`neighbour_check`):
    only positions that depart from the neighbours' motion are replaced. So a point that
    is lost moves on with the part of the object around it instead of staying on
    whatever the path found there (a background texture riding the camera), and a point
    hidden behind an occluder follows its neighbours rather than a straight line.

    Parameters
    ----------
    positions : ndarray, shape (P, T, 2)
    verified : ndarray of bool, shape (P, T)
    radius : float
        px per frame, see above.
    neighbours : int
        How many of the nearest other points verified on the anchor frame carry it.
    min_neighbours : int
        With fewer other points verified on an anchor frame, that end carries nothing
        (two points are often a look-alike pair crossing: one must not carry the other).
    rows : ndarray of int, optional
        Only these points are filled (a re-solve fills the points it changed; the others
        still carry them); default all.
    with_agreement : bool
        Also return where the neighbours' motion vouches for the path.

    Returns
    -------
    filled : ndarray, shape (P, T, 2)
        ``positions`` where verified; a track verified nowhere is left as it is.
    agreed : ndarray of bool, shape (P, T)
        Only with ``with_agreement``: the unverified frames of the filled rows on which
        the path's position lies within ``radius * sqrt(g)`` of the estimate and the
        estimate is all evidence: each end it comes from carried, and every frame step
        from that end to the frame had a neighbour verified on both of its frames (a
        step none had counts as no motion, which vouches for nothing).
    """
    positions = np.asarray(positions, dtype=np.float64)
    verified = np.asarray(verified, dtype=bool)
    n_points, n_frames = verified.shape
    out = positions.copy()
    agreed = np.zeros(verified.shape, bool)
    both = verified[:, 1:] & verified[:, :-1]  # (P, T-1): step s -> s+1 verified
    steps = np.diff(positions, axis=1)  # (P, T-1, 2)

    def carried(i: int, anchor: int, lo: int, hi: int):
        """Median neighbour steps over frame steps lo..hi-1, (hi - lo, 2), and whether
        some neighbour was verified on each step, (hi - lo,); or None."""
        others = np.flatnonzero(verified[:, anchor] & (np.arange(n_points) != i))
        if len(others) < min_neighbours or hi <= lo:
            return None
        gap = np.linalg.norm(positions[others, anchor] - positions[i, anchor], axis=1)
        near = others[np.argsort(gap, kind="stable")[:neighbours]]
        ok = both[near, lo:hi]  # (k, L)
        return masked_median(steps[near, lo:hi], ok), ok.any(axis=0)

    for i, start, stop in _unverified_stretches(verified, rows):
        frames = np.arange(start, stop)
        fwd = bwd = None
        informed = np.ones(stop - start, bool)  # every step to the frame had evidence
        if start > 0:
            a = start - 1
            found = carried(i, a, a, stop - 1)
            if found is not None:
                fwd = positions[i, a] + np.cumsum(found[0], axis=0)
                informed &= np.logical_and.accumulate(found[1])
        if stop < n_frames:
            b = stop
            found = carried(i, b, start, b)  # steps start..b-1
            if found is not None:
                bwd = positions[i, b] - np.cumsum(found[0][::-1], axis=0)[::-1]
                informed &= np.logical_and.accumulate(found[1][::-1])[::-1]
        estimate = _blend_ends(start, stop, fwd, bwd)
        near = _near_end(start, stop, n_frames)
        off = np.linalg.norm(positions[i, frames] - estimate, axis=1)
        allowed = radius * np.sqrt(near)
        # Where neither end carried (NaN) both comparisons are False: the path is kept,
        # and nothing vouches for it.
        replace = off > allowed
        out[i, frames] = np.where(replace[:, None], estimate, positions[i, frames])
        agreed[i, frames] = (off <= allowed) & informed
    return (out, agreed) if with_agreement else out


def _unverified_stretches(verified: np.ndarray, rows=None):
    """``(i, start, stop)`` of every run of unverified frames ``start..stop-1`` (verified
    neighbours ``start - 1`` and ``stop`` where they exist) of the tracks ``rows``
    (default all) that are verified somewhere but not everywhere."""
    for i in (range(len(verified)) if rows is None else rows):
        vis = verified[i]
        if vis.all() or not vis.any():
            continue
        for start, stop in true_runs(~vis):
            yield int(i), start, stop


def _blend_ends(start: int, stop: int, fwd: np.ndarray | None,
                bwd: np.ndarray | None) -> np.ndarray:
    """Estimates of frames ``start..stop-1`` from the verified frame before (``fwd``) and
    after (``bwd``), each (L, 2), None or NaN where that end gives none: blended linearly
    in time where both do (each weighs most next to its own end), else the one that
    does, else NaN. (L, 2)."""
    none = np.full((stop - start, 2), np.nan)
    fwd = none if fwd is None else fwd
    bwd = none if bwd is None else bwd
    w = ((np.arange(start, stop) - (start - 1)) / (stop - start + 1.0))[:, None]
    has_f, has_b = np.isfinite(fwd[:, :1]), np.isfinite(bwd[:, :1])
    blend = (1.0 - w) * np.nan_to_num(fwd) + w * np.nan_to_num(bwd)
    return np.where(has_f & has_b, blend, np.where(has_f, fwd, bwd))


def _near_end(start: int, stop: int, n_frames: int) -> np.ndarray:
    """Frames from each of ``start..stop-1`` to the nearer verified end, (L,)."""
    frames = np.arange(start, stop)
    return np.minimum(frames - (start - 1) if start > 0 else np.inf,
                      stop - frames if stop < n_frames else np.inf)


def flow_fill(positions: np.ndarray, verified: np.ndarray,
              carry: Callable[[int, int, int], np.ndarray], radius: float,
              apart: float = 0.0, rows: np.ndarray | None = None) -> np.ndarray:
    """Positions of the frames a track is not verified on, carried by its own flow where
    that agrees with the fill already there.

    A stretch of unverified frames between verified frames ``a`` and ``b`` is estimated
    from both ends: forward, the position on ``a`` carried frame by frame by the flow;
    backward, the position on ``b`` carried back; the two are blended linearly in time
    (each weighs most next to its own end, where it has drifted least). Where one carry
    stopped (NaN) the other alone is used; a stretch at the start or end of the clip is
    estimated from its one verified end. The estimate replaces ``positions`` (the
    neighbours' fill, :func:`neighbour_fill`) where the two lie within
    ``radius * sqrt(g)`` (``g`` frames from the nearer verified end) and the estimate
    is more than ``apart`` px from every other point's position on that frame.

    Why: most unverified frames are frames the check could not vouch for, not frames
    where the point is hidden (57% of the visible labels of BADJA's ``dog`` and 84% of
    ``horsejump-high`` are unverified), and there the point's own flow is often more
    precise than its neighbours' median step. Where the two part, the flow has usually
    been dragged away by something passing over the point, and the neighbours' motion
    is kept; a flow that lands on another point's track has followed a look-alike over
    it (a disc passing behind its twin), which Eq. 2 keeps the paths from doing.

    Parameters
    ----------
    positions : ndarray, shape (P, T, 2)
        The tracks, unverified frames already filled; rows not filled still count as
        other points for ``apart``.
    verified : ndarray of bool, shape (P, T)
    carry : callable
        ``carry(i, a, b)`` -> (abs(b - a), 2): point ``i``'s position on frame ``a``
        carried by the flow to frames ``a + s, a + 2 s, ..., b`` (``s`` the sign of
        ``b - a``), NaN from where the carry stopped.
    radius : float
        px per frame, see above.
    apart : float
        px, see above.
    rows : ndarray of int, optional
        Only these points are filled; default all.

    Returns
    -------
    filled : ndarray, shape (P, T, 2)
        ``positions`` where verified; a track verified nowhere is left as it is.
    """
    positions = np.asarray(positions, dtype=np.float64)
    verified = np.asarray(verified, dtype=bool)
    n_points, n_frames = verified.shape
    out = positions.copy()
    for i, start, stop in _unverified_stretches(verified, rows):
        frames = np.arange(start, stop)
        fwd = carry(i, start - 1, stop - 1) if start > 0 else None
        bwd = carry(i, stop, start)[::-1] if stop < n_frames else None
        estimate = _blend_ends(start, stop, fwd, bwd)
        off = np.linalg.norm(positions[i, frames] - estimate, axis=1)
        # NaN (no carry reached the frame) compares False: the fill already there stays.
        take = off <= radius * np.sqrt(_near_end(start, stop, n_frames))
        if apart > 0 and n_points > 1:
            others = np.delete(positions[:, frames], i, axis=0)  # (P-1, L, 2)
            gap = np.linalg.norm(others - np.nan_to_num(estimate)[None], axis=2)
            take &= gap.min(axis=0) > apart
        out[i, frames] = np.where(take[:, None], estimate, positions[i, frames])
    return out


#: Half size of the patches :func:`patch_correlation` compares (15x15).
PATCH_RADIUS = 7


def patch_correlation(gray_a: np.ndarray, xy_a: np.ndarray, gray_b: np.ndarray,
                      xy_b: np.ndarray) -> float:
    """Normalised correlation of the 15x15 patches around sub-pixel ``xy_a`` in
    ``gray_a`` and ``xy_b`` in ``gray_b`` (each (H, W) uint8); 0 where either patch is
    flat (as OpenCV scores it: nothing to compare, which a threshold counts as a
    change)."""
    size = (2 * PATCH_RADIUS + 1, 2 * PATCH_RADIUS + 1)
    pa = cv2.getRectSubPix(gray_a, size, (float(xy_a[0]), float(xy_a[1])), patchType=cv2.CV_32F)
    pb = cv2.getRectSubPix(gray_b, size, (float(xy_b[0]), float(xy_b[1])), patchType=cv2.CV_32F)
    score = float(cv2.matchTemplate(pb, pa, cv2.TM_CCOEFF_NORMED)[0, 0])
    return score if np.isfinite(score) else 0.0
