"""Video frame sources: container videos (OpenCV), animated GIFs (Pillow), image folders.

Every source has one interface, used by the tracker and the app::

    with open_video("clip.mp4") as src:
        len(src), src.n_frames, src.fps, src.width, src.height, src.path
        img = src.frame(17)          # (H, W, 3) uint8 RGB, random access
        for img in src: ...          # every frame in order

The frame count is the number of frames that actually decode, counted once at open time
by a decode-only pass; container metadata is wrong for some files (it lists 1-2 frames
too many for ``teddy.mp4`` and ``pillow.mp4`` of the shared test material).

Random access is exact: a jump seeks to a checkpoint frame whose fingerprint was
recorded during the counting pass, checks the decoded frame against it and decodes
forward from there; if the check fails (a file whose seeking is unreliable) the source
falls back to decoding from the start. Decoded frames sit in a least-recently-used cache
bounded by bytes, so a long 1080p video never sits whole in memory.

Frames returned are read-only arrays (they may be shared with the cache); copy one before
writing into it.
"""

from __future__ import annotations

import hashlib
import math
import operator
import os
import re
import threading
from collections import OrderedDict
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

from livesketch.core.errors import VideoError

# FFmpeg prints its own complaints ("moov atom not found") straight to stderr; the user gets
# our VideoError instead. Takes effect only if OpenCV's FFmpeg backend has not started yet.
os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")

import cv2  # noqa: E402 - must follow the log-level setting above

#: Endings opened through OpenCV's FFmpeg backend.
CONTAINER_SUFFIXES = (".mp4", ".m4v", ".avi", ".mov", ".webm", ".mkv")
#: Endings of animated images, decoded with Pillow (exact frames and per-frame durations).
GIF_SUFFIXES = (".gif",)
#: Endings of still images accepted in a folder of numbered frames.
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")

DEFAULT_CACHE_BYTES = 512 * 2**20
#: Frames per second assumed for an image folder, or when a container gives no usable rate.
DEFAULT_FPS = 24.0

#: Every CHECKPOINT_STRIDE-th frame's fingerprint is kept to verify seeks.
CHECKPOINT_STRIDE = 16
#: A target at most this many frames ahead of the decoder is reached by decoding forward.
FORWARD_LIMIT = 2 * CHECKPOINT_STRIDE

ProgressCallback = Callable[[int, int], None]


def _not_a_video(path: Path | str, why: str) -> VideoError:
    return VideoError(f"{path} could not be read as a video: {why}")


def _fingerprint(frame: np.ndarray) -> bytes:
    return hashlib.blake2b(np.ascontiguousarray(frame).data, digest_size=16).digest()


def _read_only(frame: np.ndarray) -> np.ndarray:
    frame.flags.writeable = False
    return frame


class _FrameCache:
    """Least-recently-used frames, bounded by their total size in bytes (thread-safe)."""

    def __init__(self, max_bytes: int) -> None:
        self.max_bytes = max(0, int(max_bytes))
        self.nbytes = 0
        self._frames: OrderedDict[int, np.ndarray] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, k: int) -> np.ndarray | None:
        with self._lock:
            frame = self._frames.get(k)
            if frame is not None:
                self._frames.move_to_end(k)
            return frame

    def put(self, k: int, frame: np.ndarray) -> None:
        if frame.nbytes > self.max_bytes:
            return
        with self._lock:
            old = self._frames.pop(k, None)
            if old is not None:
                self.nbytes -= old.nbytes
            while self._frames and self.nbytes + frame.nbytes > self.max_bytes:
                _, evicted = self._frames.popitem(last=False)
                self.nbytes -= evicted.nbytes
            self._frames[k] = frame
            self.nbytes += frame.nbytes

    def __contains__(self, k: int) -> bool:
        with self._lock:
            return k in self._frames

    def __len__(self) -> int:
        with self._lock:
            return len(self._frames)

    def clear(self) -> None:
        with self._lock:
            self._frames.clear()
            self.nbytes = 0


