"""Video input benchmark: opening (frame count by decoding) and exact random access.

For every video in ../shared/data/videos, on the same file in the same run:

- open: ``open_video`` (decode-only counting pass with checkpoint fingerprints) beside the
  two ways a user would count frames with OpenCV: the container's ``CAP_PROP_FRAME_COUNT``
  (instant, sometimes wrong) and a plain ``grab()`` loop;
- random access to 20 random frames: ``src.frame(k)`` with the cache off beside OpenCV's
  ``set(CAP_PROP_POS_FRAMES, k)`` + ``read()``, each checked against the frames read in order.

Run: ``python benchmarks/bench_video.py``.
"""

from __future__ import annotations

import hashlib
import random
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import cv2  # noqa: E402

from livesketch.io.video import open_video  # noqa: E402

VIDEOS = REPO.parent / "shared" / "data" / "videos"


def _digest(frame) -> str:
    return hashlib.blake2b(frame.tobytes(), digest_size=16).hexdigest()


def main() -> int:
    if not VIDEOS.is_dir():
        print(f"{VIDEOS} is absent; nothing to measure")
        return 1
    rng = random.Random(3)
    rows = []
    for path in sorted(VIDEOS.iterdir()):
        cap = cv2.VideoCapture(str(path))
        listed = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
        t = time.perf_counter()
        grabbed = 0
        while cap.grab():
            grabbed += 1
        t_grab = time.perf_counter() - t
        t = time.perf_counter()
        src = open_video(path, cache_bytes=0)
        t_open = time.perf_counter() - t
        truth = [_digest(f) for f in src]
        picks = [rng.randrange(src.n_frames) for _ in range(20)]
        t = time.perf_counter()
        ours_ok = sum(_digest(src.frame(k)) == truth[k] for k in picks)
        t_ours = time.perf_counter() - t
        t = time.perf_counter()
        cv_ok = 0
        for k in picks:
            cap.set(cv2.CAP_PROP_POS_FRAMES, k)
            ok, bgr = cap.read()
            cv_ok += bool(ok) and _digest(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)) == truth[k]
        t_cv = time.perf_counter() - t
        cap.release()
        src.close()
        rows.append((path.name, f"{src.width}x{src.height}", listed, grabbed, src.n_frames,
                     t_open, t_grab, t_ours, ours_ok, t_cv, cv_ok))
    head = ("video", "size", "meta", "grab", "ours", "open s", "grab s", "open/grab",
            "rand20 s", "ok", "cv seek s", "ok", "ours/cv")
    print(" | ".join(f"{h:>10}" for h in head))
    for name, size, listed, grabbed, n, t_open, t_grab, t_ours, ok1, t_cv, ok2 in rows:
        cells = (name[:18], size, listed, grabbed, n, f"{t_open:.3f}", f"{t_grab:.3f}",
                 f"{t_open / t_grab:.2f}", f"{t_ours:.3f}", f"{ok1}/20", f"{t_cv:.3f}",
                 f"{ok2}/20", f"{t_ours / t_cv:.2f}")
        print(" | ".join(f"{c:>10}" for c in cells))
    total_open = sum(r[5] for r in rows)
    total_grab = sum(r[6] for r in rows)
    print(f"total open {total_open:.2f} s for {sum(r[4] for r in rows)} frames "
          f"(grab loop alone {total_grab:.2f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
