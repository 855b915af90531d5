"""Shape context correspondence, mean-value coordinates, similarity fit and point mapping."""

from __future__ import annotations

import numpy as np
import pytest
from skimage.measure import points_in_poly

from livesketch.core.errors import TransferError
from livesketch.transfer.contour_sampling import orient, resample_closed
from livesketch.transfer.mapping import transfer_points
from livesketch.transfer.mean_value import mean_value_coordinates
from livesketch.transfer.shape_context import chi2_costs, match_contours, shape_context
from livesketch.transfer.similarity import fit_similarity


def blob(n: int = 61) -> np.ndarray:
    """An irregular star-ish closed contour (no symmetry), counter-clockwise."""
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    r = 50 + 15 * np.cos(3 * t) + 8 * np.sin(5 * t + 0.3) + 5 * np.cos(t)
    return orient(np.column_stack([100 + r * np.cos(t), 90 + r * np.sin(t)]))


def similarity(angle: float, scale: float, shift) -> tuple[np.ndarray, np.ndarray]:
    c, s = np.cos(angle), np.sin(angle)
    return scale * np.array([[c, -s], [s, c]]), np.asarray(shift, dtype=float)


def densify(poly: np.ndarray, k: int) -> np.ndarray:
    """Insert k-1 points on every edge: the same curve, other vertices."""
    nxt = np.roll(poly, -1, axis=0)
    u = np.arange(k)[None, :, None] / k
    return (poly[:, None, :] * (1 - u) + nxt[:, None, :] * u).reshape(-1, 2)


def test_shape_context_rows_are_normalised_histograms():
    h = shape_context(resample_closed(blob(), 50))
    assert h.shape == (50, 60)
    np.testing.assert_allclose(h.sum(axis=1), 1.0)
    assert chi2_costs(h, h).diagonal().max() == 0.0


@pytest.mark.parametrize("angle, scale, roll", [(0.0, 1.0, 0), (1.1, 1.7, 37), (-2.5, 0.4, 81)])
def test_rotated_scaled_resampled_copy_matches_each_sample_to_its_image(angle, scale, roll):
    n = 100
    contour = blob()
    samples = resample_closed(contour, n)
    lin, shift = similarity(angle, scale, (30.0, -5.0))
    # The copy starts at sample `roll` and carries extra vertices on every edge: the same
    # curve, other vertices, another start; its even resampling lands on the images.
    closed = np.vstack([contour, contour[:1]])
    seg = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    start = roll * cum[-1] / n
    k = int(np.searchsorted(cum, start, side="right"))
    rolled = np.vstack([samples[roll], contour[k % len(contour):], contour[:k]])
    copy = densify(rolled, 3) @ lin.T + shift
    copy_samples = resample_closed(copy, n)
    np.testing.assert_allclose(copy_samples, np.roll(samples @ lin.T + shift, -roll, axis=0),
                               atol=1e-9)

    match = match_contours(samples, copy_samples)
    expected = (np.arange(n) - roll) % n
    np.testing.assert_array_equal(match.index, expected)
    np.testing.assert_array_equal(match.assignment, expected)
    assert match.agreement == 1.0
    assert match.cost == pytest.approx(0.0, abs=1e-12)


def test_ordered_map_never_crosses_over():
    rng = np.random.default_rng(3)
    a = resample_closed(blob(), 80)
    b = resample_closed(blob() + rng.normal(0, 4.0, (61, 2)), 80)
    idx = match_contours(a, b).index
    steps = np.diff(np.concatenate([idx, idx[:1] + 80]))
    steps = steps % 80
    assert set(np.unique(steps)) <= {0, 1, 2}
    assert steps.sum() == 80  # exactly one turn round the other contour


def test_mean_value_coordinates_reproduce_points_inside():
    poly = resample_closed(blob(), 100)
    rng = np.random.default_rng(0)
    cloud = rng.uniform(poly.min(0), poly.max(0), (3000, 2))
    inside = points_in_poly(cloud, poly)
    pts = cloud[inside]
    assert len(pts) > 1000
    w = mean_value_coordinates(poly, pts)
    np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(w @ poly, pts, atol=1e-9)