class VideoSource:
    """A finite sequence of RGB frames with random access and a bounded cache.

    Attributes
    ----------
    n_frames : int
        Number of frames that decode (also ``len(src)``).
    fps : float
        Frames per second.
    width, height : int
        Frame size in pixels; every frame has shape ``(height, width, 3)``.
    path : pathlib.Path or None
        The file or folder read (None for an in-memory :class:`ArrayVideo`).
    cache : _FrameCache
        The decoded-frame cache (``cache.nbytes`` never exceeds ``cache.max_bytes``).
    """

    n_frames: int
    fps: float
    width: int
    height: int
    path: Path | None

    def __init__(self, cache_bytes: int) -> None:
        self.cache = _FrameCache(cache_bytes)
        # Guards the decoder: the tracker reads frames in a worker thread while the UI
        # reads in the main one.
        self._lock = threading.RLock()
        self._closed = False

    # -- what subclasses provide -------------------------------------------------------
    def _decode(self, k: int) -> np.ndarray:
        """Decode frame ``k`` as (H, W, 3) uint8 RGB; called with ``self._lock`` held."""
        raise VideoError(f"{type(self).__name__} cannot decode frames")

    def _iter_decode(self) -> Iterator[np.ndarray]:
        """Decode every frame in order, independently of the random-access decoder."""
        for k in range(self.n_frames):
            with self._lock:
                yield self._decode(k)

    def _release(self) -> None:
        """Free the decoder."""

    # -- public interface ---------------------------------------------------------------
    def __len__(self) -> int:
        return self.n_frames

    def frame(self, k: int) -> np.ndarray:
        """Return frame ``k`` (0-based).

        Returns
        -------
        ndarray of uint8, shape (height, width, 3)
            The frame in RGB, read-only.
        """
        k = operator.index(k)
        if not 0 <= k < self.n_frames:
            raise IndexError(f"frame {k} is outside the video (it has {self.n_frames} frames)")
        cached = self.cache.get(k)
        if cached is not None:
            return cached
        with self._lock:
            if self._closed:
                raise VideoError(f"{self.path} was closed; open it again to read frames")
            cached = self.cache.get(k)  # another thread may have decoded it meanwhile
            if cached is not None:
                return cached
            frame = _read_only(self._decode(k))
        self.cache.put(k, frame)
        return frame

    def __iter__(self) -> Iterator[np.ndarray]:
        if self._closed:
            raise VideoError(f"{self.path} was closed; open it again to read frames")
        count = 0
        for count, frame in enumerate(self._iter_decode(), start=1):
            k = count - 1
            if k >= self.n_frames:
                break
            cached = self.cache.get(k)
            if cached is None:
                cached = _read_only(frame)
                self.cache.put(k, cached)
            yield cached
        if count < self.n_frames:
            raise VideoError(
                f"{self.path} stopped decoding at frame {count} of {self.n_frames}; "
                "the file may have changed since it was opened"
            )

    def close(self) -> None:
        """Release the decoder and the cache; later reads raise :class:`VideoError`."""
        with self._lock:
            if not self._closed:
                self._closed = True
                self._release()
                self.cache.clear()

    def __enter__(self) -> VideoSource:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}({self.path!s}, {self.n_frames} frames, "
            f"{self.width}x{self.height}, {self.fps:g} fps)"
        )


