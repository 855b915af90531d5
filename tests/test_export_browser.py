"""Exported SVG and Lottie played by a real headless browser, frame by frame.

Chromium (Debian's ``chromium``, installed by ``.ci/setup-browser.sh``) shows the SVG with
its SMIL timeline paused at a chosen time, and the Lottie file through the pinned
``lottie-web`` player (``tests/browser/node_modules``) stopped on a chosen frame. Each
screenshot must match our own raster render of that frame and not the other frame.
"""

from __future__ import annotations

import pytest
from browser import harness
from browser.synthetic import two_strokes

from livesketch.io.writers import ExportOptions, write_animation
from livesketch.render import render_frame_array


@pytest.fixture(autouse=True)
def _full_qt_app(qapp):
    """Render inside pytest-qt's QApplication: a bare QGuiApplication made by the renderer
    would stay for the whole session and break the widget tests that run later."""
    return qapp


pytestmark = pytest.mark.skipif(
    harness.chromium_path() is None,
    reason="chromium is not installed (run .ci/setup-browser.sh as root to install it)",
)

W, H = 240, 180
FPS = 4.0
TOLERANCE = 1.5  # mean |difference| in 0-255 levels; another frame scores 12 or more


@pytest.fixture(scope="module")
def played(tmp_path_factory):
    """Export once; yield (geometry, folder, base URL) with a live local server."""
    folder = tmp_path_factory.mktemp("browser")
    harness.copy_pages(folder)
    g = two_strokes(n_frames=8, fps=FPS)
    write_animation(g, folder / "anim.svg")
    write_animation(g, folder / "anim.json")
    with harness.serve(folder, lifetime=90.0) as base:
        yield g, folder, base


def _check_two_frames(g, shots: dict[int, object]) -> None:
    a, b = sorted(shots)
    renders = {k: render_frame_array(g, k) for k in shots}
    assert harness.aligned_difference(shots[a], shots[b]) > 5 * TOLERANCE  # they differ
    for k in shots:
        other = b if k == a else a
        own = harness.aligned_difference(shots[k], renders[k])
        assert own < TOLERANCE, f"frame {k}: browser vs our render differ by {own:.2f}"
        assert harness.aligned_difference(shots[k], renders[other]) > 5 * TOLERANCE


def test_svg_plays_each_frame_at_its_time(played):
    g, _, base = played
    shots = {}
    for k in (1, 5):
        t = (k + 0.5) / FPS  # the middle of frame k's display time
        shots[k] = harness.screenshot(f"{base}/svg_page.html?src=anim.svg&t={t}", W, H)
    _check_two_frames(g, shots)


def test_svg_opened_directly_shows_the_first_frame(played):
    g, folder, base = played
    # Opened on its own the SVG plays in real time; at 0.03 speed frame 0 lasts 8 s (an
    # export plays at 0.1 fps at the slowest, core/export_limits.py), so a slow, loaded
    # machine still photographs frame 0.
    write_animation(g, folder / "slow.svg", options=ExportOptions(speed=0.03))
    shot = harness.screenshot(f"{base}/slow.svg", W, H, budget_ms=100)
    assert harness.aligned_difference(shot, render_frame_array(g, 0)) < TOLERANCE


@pytest.mark.skipif(not harness.LOTTIE_JS.exists(),
                    reason="lottie-web is not installed: run 'npm ci' in tests/browser "
                           "(.ci/setup-browser.sh does)")
def test_lottie_web_plays_each_frame(played):
    g, _, base = played
    shots = {
        k: harness.screenshot(f"{base}/lottie_page.html?src=anim.json&frame={k}&w={W}&h={H}",
                              W, H)
        for k in (2, 6)
    }
    _check_two_frames(g, shots)


@pytest.mark.skipif(not harness.LOTTIE_JS.exists(), reason="lottie-web is not installed")
def test_lottie_web_plays_a_scaled_transparent_export(played):
    g, folder, base = played
    write_animation(g, folder / "big.json",
                    options=ExportOptions(scale=1.5, background="transparent"))
    w, h = int(W * 1.5), int(H * 1.5)
    shot = harness.screenshot(f"{base}/lottie_page.html?src=big.json&frame=3&w={w}&h={h}", w, h)
    # The page is white, so the transparent export shows over white like our render.
    want = render_frame_array(g, 3, scale=1.5)
    assert harness.aligned_difference(shot, want) < TOLERANCE