def test_mean_value_coordinates_reproduce_affine_maps_outside_too():
    poly = resample_closed(blob(), 100)
    outside = np.array([[0.0, 0.0], [200.0, 90.0], [100.0, 170.0], [160.0, 20.0]])
    assert not points_in_poly(outside, poly).any()
    affine = np.array([[1.3, 0.4], [-0.2, 0.8]])
    w = mean_value_coordinates(poly, outside)
    np.testing.assert_allclose(w @ (poly @ affine.T), outside @ affine.T, atol=1e-7)


def test_mean_value_coordinates_on_boundary_and_vertices():
    poly = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]])
    w = mean_value_coordinates(poly, np.array([[5.0, 0.0], [10.0, 10.0], [0.0, 2.5]]))
    np.testing.assert_allclose(w[0], [0.5, 0.5, 0.0, 0.0])
    np.testing.assert_allclose(w[1], [0.0, 0.0, 1.0, 0.0])
    np.testing.assert_allclose(w[2], [0.75, 0.0, 0.0, 0.25])


def test_mean_value_coordinates_of_square_centre_are_equal():
    poly = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]])
    np.testing.assert_allclose(mean_value_coordinates(poly, [[5.0, 5.0]]), [[0.25] * 4])


def test_similarity_fit_recovers_transform():
    lin, shift = similarity(0.7, 2.5, (3.0, 4.0))
    src = resample_closed(blob(), 40)
    sim = fit_similarity(src, src @ lin.T + shift)
    assert sim.scale == pytest.approx(2.5)
    assert sim.angle == pytest.approx(0.7)
    np.testing.assert_allclose(sim.translation, shift, atol=1e-9)


@pytest.mark.parametrize("angle, scale", [(0.0, 0.3), (0.4, 2.0), (3.0, 1.0)])
def test_points_map_exactly_when_sketch_outline_is_a_similar_copy(angle, scale):
    contour = blob()
    lin, shift = similarity(angle, scale, (-40.0, 12.0))
    rng = np.random.default_rng(1)
    pts = np.array([[100.0, 90.0], [120.0, 80.0], [70.0, 100.0]]) + rng.normal(0, 2, (3, 2))
    result = transfer_points(contour, contour[::-1] @ lin.T + shift, pts)
    np.testing.assert_allclose(result.sketch_points, pts @ lin.T + shift, atol=1e-6)
    np.testing.assert_allclose(result.similarity.linear, lin, atol=1e-9)


def test_transfer_refuses_unusable_outlines():
    with pytest.raises(TransferError, match="sketch outline.*at least 3"):
        transfer_points(blob(), [[0, 0], [1, 1]], [[100, 90]])
    with pytest.raises(TransferError, match="video outline encloses no area"):
        transfer_points([[0, 0], [1, 1], [2, 2]], blob(), [[100, 90]])
    with pytest.raises(TransferError, match="no control points"):
        transfer_points(blob(), blob(), np.zeros((0, 2)))


def test_pixel_outline_from_another_start_maps_points_to_their_images():
    import cv2

    mask = np.zeros((160, 200), np.uint8)
    cv2.ellipse(mask, (100, 80), (70, 40), 15, 0, 360, 1, -1)
    cv2.circle(mask, (150, 50), 22, 1, -1)  # a lump, so the outline has a clear start
    contour = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)[0][0][:, 0, :]
    contour = contour.astype(np.float64)
    lin, shift = similarity(0.5, 0.2, (7.0, 3.0))
    pts = np.array([[100.0, 80.0], [60.0, 70.0], [150.0, 50.0], [130.0, 100.0]])
    for start in (0, 17, 211):
        sketch = densify(np.roll(contour, -start, axis=0), 3) @ lin.T + shift
        mapped = transfer_points(contour, sketch, pts).sketch_points
        # Within a thousandth of a video pixel (errors measured back at video scale).
        assert np.abs(mapped - (pts @ lin.T + shift)).max() / 0.2 < 1e-3
