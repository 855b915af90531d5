"""SIFT descriptors of the 9x9 patch at given positions (the ``p_t`` of the paper's Eq. 1).

The descriptor is OpenCV's SIFT descriptor computed with an upright keypoint (angle 0) of
size 1.5 on the first octave: its 4x4 spatial bins are ``3 * 1.5 / 2 = 2.25`` px wide, so
the histogram grid covers the 9x9 patch centred at the position (pixels up to 8 px away
contribute with the descriptor's Gaussian and trilinear weights, exactly as in OpenCV).

Instead of calling OpenCV per keypoint we evaluate the same sums in a vectorised way: for
an upright keypoint every pixel's contribution is ``magnitude * orientation weight`` times
a spatial weight that is separable in the row and column offsets. So the raw descriptor is
a pair of small 1-D correlations of an 8-channel "orientation image" with four 17-tap
kernels each, which lets us compute one descriptor, or a whole grid of them around a
candidate for sub-pixel refinement, from a small crop of the blurred frame in a few numpy
operations. ``tests/test_tracking_descriptors.py`` checks the result against
``cv2.SIFT.compute``.

At whole pixels the result is OpenCV's; between pixels see :func:`descriptors_at`.
Gradients come from the frame blurred with sigma ``sqrt(1.6^2 - 0.5^2)``
and pixels on the frame's outermost rows and columns contribute nothing. We return the
descriptor unit-normalised after OpenCV's clipping at 0.2 (OpenCV then scales by 512 and
rounds to bytes), so squared distances between descriptors lie in [0, 2].
"""

from __future__ import annotations

import cv2
import numpy as np

#: Spatial bins per side, orientation bins, and the bin width in pixels (9x9 patch).
GRID = 4
ORIENTATIONS = 8
BIN_WIDTH = 2.25
#: Pixels from the centre that can contribute (OpenCV: round(2.25 * sqrt(2) * 5 / 2)).
RADIUS = 8
DESCRIPTOR_SIZE = GRID * GRID * ORIENTATIONS
#: Blur OpenCV applies to a frame before the first octave (sigma 1.6 over an assumed 0.5).
BASE_SIGMA = float(np.sqrt(1.6**2 - 0.5**2))
#: Zero margin kept around a blurred frame so crops near the border need no special case.
PAD = RADIUS + 16


def cell_kernels() -> np.ndarray:
    """Spatial weights of the four bins along one axis.

    Returns
    -------
    kernels : ndarray, shape (4, 17), float32
        ``kernels[b, i]`` is the weight of a pixel at offset ``i - 8`` from the centre in
        bin ``b``: the descriptor's Gaussian (sigma = half the grid) times the linear
        interpolation between neighbouring bins.
    """
    offsets = np.arange(-RADIUS, RADIUS + 1) / BIN_WIDTH
    gauss = np.exp(-(offsets**2) / (GRID * GRID * 0.5))
    bins = offsets[None, :] + GRID / 2 - 0.5 - np.arange(GRID)[:, None]
    return (gauss[None, :] * np.maximum(0.0, 1.0 - np.abs(bins))).astype(np.float32)


_KERNELS = cell_kernels()
_BANDS: dict[int, np.ndarray] = {}


def _banded_kernels(side: int) -> np.ndarray:
    """The 1-D pass as a matrix: ``(side + 16, side * 4)``, column ``i*4 + b`` holds bin
    ``b``'s kernel for the output at grid offset ``i``."""
    band = _BANDS.get(side)
    if band is None:
        span = 2 * RADIUS + 1
        band = np.zeros((side + span - 1, side, GRID), np.float32)
        for i in range(side):
            band[i:i + span, i, :] = _KERNELS.T
        band = band.reshape(side + span - 1, side * GRID)
        _BANDS[side] = band
    return band


def blurred_frame(gray: np.ndarray) -> np.ndarray:
    """The blurred frame descriptors are computed on, zero-padded by :data:`PAD`.

    Parameters
    ----------
    gray : ndarray, shape (H, W), uint8
        The frame in gray levels.

    Returns
    -------
    blurred : ndarray, shape (H + 2*PAD, W + 2*PAD), float32
    """
    base = cv2.GaussianBlur(gray.astype(np.float32), (0, 0), BASE_SIGMA, BASE_SIGMA)
    return cv2.copyMakeBorder(base, PAD, PAD, PAD, PAD, cv2.BORDER_CONSTANT, value=0.0)


