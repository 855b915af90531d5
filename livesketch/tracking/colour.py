"""The colour around a point, appended to its descriptor (an addition to the paper).

The paper's appearance term compares 9x9 gradient descriptors of the gray frame. On real
footage that hardly tells a joint from its surroundings: of positions 15-45 px from a
BADJA-labelled joint, 42% (``dog``) and 26% (``horsejump-high``) look more like the
joint's keyframe than the joint itself does (50% would be chance). The colour of the
area around it tells them apart better (the mean and spread of CIE Lab over a 9x9
window: 28% / 17%), and together better still (29% / 13%): a white paw on brown grass,
a brown horse on sand. So every descriptor gets three more entries, the Lab mean over a
window around the position, times a weight: squared distances between descriptors then
add ``weight^2`` times the squared colour difference to the gradient one, and every
appearance term of Eq. 1, the keyframe tests and the candidate refinement see both.
With weight 0 (the default, see ``TrackerParams.colour_weight`` for why) nothing is
computed, the entries are zero and every distance is the paper's. (The spread as three
more entries was measured too: PCK-T 0.462 / 0.342 against 0.474 / 0.362 with the mean
alone, the synthetic rows alike.)

OpenCV's 8-bit Lab is used (L, a, b each scaled to 0-255). The means are computed on the
frame at half resolution (an area average, with a window of half the radius): over a
17x17 window they vary slowly, and a first version at full resolution (mean and spread,
six bytes per pixel) pushed goat's 90 frames out of the 512 MB frame cache, so that every
re-solve after a drag decoded the clip again (0.87 s median per re-solve against 0.10;
the 1080p memory bench peaked at 1421 MB against 1062). They are stored as uint8: their
rounding, times the weight, is far below any distance that matters.
"""

from __future__ import annotations

import cv2
import numpy as np

#: Entries appended to a descriptor: the Lab mean.
COLOUR_SIZE = 3


def colour_image(frame: np.ndarray, radius: int) -> np.ndarray:
    """Lab mean around each pixel of the half-resolution frame.

    Parameters
    ----------
    frame : ndarray, shape (H, W, 3) RGB or (H, W) gray, uint8
        A gray frame has no colour: its a and b are the neutral 128 everywhere.
    radius : int
        Half size of the window in full-resolution pixels; at half resolution the
        window is ``2 * max(1, round(radius / 2)) + 1`` pixels wide (reflected borders).

    Returns
    -------
    colour : ndarray, shape (ceil(H/2), ceil(W/2), 3), uint8
        ``L, a, b`` means; half-resolution pixel ``(i, j)``
        covers full-resolution pixels ``2i, 2i + 1`` by ``2j, 2j + 1``.
    """
    frame = np.asarray(frame)
    if frame.ndim == 2:
        frame = np.repeat(frame[:, :, None], 3, axis=2)
    frame = np.ascontiguousarray(frame, dtype=np.uint8)
    height, width = frame.shape[:2]
    small = cv2.resize(frame, ((width + 1) // 2, (height + 1) // 2),
                       interpolation=cv2.INTER_AREA)
    lab = cv2.cvtColor(small, cv2.COLOR_RGB2LAB)
    half = max(1, int(round(radius / 2.0)))
    size = (2 * half + 1, 2 * half + 1)
    # A uint8 box filter rounds to the nearest integer, as storing the mean needs.
    return cv2.boxFilter(lab, -1, size, borderType=cv2.BORDER_REFLECT_101)


def colour_grid(images, shape: tuple[int, int], centers: np.ndarray, grid_radius: int,
                weight: float) -> np.ndarray:
    """Weighted colour entries on the grid ``centre + (dx, dy)`` (nearest pixel of the
    half-resolution colour image).

    Parameters
    ----------
    images : ndarray, shape (ceil(H/2), ceil(W/2), 3), uint8, or list of N of them
        From :func:`colour_image`; a list gives each centre its own frame.
    shape : (int, int)
        ``(H, W)`` of the full-resolution frame.
    centers : ndarray, shape (N, 2)
        Full-resolution ``(x, y)``; grid positions outside the frame take the nearest
        pixel inside.
    grid_radius : int
    weight : float

    Returns
    -------
    colour : ndarray, shape (N, 2g+1, 2g+1, 3), float32
        ``colour[n, j, i]`` belongs to ``centers[n] + (i - g, j - g)``, as
        :func:`~livesketch.tracking.descriptors.descriptor_grid`.
    """
    centers = np.asarray(centers, dtype=np.float64).reshape(-1, 2)
    height, width = shape
    small_h, small_w = (height + 1) // 2, (width + 1) // 2
    offsets = np.arange(-grid_radius, grid_radius + 1)
    # Full-resolution pixel x sits in half-resolution pixel floor(x / 2) (pixel centres
    # at integers, as everywhere in the tracker).
    xs = np.clip(np.rint(np.nan_to_num(centers[:, 0]))[:, None] + offsets, 0, width - 1)
    ys = np.clip(np.rint(np.nan_to_num(centers[:, 1]))[:, None] + offsets, 0, height - 1)
    xs = np.minimum(xs.astype(np.int64) // 2, small_w - 1)
    ys = np.minimum(ys.astype(np.int64) // 2, small_h - 1)
    if isinstance(images, np.ndarray):
        picked = images[ys[:, :, None], xs[:, None, :]]
    elif len(images):
        picked = np.stack([img[y[:, None], x[None, :]]
                           for img, y, x in zip(images, ys, xs, strict=True)])
    else:
        side = 2 * grid_radius + 1
        picked = np.zeros((0, side, side, COLOUR_SIZE), np.uint8)
    return picked.astype(np.float32) * np.float32(weight)