class ArrayVideo(VideoSource):
    """A video held in memory, for tests and synthetic clips.

    Parameters
    ----------
    frames : array_like of uint8, shape (T, H, W, 3)
        RGB frames, T >= 1.
    fps : float
        Frames per second.
    """

    def __init__(self, frames: np.ndarray, fps: float = DEFAULT_FPS) -> None:
        super().__init__(cache_bytes=0)  # the frames are in memory already
        arr = np.asarray(frames)
        if arr.ndim != 4 or arr.shape[3] != 3 or arr.dtype != np.uint8:
            raise VideoError(
                f"frames must be a (T, H, W, 3) uint8 array, got shape {arr.shape} "
                f"and dtype {arr.dtype}"
            )
        if arr.shape[0] == 0:
            raise VideoError("an in-memory video needs at least one frame")
        if not (math.isfinite(fps) and fps > 0):
            raise VideoError(f"fps must be a positive number, got {fps}")
        self._frames = _read_only(arr.view())
        self.n_frames, self.height, self.width = (int(s) for s in arr.shape[:3])
        self.fps = float(fps)
        self.path = None

    def _decode(self, k: int) -> np.ndarray:
        return self._frames[k]

    def _iter_decode(self) -> Iterator[np.ndarray]:
        yield from self._frames

    def _release(self) -> None:
        self._frames = self._frames[:0]