def _orientation_crops(blurred, shape: tuple[int, int], centers: np.ndarray,
                       half: int) -> np.ndarray:
    """Gradient magnitudes split over 8 orientation bins, in a window around each centre.

    ``blurred`` is one padded blurred frame, or a sequence of them with one per centre.
    Returns ``(N, 2*half+1, 2*half+1, 8)`` float32; pixels outside the frame's interior
    (OpenCV skips the outermost rows and columns) are zero.
    """
    height, width = shape
    n = len(centers)
    size = 2 * half + 1
    ramp = np.arange(-half - 1, half + 2)
    base = np.floor(centers).astype(np.int64)
    frac = (centers - base).astype(np.float32)
    rows = base[:, 1, None] + ramp[None, :]  # (N, size + 2)
    cols = base[:, 0, None] + ramp[None, :]
    side = size + 3  # one more row and column for the bilinear case
    if isinstance(blurred, np.ndarray):
        ext = np.arange(side)
        crops = blurred[(base[:, 1, None] - half - 1 + PAD + ext)[:, :, None],
                        (base[:, 0, None] - half - 1 + PAD + ext)[:, None, :]]
    else:
        crops = np.stack([b[y - half - 1 + PAD:y - half - 1 + PAD + side,
                            x - half - 1 + PAD:x - half - 1 + PAD + side]
                          for b, (x, y) in zip(blurred, base, strict=True)])
    win = crops[:, :-1, :-1]  # (N, S+2, S+2)
    if np.any(frac):
        # Between pixels, sample the blurred frame bilinearly (exact at whole pixels).
        fx = frac[:, 0, None, None]
        fy = frac[:, 1, None, None]
        win = ((1 - fy) * ((1 - fx) * win + fx * crops[:, :-1, 1:])
               + fy * ((1 - fx) * crops[:, 1:, :-1] + fx * crops[:, 1:, 1:]))
    dx = win[:, 1:-1, 2:] - win[:, 1:-1, :-2]
    dy = win[:, :-2, 1:-1] - win[:, 2:, 1:-1]  # OpenCV's y gradient points up
    inside_r = (rows[:, 1:-1] > 0) & (rows[:, 1:-1] < height - 1)
    inside_c = (cols[:, 1:-1] > 0) & (cols[:, 1:-1] < width - 1)
    mask = inside_r[:, :, None] & inside_c[:, None, :]
    # cartToPolar uses the same fast arctangent as OpenCV's SIFT.
    mag, ang = cv2.cartToPolar(dx.reshape(n * size, size), dy.reshape(n * size, size),
                               angleInDegrees=True)
    mag = mag.reshape(n, size, size) * mask
    obin = ang.reshape(n, size, size) * (ORIENTATIONS / 360.0)
    o0 = np.floor(obin)
    frac = obin - o0
    o0 = o0.astype(np.int64) % ORIENTATIONS
    o1 = (o0 + 1) % ORIENTATIONS
    # Scatter the two interpolation weights into the 8 channels (o0 != o1 always).
    out = np.zeros(n * size * size * ORIENTATIONS, np.float32)
    base = np.arange(n * size * size) * ORIENTATIONS
    out[base + o0.ravel()] = (mag * (1.0 - frac)).ravel()
    out[base + o1.ravel()] = (mag * frac).ravel()
    return out.reshape(n, size, size, ORIENTATIONS)


def _normalise(raw: np.ndarray) -> np.ndarray:
    """OpenCV's normalisation: unit length, clip at 0.2, unit length again. (..., 128)."""
    norm = np.sqrt(np.sum(raw * raw, axis=-1, keepdims=True))
    clipped = np.minimum(raw, 0.2 * norm)
    norm2 = np.sqrt(np.sum(clipped * clipped, axis=-1, keepdims=True))
    return clipped / np.maximum(norm2, np.finfo(np.float32).eps)


