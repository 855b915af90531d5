"""A point's appearance at a position: the paper's gradient descriptor and the colour
around it (:mod:`livesketch.tracking.colour`), one vector per position.

Every appearance term of the tracker compares these vectors by squared distance
(:func:`~livesketch.tracking.descriptors.squared_distances`): the gradient part is the
paper's, the colour part adds ``colour_weight^2`` times the squared Lab difference.
"""

from __future__ import annotations

import numpy as np

from livesketch.tracking.colour import COLOUR_SIZE, colour_grid
from livesketch.tracking.descriptors import DESCRIPTOR_SIZE, descriptor_grid, descriptors_at
from livesketch.tracking.frame_cache import FrameFeatures

#: Length of an appearance vector: 128 gradient entries, then 3 colour entries.
APPEARANCE_SIZE = DESCRIPTOR_SIZE + COLOUR_SIZE


def _parts(feats):
    if isinstance(feats, FrameFeatures):
        return feats.shape, feats.blurred, feats.colour, feats.colour_weight
    feats = list(feats)
    if not feats:
        raise ValueError("no frames given")
    return (feats[0].shape, [f.blurred for f in feats], [f.colour for f in feats],
            feats[0].colour_weight)


def appearance_at(feats: FrameFeatures | list[FrameFeatures],
                  positions: np.ndarray) -> np.ndarray:
    """Appearance vectors at (sub-pixel) positions.

    Parameters
    ----------
    feats : FrameFeatures, or list of N of them
        The frame of the positions, or each position's own frame (frames of one size).
    positions : ndarray, shape (N, 2)
        ``(x, y)``; clamped into the frame.

    Returns
    -------
    appearance : ndarray, shape (N, APPEARANCE_SIZE), float32
        :func:`~livesketch.tracking.descriptors.descriptors_at` (sub-pixel), then the
        weighted colour of the nearest pixel.
    """
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
    if len(positions) == 0:
        return np.zeros((0, APPEARANCE_SIZE), np.float32)
    shape, blurred, colour, weight = _parts(feats)
    desc = descriptors_at(blurred, shape, positions)
    out = np.zeros((len(positions), APPEARANCE_SIZE), np.float32)
    out[:, :DESCRIPTOR_SIZE] = desc
    if weight:  # else the colour entries stay zero: nothing to sample
        out[:, DESCRIPTOR_SIZE:] = colour_grid(colour, shape, positions, 0, weight)[:, 0, 0]
    return out


def appearance_grid(feats: FrameFeatures | list[FrameFeatures], centers: np.ndarray,
                    grid_radius: int) -> np.ndarray:
    """Appearance vectors on the integer grid ``centre + (dx, dy)``,
    ``|dx|, |dy| <= grid_radius``: (N, 2g+1, 2g+1, APPEARANCE_SIZE) float32, laid out
    as :func:`~livesketch.tracking.descriptors.descriptor_grid`."""
    shape, blurred, colour, weight = _parts(feats)
    desc = descriptor_grid(blurred, shape, centers, grid_radius)
    out = np.zeros((*desc.shape[:-1], APPEARANCE_SIZE), np.float32)
    out[..., :DESCRIPTOR_SIZE] = desc
    if weight:
        out[..., DESCRIPTOR_SIZE:] = colour_grid(colour, shape, centers, grid_radius, weight)
    return out
