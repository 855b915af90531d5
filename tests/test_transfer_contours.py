"""Video object outline (GrabCut), drawn outlines and the sketch outline."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from conftest import shared_data_or_skip

from livesketch.core.errors import TransferError
from livesketch.transfer.motion_seeds import motion_masks
from livesketch.transfer.sketch_contour import bounded_space, ink_hull, sketch_contour
from livesketch.transfer.video_contour import (
    drawn_contour,
    polygon_mask,
    video_object_contour,
)


def scene(h: int = 120, w: int = 160) -> tuple[np.ndarray, np.ndarray]:
    """A textured orange ellipse on a textured blue-green background, and its mask."""
    rng = np.random.default_rng(7)
    img = np.empty((h, w, 3), np.uint8)
    img[:] = (40, 110, 150)
    obj = np.zeros((h, w), np.uint8)
    cv2.ellipse(obj, (80, 62), (45, 28), 20, 0, 360, 1, -1)
    img[obj > 0] = (230, 140, 40)
    noisy = img.astype(int) + rng.integers(-20, 21, img.shape)
    return np.clip(noisy, 0, 255).astype(np.uint8), obj.astype(bool)


def iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / (a | b).sum())


POINTS = np.array([[46.0, 50.0], [114.0, 74.0], [80.0, 62.0], [74.0, 44.0], [86.0, 80.0]])


def test_grabcut_finds_the_object_around_the_points():
    frame, truth = scene()
    result = video_object_contour(frame, POINTS)
    assert not result.fallback
    assert iou(result.mask, truth) > 0.9
    assert result.contour.shape[1] == 2
    assert polygon_mask(result.contour, 160, 120)[62, 80]


def test_grabcut_on_a_flat_frame_falls_back_to_the_grown_hull_and_says_so():
    frame = np.full((120, 160, 3), 128, np.uint8)
    result = video_object_contour(frame, POINTS)
    assert result.fallback
    assert "no object" in result.message and "outline" in result.message
    # Every point is inside the fallback outline, with room around it.
    for x, y in POINTS:
        assert cv2.pointPolygonTest(result.contour.astype(np.float32), (x, y), True) >= 9.0


def test_single_point_fallback_is_a_proper_region():
    frame = np.full((120, 160, 3), 128, np.uint8)
    result = video_object_contour(frame, [[80.0, 60.0]])
    assert result.fallback
    assert result.mask.sum() > 250  # a disc of radius ~10 px


@pytest.mark.parametrize("bad", [[[170.0, 50.0]], [[10.0, -3.0]], [[np.nan, 4.0]]])
def test_points_outside_the_frame_are_refused_by_number(bad):
    frame, _ = scene()
    pts = np.vstack([POINTS[:2], bad])
    with pytest.raises(TransferError, match="control point 3"):
        video_object_contour(frame, pts)


def test_no_points_and_bad_frame_are_refused():
    frame, _ = scene()
    with pytest.raises(TransferError, match="no control points"):
        video_object_contour(frame, np.zeros((0, 2)))
    with pytest.raises(TransferError, match="RGB image"):
        video_object_contour(frame[..., 0], POINTS)


def test_drawn_outline_replaces_segmentation():
    outline = [[10, 10], [60, 10], [60, 40], [10, 40]]
    result = drawn_contour(outline, 160, 120)
    assert not result.fallback
    assert result.mask.sum() == 51 * 31
    with pytest.raises(TransferError, match="drawn outline"):
        drawn_contour([[1, 1], [2, 2]], 160, 120)


def circle(cx, cy, r, n=80):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])


def test_sketch_outline_wraps_a_closed_stroke():
    outline = sketch_contour([circle(50, 50, 30)], [2.0], (100, 100), [True])
    radii = np.hypot(outline[:, 0] - 50, outline[:, 1] - 50)
    # On the ink's outer edge (r = 30 + half the width), within a raster pixel.
    assert radii.min() > 30.8
    assert radii.max() < 31.3


def test_a_dropped_empty_stroke_keeps_the_widths_with_their_strokes():
    # The empty first stroke is skipped; its width (40) must not pass to the circle.
    outline = sketch_contour([np.zeros((0, 2)), circle(50, 50, 30)], [40.0, 2.0], (100, 100),
                             [False, True])
    radii = np.hypot(outline[:, 0] - 50, outline[:, 1] - 50)
    assert radii.min() > 30.8
    assert radii.max() < 31.3


def test_sketch_outline_bridges_a_small_gap_and_ignores_inner_strokes():
    arc = circle(50, 50, 30)[:76]  # a circle with a gap of ~7 units
    eye = circle(45, 45, 3)
    outline = sketch_contour([arc, eye], [2.0, 1.0], (100, 100), [False, True])
    area = 0.5 * abs(np.dot(outline[:, 0], np.roll(outline[:, 1], -1))
                     - np.dot(np.roll(outline[:, 0], -1), outline[:, 1]))
    assert np.pi * 30**2 < area < np.pi * 31.5**2


ZIGZAG = np.array([[10.0, 50.0], [30.0, 20.0], [50.0, 50.0], [70.0, 20.0], [90.0, 50.0]])
NARROW_V = np.array([[10.0, 50.0], [30.0, 20.0], [50.0, 50.0]])


@pytest.mark.parametrize(
    "strokes",
    [
        [np.array([[0.0, 0.0], [100.0, 0.0]])],
        [np.array([[0.0, 0.0], [50.0, 40.0], [100, 0]])],
        # The closing fills the bays of a zig-zag and the inside of a narrow V, but the
        # strokes bound nothing there: they were accepted before, with a made-up outline.
        [ZIGZAG],
        [NARROW_V],
    ],
    ids=["line", "arc", "zig-zag", "narrow V"],
)
def test_sketch_without_a_closed_outline_is_refused(strokes):
    with pytest.raises(TransferError, match="no closed outline"):
        sketch_contour(strokes, [2.0] * len(strokes), (100, 100))


def test_a_gap_narrower_than_the_space_behind_it_bounds_that_space():
    ink = np.zeros((200, 200), np.uint8)
    cv2.circle(ink, (100, 100), 60, 1, 6)
    ink[90:111, 150:170] = 0  # a 21 px gap in the ring's right side
    inside = np.zeros_like(ink)
    cv2.circle(inside, (100, 100), 56, 1, -1)
    # Discs of radius 10 get through the gap (free width about 21 px) ...
    assert not bounded_space(ink, 8.0)[100, 100]
    # ... discs of radius 11 up to the ring's inner radius (57) fit inside and cannot.
    bounded = bounded_space(ink, 16.0)
    assert bounded[inside > 0].mean() > 0.95
    assert not bounded[:, :30].any() and not bounded[100, 175]


def test_a_notch_bounds_nothing_however_wide_the_gap_allowed():
    ink = np.zeros((320, 320), np.uint8)  # the border is free space wider than 60 px
    cv2.polylines(ink, [np.array([[80, 220], [160, 100], [240, 220]], np.int32)[:, None]],
                  False, 1, 6)
    assert not bounded_space(ink, 60.0).any()


def test_every_real_outline_drawing_still_has_an_outline():
    folder = shared_data_or_skip("sketches", "openmoji")
    from livesketch.io.sketch_file import load_sketch

    files = sorted(folder.glob("*.svg"))
    assert len(files) == 9
    for f in files:
        sk = load_sketch(f)
        outline = sketch_contour([s.points for s in sk.strokes], [s.width for s in sk.strokes],
                                 (sk.width, sk.height), [s.closed for s in sk.strokes])
        assert len(outline) > 50, f.name


def test_ink_hull_is_the_strokes_hull_or_for_a_line_the_inks():
    tee = [np.array([[0.0, 0.0], [100.0, 0.0]]), np.array([[50.0, 0.0], [50.0, 80.0]])]
    hull = ink_hull(tee, [4.0, 4.0])
    assert sorted(map(tuple, hull)) == [(0.0, 0.0), (50.0, 80.0), (100.0, 0.0)]
    # A straight line's points bound no area; its ink (width 2) does.
    line = ink_hull([np.array([[0.0, 0.0], [40.0, 0.0], [100.0, 0.0]])], [2.0])
    assert sorted(map(tuple, line)) == [(-1.0, -1.0), (-1.0, 1.0), (101.0, -1.0),
                                        (101.0, 1.0)]
    with pytest.raises(TransferError, match="span no area"):
        ink_hull([np.array([[0.0, 0.0], [100.0, 0.0]])], [0.0])


def test_sketch_without_strokes_is_refused():
    with pytest.raises(TransferError, match="no strokes"):
        sketch_contour([], [], (100, 100))


def moving_scene(shift: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A textured object beside a still look-alike of the same colours (a reflection).

    The object (a 50 x 36 block) is moved ``shift`` pixels right; the look-alike below it,
    touching it, and the background stay where they are. Returns the frame and the
    object's mask.
    """
    rng = np.random.default_rng(11)
    h, w = 120, 160
    frame = np.clip((40, 110, 150) + rng.integers(-25, 26, (h, w, 3)), 0, 255)
    look = np.clip((230, 140, 40) + rng.integers(-25, 26, (h, w, 3)), 0, 255)
    obj_tex = np.clip((230, 140, 40) + rng.integers(-25, 26, (h, w, 3)), 0, 255)
    frame[62:86, 50:100] = look[62:86, 50:100]
    obj = np.zeros((h, w), bool)
    obj[26:62, 50 + shift:100 + shift] = True
    frame[26:62, 50 + shift:100 + shift] = obj_tex[26:62, 50:100]
    return frame.astype(np.uint8), obj