def descriptor_grid(blurred, shape: tuple[int, int], centers: np.ndarray,
                    grid_radius: int = 0) -> np.ndarray:
    """Descriptors on the integer grid ``centre + (dx, dy)``, ``|dx|, |dy| <= grid_radius``.

    Parameters
    ----------
    blurred : ndarray, shape (H + 2*PAD, W + 2*PAD), float32, or list of them
        From :func:`blurred_frame`; a list gives each centre its own frame.
    shape : (int, int)
        ``(H, W)`` of the frame.
    centers : ndarray, shape (N, 2)
        ``(x, y)`` centres inside the frame (whole pixels for OpenCV's exact result).
    grid_radius : int
        0 for one descriptor per centre.

    Returns
    -------
    desc : ndarray, shape (N, 2g+1, 2g+1, 128), float32
        ``desc[n, j, i]`` belongs to ``(x, y) = centers[n] + (i - g, j - g)``; unit length
        (all zero where the patch has no gradient at all).
    """
    centers = np.asarray(centers).reshape(-1, 2)
    g = int(grid_radius)
    if g > PAD - RADIUS - 2:
        raise ValueError("grid_radius too large for the frame padding")
    n = len(centers)
    side = 2 * g + 1
    ori = _orientation_crops(blurred, shape, centers, RADIUS + g)  # (N, S, S, 8)
    band = _banded_kernels(side)  # (S, side * 4)
    size = side + 2 * RADIUS
    # Column pass as one matrix product: (N, S_rows, 8, S_cols) @ (S_cols, side*4).
    cols = ori.transpose(0, 1, 3, 2).reshape(-1, size) @ band
    cols = cols.reshape(n, size, ORIENTATIONS, side, GRID)  # (N, S_rows, 8, i, c)
    # Row pass: bring the rows last, then the same banded matrix.
    rows = cols.transpose(0, 2, 3, 4, 1).reshape(-1, size) @ band
    rows = rows.reshape(n, ORIENTATIONS, side, GRID, side, GRID)  # (N, o, i, c, j, r)
    raw = rows.transpose(0, 4, 2, 5, 3, 1)  # (N, j, i, r, c, o): OpenCV's bin order
    raw = raw.reshape(n, side, side, DESCRIPTOR_SIZE)
    return _normalise(raw).astype(np.float32)


def descriptors_at(blurred, shape: tuple[int, int], positions: np.ndarray) -> np.ndarray:
    """Descriptors at (sub-pixel) positions.

    At whole-pixel positions this is exactly OpenCV's descriptor. OpenCV would round a
    sub-pixel position to its pixel; we instead sample the blurred frame bilinearly around
    it, so the appearance terms of Eq. 1 vary smoothly with sub-pixel motion and a
    sub-pixel-accurate candidate is not penalised against one snapped to a pixel.

    Parameters
    ----------
    blurred : ndarray, shape (H + 2*PAD, W + 2*PAD), float32, or list of them
        From :func:`blurred_frame`; a list of N frames puts each position on its own frame.
    shape : (int, int)
        ``(H, W)``.
    positions : ndarray, shape (N, 2)
        ``(x, y)``; clamped into the frame.

    Returns
    -------
    desc : ndarray, shape (N, 128), float32
    """
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
    if len(positions) == 0:
        return np.zeros((0, DESCRIPTOR_SIZE), np.float32)
    height, width = shape
    clamped = np.column_stack([np.clip(np.nan_to_num(positions[:, 0]), 0, width - 1),
                               np.clip(np.nan_to_num(positions[:, 1]), 0, height - 1)])
    return descriptor_grid(blurred, shape, clamped, 0)[:, 0, 0]


def pixel_of(positions: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Nearest pixel ``(x, y)`` of each position (half-way rounds to even, like cvRound),
    clamped into the frame. (N, 2) -> (N, 2) int64."""
    height, width = shape
    pix = np.rint(np.nan_to_num(positions)).astype(np.int64)
    pix[:, 0] = np.clip(pix[:, 0], 0, width - 1)
    pix[:, 1] = np.clip(pix[:, 1], 0, height - 1)
    return pix


def squared_distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Squared Euclidean distances between descriptor sets, (..., N, 128) x (M, 128) ->
    (..., N, M), clipped at 0 against rounding."""
    aa = np.sum(a * a, axis=-1)[..., :, None]
    bb = np.sum(b * b, axis=-1)[None, :]
    return np.maximum(aa + bb - 2.0 * (a @ b.T), 0.0)