class _ContainerVideo(VideoSource):
    """mp4 / avi / mov / webm / mkv through OpenCV's FFmpeg backend."""

    def __init__(self, path: Path, cache_bytes: int, progress: ProgressCallback | None) -> None:
        super().__init__(cache_bytes)
        self.path = path
        self._cap = self._open_capture()
        self._seek_reliable = True
        try:
            self._count_frames(progress)
        except BaseException:
            self._cap.release()
            raise

    def _open_capture(self) -> cv2.VideoCapture:
        # Naming the backend keeps OpenCV from treating "%d" in a file name as an image
        # sequence pattern. OpenCV warns on stderr when FFmpeg refuses a file; the user
        # gets our message instead.
        level = cv2.utils.logging.getLogLevel()
        cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_ERROR)
        try:
            cap = cv2.VideoCapture(str(self.path), cv2.CAP_FFMPEG)
        finally:
            cv2.utils.logging.setLogLevel(level)
        if not cap.isOpened():
            cap.release()
            raise _not_a_video(
                self.path, "the file is not a video OpenCV can decode, or it is damaged "
                "or truncated (for an mp4: its index, the 'moov' atom, is missing)"
            )
        return cap

    def _count_frames(self, progress: ProgressCallback | None) -> None:
        cap = self._cap
        listed = cap.get(cv2.CAP_PROP_FRAME_COUNT)
        listed = int(listed) if math.isfinite(listed) and listed > 0 else 0
        fps = cap.get(cv2.CAP_PROP_FPS)
        self.fps = float(fps) if math.isfinite(fps) and 0 < fps <= 1000 else DEFAULT_FPS
        checkpoints: list[bytes] = []
        first = None
        n = 0
        while cap.grab():  # grab decodes without the colour conversion: fast
            if n % CHECKPOINT_STRIDE == 0:
                ok, bgr = cap.retrieve()
                if not ok or bgr is None:
                    break
                checkpoints.append(_fingerprint(bgr))
                if n == 0:
                    first = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
            n += 1
            if progress is not None and n % 64 == 0:
                progress(n, max(listed, n))
        if n == 0 or first is None:
            raise _not_a_video(self.path, "it contains no frames that decode")
        # The container lists a few frames too many for some good files (teddy.mp4: 1,
        # pillow.mp4: 2); many more missing frames mean the data stops early.
        if listed - n > max(3, 0.02 * listed):
            raise _not_a_video(
                self.path, f"it seems truncated or damaged: the container lists {listed} "
                f"frames but only {n} decode"
            )
        if progress is not None:
            progress(n, n)
        self.n_frames = n
        self.height, self.width = (int(s) for s in first.shape[:2])
        self._checkpoints = checkpoints
        self._pos = n  # index of the frame the next grab returns: at the end after counting
        self.cache.put(0, _read_only(first))

    def _grab_to(self, k: int) -> None:
        """Advance the decoder so that the next frame it returns is ``k``."""
        while self._pos < k:
            if not self._cap.grab():
                raise _not_a_video(self.path, f"decoding stopped at frame {self._pos}")
            self._pos += 1

    def _restart(self) -> None:
        self._cap.release()
        self._cap = self._open_capture()
        self._pos = 0

    def _seek_to_checkpoint(self, k: int) -> np.ndarray | None:
        """Position the decoder at or before ``k`` through a verified seek.

        Returns the checkpoint frame (BGR) the verification decoded, or None when the
        decoder restarted from the beginning.
        """
        c = (k // CHECKPOINT_STRIDE) * CHECKPOINT_STRIDE
        if self._seek_reliable and c > 0:
            self._cap.set(cv2.CAP_PROP_POS_FRAMES, c)
            ok, bgr = self._cap.read()
            expected = self._checkpoints[c // CHECKPOINT_STRIDE]
            if ok and bgr is not None and _fingerprint(bgr) == expected:
                self._pos = c + 1
                return bgr
            # This file's seeking lands on the wrong frame: decode from the start from now on.
            self._seek_reliable = False
        self._restart()
        return None

    def _decode(self, k: int) -> np.ndarray:
        if not self._pos <= k < self._pos + FORWARD_LIMIT:
            checkpoint = self._seek_to_checkpoint(k)
            if checkpoint is not None and self._pos == k + 1:  # k is the checkpoint itself
                return cv2.cvtColor(checkpoint, cv2.COLOR_BGR2RGB)
        self._grab_to(k)
        ok, bgr = self._cap.read()
        if not ok or bgr is None:
            raise _not_a_video(self.path, f"frame {k} did not decode")
        self._pos = k + 1
        return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)

    def _iter_decode(self) -> Iterator[np.ndarray]:
        # Its own decoder, so a worker playing the whole video does not fight the UI's
        # random reads over one decoder position.
        cap = self._open_capture()
        try:
            for k in range(self.n_frames):
                cached = self.cache.get(k)
                if cached is not None:  # skip the colour conversion of a frame we have
                    if not cap.grab():
                        return
                    yield cached
                else:
                    ok, bgr = cap.read()
                    if not ok or bgr is None:
                        return
                    yield cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
        finally:
            cap.release()

    def _release(self) -> None:
        self._cap.release()


class _GifVideo(VideoSource):
    """An animated GIF through Pillow, which composes frames with their disposal methods."""

    def __init__(self, path: Path, cache_bytes: int) -> None:
        super().__init__(cache_bytes)
        from PIL import Image, UnidentifiedImageError

        self.path = path
        try:
            self._image = Image.open(path)
            self._image.load()
            n = int(getattr(self._image, "n_frames", 1))
        except (UnidentifiedImageError, OSError, ValueError, EOFError) as exc:
            raise _not_a_video(path, f"it is not a readable GIF ({exc})") from None
        durations = []
        try:  # decode every frame once, so a damaged file fails now rather than mid-way
            for k in range(n):
                self._image.seek(k)
                self._image.load()
                durations.append(float(self._image.info.get("duration") or 0.0))
            self._image.seek(0)
            first = np.asarray(self._image.convert("RGB"))
        except (OSError, ValueError, EOFError) as exc:
            self._image.close()
            raise _not_a_video(
                path, f"it seems truncated or damaged: frame {len(durations)} of {n} does not "
                f"decode ({exc})"
            ) from None
        self.n_frames = n
        self.height, self.width = (int(s) for s in first.shape[:2])
        # A GIF gives each frame its own duration; the mean rate keeps the clip's length.
        total_ms = sum(durations)
        self.fps = 1000.0 * n / total_ms if total_ms > 0 else DEFAULT_FPS
        self.cache.put(0, _read_only(first))

    def _decode(self, k: int) -> np.ndarray:
        try:
            self._image.seek(k)
            return np.asarray(self._image.convert("RGB"))
        except (OSError, ValueError, EOFError) as exc:
            raise _not_a_video(self.path, f"frame {k} did not decode ({exc})") from None

    def _release(self) -> None:
        self._image.close()


def _natural_key(name: str) -> list[object]:
    """Sort key that orders ``frame2`` before ``frame10``."""
    return [int(part) if part.isdigit() else part.lower() for part in re.split(r"(\d+)", name)]


class _ImageFolderVideo(VideoSource):
    """A folder of numbered still images, in natural order of their names."""

    def __init__(self, path: Path, cache_bytes: int, fps: float | None) -> None:
        super().__init__(cache_bytes)
        from PIL import Image, UnidentifiedImageError

        self.path = path
        files = [
            f for f in path.iterdir()
            if f.is_file() and f.suffix.lower() in IMAGE_SUFFIXES and not f.name.startswith(".")
        ]
        if not files:
            raise _not_a_video(
                path, "the folder holds no images (expected numbered "
                + ", ".join(IMAGE_SUFFIXES) + " files)"
            )
        self._files = sorted(files, key=lambda f: _natural_key(f.name))
        sizes = {}
        for f in self._files:  # headers only: cheap, and catches a stray odd-sized image now
            try:
                with Image.open(f) as im:
                    sizes.setdefault(im.size, f)
            except (UnidentifiedImageError, OSError) as exc:
                raise _not_a_video(path, f"{f.name} is not a readable image ({exc})") from None
        if len(sizes) > 1:
            (a, fa), (b, fb) = list(sizes.items())[:2]
            raise _not_a_video(
                path, f"its images differ in size ({fa.name} is {a[0]}x{a[1]}, "
                f"{fb.name} is {b[0]}x{b[1]})"
            )
        self.width, self.height = next(iter(sizes))
        self.n_frames = len(self._files)
        fps = DEFAULT_FPS if fps is None else float(fps)
        if not (math.isfinite(fps) and fps > 0):
            raise VideoError(f"fps must be a positive number, got {fps}")
        self.fps = fps

    def _decode(self, k: int) -> np.ndarray:
        bgr = cv2.imread(str(self._files[k]), cv2.IMREAD_COLOR)
        if bgr is None:
            raise _not_a_video(self.path, f"{self._files[k].name} did not decode")
        return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def open_video(
    path: str | os.PathLike[str],
    cache_bytes: int = DEFAULT_CACHE_BYTES,
    *,
    fps: float | None = None,
    progress: ProgressCallback | None = None,
) -> VideoSource:
    """Open a video file, an animated GIF or a folder of numbered images.

    Parameters
    ----------
    path : path-like
        An ``.mp4``/``.m4v``/``.avi``/``.mov``/``.webm``/``.mkv`` file, a ``.gif``, or a
        folder of ``.png``/``.jpg``/... frames (natural sort of their names).
    cache_bytes : int
        Byte budget of the decoded-frame cache (default 512 MB).
    fps : float, optional
        Frame rate of an image folder (default 24); ignored for files, which carry theirs.
    progress : callable, optional
        ``progress(done, total)`` during the frame-counting pass of a container video;
        it may raise :class:`~livesketch.core.errors.Cancelled` to stop.

    Returns
    -------
    VideoSource

    Raises
    ------
    VideoError
        Missing, unreadable, truncated, zero-frame or unsupported input.
    """
    p = Path(path)
    if not p.exists():
        raise _not_a_video(p, "there is no such file or folder")
    if p.is_dir():
        return _ImageFolderVideo(p, cache_bytes, fps)
    if not p.is_file():
        raise _not_a_video(p, "it is not a regular file")
    suffix = p.suffix.lower()
    if suffix not in CONTAINER_SUFFIXES + GIF_SUFFIXES:
        raise _not_a_video(
            p, f"the ending {suffix or '(none)'!r} is not supported; use one of "
            + ", ".join(CONTAINER_SUFFIXES + GIF_SUFFIXES) + " or a folder of images"
        )
    try:
        size = p.stat().st_size
    except OSError as exc:
        raise _not_a_video(p, f"it cannot be opened ({exc.strerror})") from None
    if size == 0:
        raise _not_a_video(p, "the file is empty")
    if not os.access(p, os.R_OK):
        raise _not_a_video(p, "you do not have permission to read it")
    if suffix in GIF_SUFFIXES:
        return _GifVideo(p, cache_bytes)
    return _ContainerVideo(p, cache_bytes, progress)
