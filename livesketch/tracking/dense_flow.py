"""Dense optical flow between neighbouring frames, and point chains that follow it.

A candidate source beside the Lucas-Kanade chains. Pyramidal Lucas-Kanade on a 21 px
window stops where a point moves far in one frame (a jumping horse, a fast pan) or where
its window is plain (white fur): its chain ends and no later frame has a candidate from
it. OpenCV's DIS flow (Kroeger et al., ECCV 2016) is dense, coarse to fine over the whole
frame and regularised, so a chain sampled from it always continues; where it is wrong,
Eq. 1's appearance terms and the other candidates judge it. Its fields are computed once
per frame pair and shared by every point, so a chain costs a bilinear look-up per frame.

The fields are kept in a least-recently-used cache bounded in bytes (a 1000-frame 1080p
clip would need gigabytes), in float16 (a flow error of 1/1000 px at 100 px of motion is
far below DIS's own), computed on a frame whose long side is at most ``MAX_SIDE`` px.
"""

from __future__ import annotations

import threading
from collections import OrderedDict

import cv2
import numpy as np

#: Long side (px) of the frames the flow is computed on; larger frames are scaled down.
MAX_SIDE = 960
#: Fixed-point steps that invert a forward field for a backward chain.
INVERSE_STEPS = 4


def _dis() -> cv2.DISOpticalFlow:
    # ULTRAFAST: on the labelled DAVIS clips its chains did as well as MEDIUM's at a
    # fifth of the time (dog 0.51 / 0.47 PCK-T, horsejump-high 0.34 / 0.39).
    return cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_ULTRAFAST)


class FlowFields:
    """Thread-safe LRU of DIS flow fields from frame t to t + 1 (backward chains invert
    them, so only forward fields are ever computed).

    Parameters
    ----------
    gray : callable
        ``gray(k) -> (H, W) uint8`` (the tracker's frame cache).
    n_frames, width, height : int
    max_bytes : int
        The budget of the cache.
    """

    def __init__(self, gray, n_frames: int, width: int, height: int,
                 max_bytes: int = 128 * 1024 * 1024) -> None:
        self._gray = gray
        self.n_frames = int(n_frames)
        self.scale = min(1.0, MAX_SIDE / float(max(width, height)))
        self.size = (max(1, round(width * self.scale)), max(1, round(height * self.scale)))
        self.max_bytes = int(max_bytes)
        self._items: OrderedDict[tuple[int, int], np.ndarray] = OrderedDict()
        self._bytes = 0
        self._lock = threading.Lock()
        self._local = threading.local()

    def _small(self, k: int) -> np.ndarray:
        g = self._gray(k)
        if self.scale == 1.0:
            return g
        return cv2.resize(g, self.size, interpolation=cv2.INTER_AREA)

    def field(self, src: int, dst: int) -> np.ndarray:
        """Flow from frame ``src`` to ``dst = src +- 1``: (h, w, 2) float16, in the
        scaled frame's pixels."""
        key = (int(src), int(dst))
        with self._lock:
            item = self._items.get(key)
            if item is not None:
                self._items.move_to_end(key)
                return item
        dis = getattr(self._local, "dis", None)
        if dis is None:  # a DIS object is not to be shared between threads
            dis = self._local.dis = _dis()
        flow = dis.calc(self._small(src), self._small(dst), None).astype(np.float16)
        with self._lock:
            if key not in self._items:
                self._items[key] = flow
                self._bytes += flow.nbytes
            while self._bytes > self.max_bytes and len(self._items) > 1:
                _, old = self._items.popitem(last=False)
                self._bytes -= old.nbytes
        return flow

    def chain(self, start: int, stop: int, xy, check=None) -> tuple[np.ndarray, np.ndarray]:
        """Follow the flow from ``xy`` on frame ``start`` to frame ``stop`` (either way);
        ``check()``, if given, is called before each frame (it raises to cancel).

        Returns
        -------
        frames : ndarray, shape (L,), int
            ``start +- 1`` to ``stop``, in the order walked (empty if ``stop == start``).
        positions : ndarray, shape (L, 2)
            Full-resolution positions, clipped to the frame.
        """
        step = 1 if stop >= start else -1
        frames = np.arange(start + step, stop + step, step, dtype=np.int64)
        out = np.zeros((len(frames), 2))
        w, h = self.size
        p = np.asarray(xy, dtype=np.float64) * self.scale
        t = start
        for n, nxt in enumerate(frames):
            if check is not None:
                check()
            if step > 0:
                p = p + sample(self.field(t, int(nxt)), p)
            else:
                # Backward through the forward field: the position on frame t - 1 whose
                # flow lands on p, by fixed-point steps (they converge where the field
                # changes by less than a pixel per pixel, i.e. away from motion edges).
                # An edit then needs no field that the first pass did not compute.
                field = self.field(int(nxt), t)
                q = p - sample(field, p)
                for _ in range(INVERSE_STEPS):
                    q = p - sample(field, q)
                p = q
            p = np.clip(p, 0.0, [w - 1.0, h - 1.0])
            out[n] = p
            t = int(nxt)
        return frames, out / self.scale


def sample(field: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Bilinear value of a (h, w, 2) field at one position (2,) -> (2,)."""
    h, w = field.shape[:2]
    x = min(max(float(xy[0]), 0.0), w - 1.0)
    y = min(max(float(xy[1]), 0.0), h - 1.0)
    x0, y0 = int(x), int(y)
    x1, y1 = min(x0 + 1, w - 1), min(y0 + 1, h - 1)
    fx, fy = x - x0, y - y0
    top = field[y0, x0].astype(np.float64) * (1 - fx) + field[y0, x1] * fx
    bottom = field[y1, x0].astype(np.float64) * (1 - fx) + field[y1, x1] * fx
    return top * (1 - fy) + bottom * fy
