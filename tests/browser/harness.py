"""Drive Debian's headless chromium: serve a folder on 127.0.0.1 and take screenshots.

Screenshots use chromium's own ``--screenshot`` (no driver needed). Each run gets a fresh
profile folder, and the local server lives only inside a ``with serve(...)`` block (and
stops by itself after ``lifetime`` seconds whatever happens).
"""

from __future__ import annotations

import contextlib
import functools
import http.server
import shutil
import subprocess
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
LOTTIE_JS = HERE / "node_modules" / "lottie-web" / "build" / "player" / "lottie.min.js"
CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--hide-scrollbars", "--force-device-scale-factor=1", "--mute-audio",
]


def chromium_path() -> str | None:
    """The chromium executable, or None when it is not installed."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


def copy_pages(folder: Path) -> None:
    """Put the test pages and the pinned lottie-web player into ``folder``."""
    shutil.copy(HERE / "svg_page.html", folder / "svg_page.html")
    shutil.copy(HERE / "lottie_page.html", folder / "lottie_page.html")
    if LOTTIE_JS.exists():
        shutil.copy(LOTTIE_JS, folder / "lottie.min.js")


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):  # noqa: A002 - the base class's name
        pass


@contextlib.contextmanager
def serve(folder: Path, lifetime: float = 60.0) -> Iterator[str]:
    """Serve ``folder`` on 127.0.0.1 (a free port) and yield the base URL."""
    handler = functools.partial(_QuietHandler, directory=str(folder))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    timer = threading.Timer(lifetime, server.shutdown)  # bounded even if a test hangs
    timer.daemon = True
    timer.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        timer.cancel()
        server.shutdown()
        server.server_close()
        thread.join(timeout=5)


def screenshot(url: str, width: int, height: int, budget_ms: int = 2000) -> np.ndarray:
    """Load ``url`` in headless chromium and return the page as an (H, W, 3) uint8 array.

    ``budget_ms`` of virtual time lets the page fetch its files and run its scripts
    before the picture is taken.
    """
    from PIL import Image

    exe = chromium_path()
    if exe is None:
        raise RuntimeError("chromium is not installed")
    with tempfile.TemporaryDirectory(prefix="ls-chromium-") as profile:
        out = Path(profile) / "shot.png"
        subprocess.run(
            [exe, *CHROMIUM_FLAGS, f"--user-data-dir={profile}/profile",
             f"--window-size={width},{height}", f"--virtual-time-budget={budget_ms}",
             f"--screenshot={out}", url],
            check=True, timeout=60, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )
        return np.asarray(Image.open(out).convert("RGB"))


def aligned_difference(a: np.ndarray, b: np.ndarray, shift: int = 2) -> float:
    """Smallest mean absolute difference (0-255) of two RGB(A) images over small shifts.

    Browsers and Qt may place the same line half a pixel apart; comparing the interiors
    under every integer shift up to ``shift`` pixels absorbs that, and nothing more.
    """
    a = np.asarray(a, dtype=np.float32)[..., :3]
    b = np.asarray(b, dtype=np.float32)[..., :3]
    h, w = min(a.shape[0], b.shape[0]), min(a.shape[1], b.shape[1])
    core = b[shift : h - shift, shift : w - shift]
    best = np.inf
    for dy in range(-shift, shift + 1):
        for dx in range(-shift, shift + 1):
            moved = a[shift + dy : h - shift + dy, shift + dx : w - shift + dx]
            best = min(best, float(np.abs(moved - core).mean()))
    return best
