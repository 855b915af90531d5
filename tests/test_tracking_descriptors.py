"""The dense SIFT descriptor equals OpenCV's SIFT.compute at whole pixels."""

import cv2
import numpy as np
from skimage import data

from livesketch.tracking.descriptors import blurred_frame, descriptor_grid, descriptors_at


def test_matches_opencv_sift_compute():
    gray = cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2GRAY)[:200, :260]
    h, w = gray.shape
    rng = np.random.default_rng(0)
    pts = np.column_stack([rng.integers(0, w, 150), rng.integers(0, h, 150)]).astype(float)
    pts[:3] = [[0, 0], [w - 1, h - 1], [2, 100]]  # border cases
    kps = [cv2.KeyPoint(float(x), float(y), 1.5, 0) for x, y in pts]
    kept, ref = cv2.SIFT_create().compute(gray, kps)
    assert len(kept) == len(pts)
    ours = descriptors_at(blurred_frame(gray), (h, w), pts)
    as_bytes = np.clip(np.rint(ours * 512), 0, 255)
    # OpenCV rounds to bytes after the same float sums: at most one unit of rounding apart.
    assert np.abs(as_bytes - ref).max() <= 1.0
    assert np.mean(as_bytes != ref) < 0.01


def test_grid_equals_single_descriptors():
    gray = cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2GRAY)[:120, :160]
    b = blurred_frame(gray)
    centers = np.array([[40, 50], [100, 30]])
    grid = descriptor_grid(b, gray.shape, centers, 2)
    for dy in range(-2, 3):
        for dx in range(-2, 3):
            single = descriptors_at(b, gray.shape, centers + [dx, dy])
            np.testing.assert_allclose(grid[:, dy + 2, dx + 2], single, atol=1e-6)
    assert np.allclose(np.linalg.norm(grid, axis=-1), 1.0, atol=1e-5)


def test_descriptors_on_several_frames_match_one_frame_calls():
    gray = cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2GRAY)[:120, :160]
    b0 = blurred_frame(gray)
    b1 = blurred_frame(np.ascontiguousarray(gray[:, ::-1]))
    pts = np.array([[40.25, 50.5], [100.0, 30.0], [0.0, 119.0]])
    both = descriptors_at([b0, b1, b0], gray.shape, pts)
    np.testing.assert_allclose(both[0], descriptors_at(b0, gray.shape, pts[:1])[0], atol=1e-6)
    np.testing.assert_allclose(both[1], descriptors_at(b1, gray.shape, pts[1:2])[0], atol=1e-6)
    np.testing.assert_allclose(both[2], descriptors_at(b0, gray.shape, pts[2:])[0], atol=1e-6)
