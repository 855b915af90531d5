"""The colour entries of the appearance vector: Lab window statistics, their grid layout,
and that with weight 0 every distance is the paper's."""

import cv2
import numpy as np
import pytest

from livesketch.io.video import ArrayVideo
from livesketch.tracking import TrackerParams, TrackerSession
from livesketch.tracking.appearance import APPEARANCE_SIZE, appearance_at, appearance_grid
from livesketch.tracking.colour import colour_grid, colour_image
from livesketch.tracking.descriptors import descriptor_grid, descriptors_at, squared_distances
from livesketch.tracking.frame_cache import compute_features
from livesketch.tracking.synthetic import translation_clip


def test_a_plain_colour_has_its_lab_colour_at_half_resolution():
    frame = np.zeros((20, 30, 3), np.uint8)
    frame[:] = (200, 40, 90)
    lab = cv2.cvtColor(frame[:1, :1], cv2.COLOR_RGB2LAB)[0, 0]
    out = colour_image(frame, 6)
    assert out.shape == (10, 15, 3) and out.dtype == np.uint8
    np.testing.assert_array_equal(out, np.broadcast_to(lab, (10, 15, 3)))
    # A gray frame has neutral a and b; odd sizes round up.
    gray = colour_image(np.full((9, 7), 77, np.uint8), 2)
    assert gray.shape == (5, 4, 3)
    np.testing.assert_array_equal(gray[..., 1:], 128)


def test_the_mean_is_over_the_half_size_window():
    frame = np.zeros((18, 18, 3), np.uint8)
    frame[:, :8] = 255  # white on half-resolution columns 0-3, black from column 4
    out = colour_image(frame, 2)  # 3x3 window at half resolution
    white = cv2.cvtColor(frame[:1, :1], cv2.COLOR_RGB2LAB)[0, 0, 0].astype(np.float64)
    assert out[4, 2, 0] == round(white)  # columns 1-3: all white
    assert abs(int(out[4, 3, 0]) - 2 * white / 3) <= 0.5  # columns 2-4
    assert abs(int(out[4, 4, 0]) - white / 3) <= 0.5  # columns 3-5
    assert out[4, 5, 0] == 0


def test_the_colour_grid_is_laid_out_as_the_descriptor_grid():
    # Colour that encodes the half-resolution position: L = column, a = row.
    img = np.zeros((20, 25, 3), np.uint8)
    img[..., 0] = np.arange(25)[None, :]
    img[..., 1] = np.arange(20)[:, None]
    centers = np.array([[10.0, 20.0], [30.4, 5.6]])
    grid = colour_grid(img, (40, 50), centers, 2, 0.5)
    assert grid.shape == (2, 5, 5, 3)
    for n, (x, y) in enumerate(np.rint(centers)):
        for j in range(5):
            for i in range(5):
                assert grid[n, j, i, 0] == 0.5 * ((x + i - 2) // 2)
                assert grid[n, j, i, 1] == 0.5 * ((y + j - 2) // 2)
    # A list gives each centre its own frame; outside the frame, the nearest pixel.
    both = colour_grid([img, img[::-1].copy()], (40, 50), np.array([[0.0, 0.0]] * 2), 1, 1.0)
    assert both[0, 0, 0, 0] == 0 and both[1, 0, 0, 1] == 19
    edge = colour_grid(img, (40, 50), np.array([[49.0, 39.0]]), 1, 1.0)
    assert edge[0, 2, 2, 0] == 24 and edge[0, 2, 2, 1] == 19


def _frame():
    rng = np.random.default_rng(5)
    small = rng.integers(0, 256, (12, 16, 3), dtype=np.uint8)
    return cv2.resize(small, (128, 96), interpolation=cv2.INTER_CUBIC)


def test_with_weight_zero_the_vector_is_the_paper_descriptor_and_zeros():
    feat = compute_features(_frame(), colour_weight=0.0)
    pos = np.array([[40.25, 30.5], [70.0, 60.0]])
    vec = appearance_at(feat, pos)
    assert vec.shape == (2, APPEARANCE_SIZE)
    np.testing.assert_array_equal(vec[:, :128], descriptors_at(feat.blurred, feat.shape, pos))
    np.testing.assert_array_equal(vec[:, 128:], 0.0)
    grid = appearance_grid(feat, np.array([[40, 30]]), 2)
    np.testing.assert_array_equal(grid[..., :128],
                                  descriptor_grid(feat.blurred, feat.shape,
                                                  np.array([[40, 30]]), 2))


def test_distances_add_the_weighted_colour_difference():
    frame = _frame()
    w = 0.02
    feat = compute_features(frame, colour_radius=4, colour_weight=w)
    a = appearance_at(feat, np.array([[40.0, 30.0]]))
    b = appearance_at(feat, np.array([[80.0, 50.0]]))
    col = colour_image(frame, 4).astype(np.float64)
    expected = (squared_distances(a[:, :128], b[:, :128])[0, 0]
                + w * w * np.sum((col[15, 20] - col[25, 40]) ** 2))
    assert squared_distances(a, b)[0, 0] == pytest.approx(expected, rel=1e-5)


def test_a_static_video_still_gives_still_tracks_with_colour():
    frames, _ = translation_clip(n_frames=6, velocity=(0, 0))
    s = TrackerSession(ArrayVideo(frames), TrackerParams(colour_weight=0.05))
    s.add_point(0, {0: (40.5, 30.0)})
    res = s.solve()[0]
    assert res.visible.all()
    np.testing.assert_allclose(res.positions, np.tile([40.5, 30.0], (6, 1)), atol=1e-6)


def test_a_negative_colour_setting_is_refused():
    with pytest.raises(ValueError, match="colour_weight"):
        TrackerParams(colour_weight=-0.1)
    with pytest.raises(ValueError, match="colour_radius"):
        TrackerParams(colour_radius=-1)
