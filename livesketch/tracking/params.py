"""Tracking parameters with the defaults we settled on (paper Eq. 1-2 and DESIGN.md)."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

#: Most appearance candidates per frame and point: the shortest-path search grows with the
#: square of it (1000 ran for more than 5 minutes on a 132-frame clip).
MAX_CANDIDATES = 64


@dataclass(frozen=True)
class TrackerParams:
    """Weights and sizes of the tracker.

    Units: descriptors are unit length, so the appearance terms ``a`` and ``u`` (squared
    descriptor distances) lie in [0, 2]. The velocity term ``d`` is the squared
    displacement in units of ``motion_scale`` pixels, so ``lambda_d = 4`` means a move of
    ``motion_scale`` px per frame costs as much as an appearance deviation of 4. The
    defaults weigh continuity (``u``, ``d``) well above the deviation from the keyframes
    (``a``, weight 1 in Eq. 1): on non-rigid objects ``a`` grows as the object changes,
    and a lighter continuity term lets the path wander to better-looking but wrong
    places.

    Attributes
    ----------
    lambda_d, lambda_u, lambda_o : float
        Weights of the velocity term, the appearance-update term and the per-skip
        occlusion cost (Eq. 1 and the skip edges of Fig. 4).
    skip : int
        m: an edge may jump up to ``skip`` frames ahead; the frames in between are
        reported occluded.
    max_appearance : float or None
        Candidates whose appearance deviation ``min_k a`` exceeds this are not nodes of
        the graph (unless a frame would stay empty for longer than a skip can jump), so
        an occluded point is skipped rather than walked over the occluder. Off by default:
        on real clips the deviation of correct positions from the keyframes grows past any
        fixed limit as the object turns and deforms (DAVIS goat: 0.95 -> 0.66 of the
        positions inside the mask with a limit of 0.7).
    max_candidates : int
        Appearance candidates kept per frame and point (the chains of the local tracker
        from each keyframe come on top).
    motion_scale : float or None
        Pixels that make ``d = 1``; None picks 1% of the frame diagonal.
    search_radius : float or None
        Half size in px of the appearance search window around the point's predicted
        position; None searches the whole frame.
    refresh_window : int
        After an edit, frames this far from it are searched again for positions that look
        like the new keyframe (the rest keep their candidates, so a re-solve stays fast).
    refresh_radius : float
        Half size in px of that search window, centred on the track before the edit.
    template_radius : int
        Half size (in half-resolution pixels) of the correlation template that proposes
        appearance candidates, which SIFT distances then rank and refine.
    lk_window, lk_levels : int
        Pyramidal Lucas-Kanade window and levels of the local tracker.
    lk_fb_threshold : float or None
        A Lucas-Kanade step whose backward flow misses its start by more than this many
        pixels is dropped (None keeps every step with a good status).
    group_threshold : float
        Points whose keyframe descriptors are closer than this (squared distance) form an
        ambiguity group.
    overlap_radius : float
        Two tracks closer than this (px) on a frame overlap there (E_o of Eq. 2): half
        the 9x9 descriptor patch, so the two read more than half of one patch and Eq. 1
        cannot tell them apart (at 3 px, look-alike tracks 3-4 px apart on one 13 px disc
        of a 320x240x60 clip did not overlap).
    ambiguity_radius : float
        Members of a group whose best tracks come this close (px) get alternative
        trajectories and a joint selection; others keep their best track.
    beta : float
        Weight of the overlap energy in Eq. 2.
    n_paths : int
        Candidate trajectories per point of a group (the best one included).
    max_overlap_fraction : float
        Candidate trajectories of one point share at most this fraction of the frames.
    max_cost_ratio : float
        Candidate trajectories cost at most this multiple of the best one.
    crossing_by_looks : bool
        With ``untangle_crossings``, two tracks' tails are exchanged only where the
        exchanged tails do not look less like their own points (``min_k a``) on more
        of the frames after the meeting, where both ways are seen, than they look more
        like them. The crossing check proposes an exchange from motion alone (the
        smaller change of velocity) and its cost test allows 4x the kept pair's E_tr,
        so two look-alikes that met and turned back (a bounce: wing tips, hands) were
        exchanged: on the benchmark's bounce clips (``synthetic.bounce_clip``, 12
        configurations) 6 swapped identities, none with this; the six look-alike
        crossing configurations stay right (the exchanged tails look better on most
        frames). Each frame reads the part a tail is on, not its position alone (the
        best look within ``ambiguity_radius``): read at the positions, the two bounces
        at 192x144 with the centres half a radius apart still swapped, their tails
        lagging the discs by 5 px of an 8 px radius.
    coherent_motion : bool
        Measure the velocity term relative to the median motion of all points' local
        tracker chains (an addition to the paper, see
        :meth:`livesketch.tracking.session.TrackerSession._chain_motion`); False is
        Eq. 1 as written.
    steady_update : float
        Chain steps whose descriptor changes by more than this (squared distance) are
        left out of that common motion.
    untangle_crossings : bool
        After the joint selection, exchange the tails of two tracks of a group that meet
        and turn back (an addition to the paper, see
        :func:`livesketch.tracking.ambiguity.crossing_swaps`). Two tracks meet within
        half ``lk_window`` (where their Lucas-Kanade windows share most pixels), not
        ``ambiguity_radius``: tracks that lag their parts turn back farther apart (the
        benchmark's look-alike pair variants: 12 -> 14 of 36 kept, 4 -> 0 swapped;
        every other row unchanged but the limb clip at 3x, delta_avg 0.652 -> 0.656).
    verify_visibility : bool
        Report a frame visible only where the evidence supports the path's position (an
        addition to the paper, see :mod:`livesketch.tracking.visibility`): a run of
        Lucas-Kanade steps agreeing with the track from a keyframe, or an appearance
        close to the keyframes relative to the point's recent verified frames. Eq. 1
        has no "not found": a point lost for longer than a skip is given a position on
        every frame, usually a steady background texture; with this on, such frames are
        reported occluded. DAVIS, 20 points on each of five clips: visible positions
        inside the object mask 0.813 -> 0.997, at the price of fewer positions shown
        (0.763 -> 0.538 of all; goat 0.754; see ``bridge_skips`` and ``flow_voters``).
        With a fixed 2 px flow tolerance, no re-lock and an empty neighbour vote taken
        as agreement: 0.966, 0.522, goat 0.644.
    flow_tolerance : float
        Largest gap between the track's next position and the local tracker's, and
        largest forward-backward error, for a step to count as verified by the flow, in
        motion scales (0.4: 3.9 px at 854x480, 1.6 px at 320x240; a fixed 2 px was
        strict at DAVIS size, where goat's fur steps miss by 2-4.5 px while staying on
        the goat, and loose on small frames).
    reacquire_ratio, reacquire_limit, reacquire_update : float
        After a skipped frame or a failed flow step a position is visible again when it
        looks like the point: ``min_k a`` at most ``reacquire_ratio`` times the median
        over the point's recent verified frames and at most ``reacquire_limit``, or its
        descriptor within ``reacquire_update`` (squared distance) of the one at the
        point's last verified frame; and it passes the neighbour test.
    coherence_radius : float or None
        The neighbour test of a re-acquisition, in motion scales per square root of the
        frames since the point's last verified frame: its displacement since then must
        be within this of the median displacement of its nearest other points verified
        on both frames (by their flow runs only, see ``flow_voters``; the points a
        user clicks on one object move together; a position on the background moves
        with the camera instead). None skips the test.
    relock_radius : float or None
        Re-lock by the flow after a failed flow step (see
        :func:`livesketch.tracking.visibility.verified_visibility`): a position reached by
        an agreeing flow step, with no skip since the point's last verified frame, is
        visible again when its displacement since that frame is within this many motion
        scales of the median displacement of its nearest other points (verified without
        re-locks; by their flow runs only with ``flow_voters``), however long ago that
        frame was. None: a failed step is followed only
        by an appearance re-acquisition.
    appearance_memory : int
        Verified frames that median is taken over (the most recent ones).
    flow_voters : bool
        The neighbour tests (re-acquisition and re-lock) count a neighbour only on the
        frames an unbroken run of agreeing flow steps from one of its keyframes verifies,
        not where it was re-acquired by its looks. On DAVIS dance-twirl the points lost
        on the crowd behind the dancer look like themselves there now and then, and as
        voters they let each other back in (visible positions inside the mask 0.680 with
        ``bridge_skips``, 0.964 with this). False: a neighbour votes wherever its
        appearance alone re-acquired it (the earlier rule).
    bridge_skips : bool
        Before the check, a skip edge of the path that a chain of agreeing Lucas-Kanade
        steps crosses (from the position before the skip to within the flow tolerance
        of the one after it) is no occlusion: its frames become visible path frames on
        the flow's positions (see :func:`livesketch.tracking.visibility.bridge_skips`).
        Eq. 1 skips m frames whenever their appearance deviations cost more than a
        skip, which on a deforming object is often (DAVIS goat: 0.170 of the positions
        skipped, 0.063 with this). DAVIS five clips, with ``flow_voters``: positions
        reported visible 0.514 -> 0.538 (goat 0.675 -> 0.754), visible inside the mask
        0.997 both; synthetic delta_avg and occlusion accuracy unchanged (0.912, 0.970).
    fill_hidden : bool
        Positions of the frames not verified follow the verified motion of the point's
        nearest neighbours from the verified frames on either side (see
        :func:`livesketch.tracking.visibility.neighbour_fill`) instead of the path's
        positions there (usually the background) or a straight line, where the path
        departs from that motion. DAVIS: all positions inside the mask 0.748 -> 0.840;
        synthetic delta_avg 0.900 -> 0.912.
    report_consistent : bool
        With ``fill_hidden``, a frame the check does not verify is still reported
        visible where the path has a position of its own there (a candidate of Eq. 1,
        or a bridge's flow position across a skip) and the neighbours' motion vouches
        for it (the fill carried an estimate from verified neighbour steps and kept the
        path's position, see ``with_agreement`` of
        :func:`livesketch.tracking.visibility.neighbour_fill`): hidden is then where
        Eq. 1 skipped or the object's motion contradicts the path, as the issue's
        "visibility from evidence" asks, not wherever a run of agreeing flow steps broke
        (a blurred or turning part). A point with too few verified neighbours to carry
        it gains nothing (a lone point that vanishes stays hidden). Positions do not
        change: the fill of the other points anchors on the verified frames only.
        TAP-Vid average Jaccard (positions and visibility together), off -> on: BADJA
        at the PCK-T radius dog 0.289 -> 0.274, horsejump-high 0.161 -> 0.201;
        synthetic 0.838 -> 0.838 (occlusion accuracy 0.970 -> 0.971); limb clip 0.436
        -> 0.550, 0.199 -> 0.482, 0.139 -> 0.434 at 1x / 2x / 3x; labelled visible
        joints reported visible 0.433 -> 0.497 and 0.161 -> 0.201, of them within the
        radius 0.770 -> 0.671 and 1.000 -> 1.000; DAVIS positions reported visible
        0.538 -> 0.557, of them inside the mask 0.997 -> 0.994 (dance-twirl 0.964 ->
        0.947).
    keep_untouched : bool
        A re-solve after an edit solves the edited point's look-alike group together
        (Eq. 2); a member it did not edit, whose chosen path comes out the same, keeps
        its published track instead of being checked and filled again against the
        edited point's new track. Otherwise a drag moves points the user did not touch:
        on BADJA dog, 30 drags one at a time (each on the worst labelled frame) moved
        253 frames of other points, fixing 2 labels and breaking 7; with this none
        (PCK-T after the 30 drags 0.795 -> 0.825; horsejump-high's groups never met:
        0 either way). The oracle's figures are unchanged (4.08 / 5.89 edits per point
        per 100 frames), the limb clip's 4 px oracle 30 -> 29 edits at 1x. The last
        ``session.CHECKED_PATHS`` paths of each point are remembered, so the live
        previews of a drag, which solve the group at each position passed, leave an
        untouched member as it was when its path comes back. A member whose path Eq. 2
        changes keeps the track it was last given for its keyframes (solved for its own
        sake, or adopted from a saved project, ``TrackerSession.adopt``) unless another
        member's path or track runs into it (see
        :mod:`livesketch.tracking.session_keep`); else it is checked again.
    fill_by_flow : float or None
        With ``fill_hidden``, an unverified frame takes the point's own Lucas-Kanade
        flow from the verified frames on either side, blended in time, where that lies
        within ``fill_by_flow * motion_scale * sqrt(g)`` of the neighbours' fill and
        off every other point's track (``overlap_radius``); see
        :func:`livesketch.tracking.visibility.flow_fill`. None (the default): the
        neighbours' fill only. Off because what it gains in positions it costs in
        edits (``benchmarks/bench_tracking.py``, off / 4.0): BADJA PCK-T dog 0.439 /
        0.480, horsejump-high 0.309 / 0.309, but oracle edits per point per 100
        frames 4.08 / 4.33 and 5.89 / 6.00; synthetic delta_avg 0.912 / 0.912, after
        an occlusion 0.924 / 0.921; look-alike rows ok; DAVIS containment 0.997 /
        0.997, all positions inside the mask 0.867 / 0.866. Without the patch test and
        the overlap test: PCK-T 0.509 / 0.342, but synthetic 0.901, after an occlusion
        0.875 (the flow rides the sweeping bar) and the 320x240x48 look-alike pair on
        the other disc on 9 of 48 frames.
    fill_flow_ncc : float
        A carry of ``fill_by_flow`` ends at a step whose 15x15 patch correlates below
        this with the patch before it (something came over the point).
    drift_correction : bool
        A Lucas-Kanade chain from one keyframe that reaches the next is also offered with
        its drift spread out linearly so that it meets that keyframe (an addition to the
        paper, see :mod:`livesketch.tracking.drift`): one drag then corrects every frame
        back to the keyframe before it.
    flow_chains : bool
        Chains from each keyframe also follow OpenCV's dense DIS flow (an addition to
        the paper, see :mod:`livesketch.tracking.dense_flow`): they go on where a
        Lucas-Kanade chain stops (fast motion, plain fur).
    colour_weight : float
        Weight of the colour around a position in its appearance vector (an addition to
        the paper, see :mod:`livesketch.tracking.colour`): squared appearance distances
        add ``colour_weight^2`` times the squared difference of the Lab means over the
        window. 0 (the default) gives the paper's gradient descriptor alone. Off
        because its gain did not hold up: at 0.015 BADJA PCK-T over all joints rose
        (dog 0.439 -> 0.474, horsejump-high 0.309 -> 0.362), but the oracle's edits
        rose too (4.08 -> 4.42, 5.89 -> 6.21), DAVIS positions inside the mask fell
        (0.867 -> 0.838), and with nine points of the clips' joints placed in the
        app the dog's PCK-T fell (0.50 -> 0.40) while the horse's rose (0.16 ->
        0.26). The sweep is in ``docs/beyond-the-paper.md``.
    colour_radius : int
        Half size of the colour window in full-resolution px (computed at half
        resolution, 9x9 there at 8).
    cache_bytes : int
        Memory budget of the per-frame cache (gray frames, pyramids, blurred frames).
    flow_cache_bytes : int
        Memory budget of the dense flow fields (used only with ``flow_chains``).
    """

    lambda_d: float = 4.0
    lambda_u: float = 16.0
    lambda_o: float = 20.0
    skip: int = 10
    max_appearance: float | None = None
    max_candidates: int = 6
    motion_scale: float | None = None
    search_radius: float | None = None
    template_radius: int = 5
    refresh_window: int = 20
    refresh_radius: float = 96.0
    lk_window: int = 21
    lk_levels: int = 3
    lk_fb_threshold: float | None = None
    group_threshold: float = 0.5
    overlap_radius: float = 4.5
    ambiguity_radius: float = 8.0
    beta: float = 0.25
    n_paths: int = 4
    max_overlap_fraction: float = 0.25
    max_cost_ratio: float = 4.0
    coherent_motion: bool = True
    steady_update: float = 0.3
    untangle_crossings: bool = True
    crossing_by_looks: bool = True
    verify_visibility: bool = True
    flow_tolerance: float = 0.4
    reacquire_ratio: float = 2.0
    reacquire_limit: float = 0.5
    reacquire_update: float = 0.5
    coherence_radius: float | None = 1.0
    relock_radius: float | None = 0.75
    appearance_memory: int = 10
    bridge_skips: bool = True
    flow_voters: bool = True
    fill_hidden: bool = True
    report_consistent: bool = True
    keep_untouched: bool = True
    fill_by_flow: float | None = None
    fill_flow_ncc: float = 0.7
    drift_correction: bool = False
    flow_chains: bool = False
    colour_weight: float = 0.0
    colour_radius: int = 8
    cache_bytes: int = 512 * 1024 * 1024
    flow_cache_bytes: int = 192 * 1024 * 1024

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            # A NaN weight or radius passes every comparison below and fills the tracks
            # with NaN; an infinite one makes the path's energy NaN.
            if isinstance(value, float) and not math.isfinite(value):
                raise ValueError(f"{f.name} must be a finite number, got {value}")
        if self.skip < 1:
            raise ValueError("skip (m) must be at least 1")
        if not 1 <= self.max_candidates <= MAX_CANDIDATES:
            raise ValueError(f"max_candidates must be between 1 and {MAX_CANDIDATES} "
                             f"(the search grows with its square), got {self.max_candidates}")
        if self.colour_radius < 0:
            raise ValueError(f"colour_radius must not be negative, got {self.colour_radius}")
        for name in ("lambda_d", "lambda_u", "lambda_o", "beta", "colour_weight"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must not be negative")
        for name in ("search_radius", "motion_scale"):
            value = getattr(self, name)
            if value is not None and value <= 0:
                raise ValueError(f"{name} must be positive (or left out), got {value}")

    def scale_for(self, width: int, height: int) -> float:
        """The motion scale in px for a frame of ``width`` x ``height``."""
        if self.motion_scale is not None:
            return float(self.motion_scale)
        return 0.01 * float((width**2 + height**2) ** 0.5)