MOVING_POINTS = np.array([[60.0, 34.0], [90.0, 34.0], [60.0, 54.0], [90.0, 54.0], [75.0, 44.0]])


def test_motion_to_the_next_frame_keeps_the_still_look_alike_out():
    frame, truth = moving_scene()
    neighbour, _ = moving_scene(shift=3)
    with_motion = video_object_contour(frame, MOVING_POINTS, neighbour_frame=neighbour)
    assert iou(with_motion.mask, truth) > 0.9
    assert not with_motion.fallback and "motion" in with_motion.message


def test_a_still_or_mismatched_neighbour_frame_changes_nothing():
    frame, _ = moving_scene()
    plain = video_object_contour(frame, MOVING_POINTS)
    assert motion_masks(frame, frame, MOVING_POINTS, (40, 16, 110, 96)) is None
    assert motion_masks(frame, frame[:60], MOVING_POINTS, (40, 16, 110, 96)) is None
    for other in (frame.copy(), frame[:60].copy()):
        again = video_object_contour(frame, MOVING_POINTS, neighbour_frame=other)
        assert np.array_equal(again.mask, plain.mask)
        assert "motion" not in again.message


def test_motion_masks_mark_the_moving_block_and_the_still_surroundings():
    frame, truth = moving_scene()
    neighbour, _ = moving_scene(shift=3)
    box = (40, 16, 110, 96)
    object_like, background_like = motion_masks(frame, neighbour, MOVING_POINTS, box)
    inner = np.zeros_like(truth)
    inner[32:56, 56:94] = True  # away from the edges, where flow blurs across them
    assert object_like[inner].mean() > 0.9
    assert not background_like[inner].any()
    # The still look-alike below, away from the object's edge, is background-like.
    assert background_like[70:84, 56:94].mean() > 0.5
    assert object_like[70:84, 56:94].mean() < 0.1
    # Nothing is marked outside the box.
    assert not (object_like | background_like)[:, :40].any()
