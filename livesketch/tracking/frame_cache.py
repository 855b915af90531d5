"""Per-frame data the tracker reuses, kept in a least-recently-used cache bounded in bytes.

For each frame we keep what every point needs, so the work is shared between points:
the gray frame for Lucas-Kanade, the blurred frame SIFT descriptors are computed
on, and the half-resolution frame the appearance search correlates templates with. A
frame evicted from the cache is decoded again when it is needed.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass, field

import cv2
import numpy as np

from livesketch.core.errors import LiveSketchError, VideoError
from livesketch.tracking.colour import colour_image
from livesketch.tracking.descriptors import blurred_frame


@dataclass
class FrameFeatures:
    """Everything the tracker derives from one frame.

    Attributes
    ----------
    shape : (int, int)
        ``(H, W)``.
    gray : ndarray, shape (H, W), uint8
        The gray frame (Lucas-Kanade builds its pyramid; OpenCV's Python binding does not
        take prebuilt pyramids).
    blurred : ndarray, shape (H + 2*PAD, W + 2*PAD), float32
        See :func:`livesketch.tracking.descriptors.blurred_frame`.
    half : ndarray, shape (ceil(H/2), ceil(W/2)), float32
        The gray frame at half resolution (area average) for template correlation.
    quarter : ndarray, shape (ceil(h/2), ceil(w/2)), float32
        The half-resolution frame halved again, for the whole-frame coarse search.
    colour : ndarray, shape (ceil(H/2), ceil(W/2), 3), uint8, or None
        See :func:`livesketch.tracking.colour.colour_image`; None where
        ``colour_weight`` is 0 (the colour entries of an appearance vector are then 0).
    colour_weight : float
        The weight of the colour entries of an appearance vector.
    """

    shape: tuple[int, int]
    gray: np.ndarray
    blurred: np.ndarray
    half: np.ndarray
    quarter: np.ndarray
    colour: np.ndarray | None = None
    colour_weight: float = 0.0
    _padded: dict = field(default_factory=dict, repr=False)

    def padded(self, level: str, radius: int) -> np.ndarray:
        """``half`` or ``quarter`` padded by ``radius`` (reflected), computed once."""
        key = (level, radius)
        out = self._padded.get(key)
        if out is None:
            img = self.half if level == "half" else self.quarter
            out = cv2.copyMakeBorder(img, radius, radius, radius, radius,
                                     cv2.BORDER_REFLECT_101)
            self._padded[key] = out
        return out

    def window_scale(self, level: str, radius: int) -> np.ndarray:
        """``1 / sqrt(sum(I^2) - sum(I)^2 / n)`` over every ``(2 radius + 1)^2`` window of
        ``half`` or ``quarter``, centred on each pixel (reflected borders, as
        :meth:`padded`), 0 on flat windows: the frame's side of a normalised correlation,
        the same for every template; (h, w) float32, computed once."""
        key = ("scale", level, radius)
        out = self._padded.get(key)
        if out is None:
            img = (self.half if level == "half" else self.quarter).astype(np.float64)
            size = (2 * radius + 1, 2 * radius + 1)
            total = cv2.boxFilter(img, cv2.CV_64F, size, normalize=False,
                                  borderType=cv2.BORDER_REFLECT_101)
            squares = cv2.sqrBoxFilter(img, cv2.CV_64F, size, normalize=False,
                                       borderType=cv2.BORDER_REFLECT_101)
            energy = squares - total * total / float(size[0] * size[1])
            # Below this the window is flat up to rounding: OpenCV scores it 0.
            flat = energy <= 1e-6 * size[0] * size[1]
            out = np.where(flat, 0.0, 1.0 / np.sqrt(np.where(flat, 1.0, energy)))
            out = out.astype(np.float32)
            self._padded[key] = out
        return out

    @property
    def nbytes(self) -> int:
        # Counted when the frame enters the cache, before the search adds its pads: the
        # base arrays plus what a whole-frame search adds (a padded half, the quarter's
        # window scale; a padded quarter on keyframes), each about its level's size.
        colour = 0 if self.colour is None else self.colour.nbytes
        return (self.gray.nbytes + self.blurred.nbytes + colour
                + 2 * self.half.nbytes + 3 * self.quarter.nbytes)


def to_gray(frame: np.ndarray) -> np.ndarray:
    """RGB (H, W, 3) or gray (H, W) uint8 -> gray (H, W) uint8."""
    frame = np.asarray(frame)
    if frame.ndim == 2:
        return np.ascontiguousarray(frame, dtype=np.uint8)
    if frame.ndim == 3 and frame.shape[2] == 3:
        return cv2.cvtColor(np.ascontiguousarray(frame, dtype=np.uint8), cv2.COLOR_RGB2GRAY)
    raise VideoError(f"a video frame has shape {frame.shape}; expected (H, W, 3) RGB")


def compute_features(frame: np.ndarray, colour_radius: int = 8,
                     colour_weight: float = 0.0) -> FrameFeatures:
    """Derive :class:`FrameFeatures` from one RGB (H, W, 3) uint8 frame (the colour
    window's ``colour_radius`` and weight: see :mod:`livesketch.tracking.colour`)."""
    gray = to_gray(frame)
    height, width = gray.shape
    half = cv2.resize(gray, ((width + 1) // 2, (height + 1) // 2),
                      interpolation=cv2.INTER_AREA).astype(np.float32)
    quarter = cv2.resize(half, ((half.shape[1] + 1) // 2, (half.shape[0] + 1) // 2),
                         interpolation=cv2.INTER_AREA)
    colour = colour_image(frame, colour_radius) if colour_weight else None
    return FrameFeatures(shape=(height, width), gray=gray, blurred=blurred_frame(gray),
                         half=half, quarter=quarter, colour=colour,
                         colour_weight=float(colour_weight))


class FrameCache:
    """Thread-safe LRU of :class:`FrameFeatures` by frame index, bounded by ``max_bytes``.

    Parameters
    ----------
    video : VideoSource-like
        Anything with ``len()`` and ``frame(k) -> (H, W, 3) uint8``.
    max_bytes : int
        The budget; the most recent frame is always kept even if it alone is larger.
    colour_radius, colour_weight
        Passed to :func:`compute_features`.
    """

    def __init__(self, video, max_bytes: int, colour_radius: int = 8,
                 colour_weight: float = 0.0) -> None:
        self.video = video
        self.max_bytes = int(max_bytes)
        self.colour_radius = int(colour_radius)
        self.colour_weight = float(colour_weight)
        self._items: OrderedDict[int, FrameFeatures] = OrderedDict()
        self._bytes = 0
        self._lock = threading.Lock()

    def get(self, k: int) -> FrameFeatures:
        """Features of frame ``k``, decoding and computing them on a miss.

        Raises
        ------
        VideoError
            When the frame cannot be read.
        """
        with self._lock:
            item = self._items.get(k)
            if item is not None:
                self._items.move_to_end(k)
                return item
        try:
            frame = self.video.frame(k)
        except LiveSketchError:
            raise
        except Exception as exc:  # a decoder failing mid-way must read as a video problem
            raise VideoError(f"frame {k} of the video cannot be read ({exc})") from exc
        if frame is None:
            raise VideoError(f"frame {k} of the video cannot be read")
        item = compute_features(frame, self.colour_radius, self.colour_weight)
        with self._lock:
            if k not in self._items:
                self._items[k] = item
                self._bytes += item.nbytes
            while self._bytes > self.max_bytes and len(self._items) > 1:
                _, old = self._items.popitem(last=False)
                self._bytes -= old.nbytes
        return item
