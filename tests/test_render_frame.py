"""Rendering one frame with QPainter: placement, colour, width, caps, background, onion skin."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from browser.synthetic import horizontal_line, two_strokes

from livesketch.render import (
    image_to_array,
    paint_frame,
    parse_color,
    render_frame,
    render_frame_array,
)


@pytest.fixture(autouse=True)
def _full_qt_app(qapp):
    """Render inside pytest-qt's QApplication: a bare QGuiApplication made by the renderer
    would stay for the whole session and break the widget tests that run later."""
    return qapp


def test_parse_color_keeps_css_alpha_order():
    assert parse_color("#ff000080") == (255, 0, 0, 128)  # Qt would read this as #aarrggbb
    assert parse_color("#0f0") == (0, 255, 0, 255)
    assert parse_color("#123456") == (0x12, 0x34, 0x56, 255)
    assert parse_color("transparent") == (0, 0, 0, 0)
    with pytest.raises(ValueError, match="not a colour"):
        parse_color("#12345")


def test_size_and_scale():
    g = two_strokes()
    assert render_frame(g, 0).size().toTuple() == (240, 180)
    assert render_frame_array(g, 0, scale=0.5).shape == (90, 120, 4)
    a = render_frame_array(g, 0, size=(100, 100))  # fitted: scale min(100/240, 100/180)
    assert a.shape == (100, 100, 4)
    assert (a[80:, :, :3] == 255).all()  # below the fitted drawing: background only


def test_line_lands_where_svg_puts_it_with_its_colour_and_width():
    # A 4-px line centred on y = 20.5 covers rows 18..22 exactly between x = 10 and 50
    # (SVG convention: pixel row r spans y in [r, r + 1]).
    a = render_frame_array(horizontal_line(y=20.5, width=4.0, color="#204060"), 0)
    col = a[:, 30, :3].astype(int)
    inked = np.where((col != 255).any(axis=1))[0]
    assert inked.min() >= 18 and inked.max() <= 22
    assert (col[19:22] == [0x20, 0x40, 0x60]).all()  # fully covered rows: the exact colour
    assert (a[:, 30, 3] == 255).all()  # opaque white background


def test_round_caps_reach_half_a_width_past_the_end():
    a = render_frame_array(horizontal_line(y=20.5, width=8.0), 0)
    # The line ends at x = 50; a round cap of radius 4 inks x in [50, 54) on the axis row.
    assert a[20, 52, 0] < 64
    assert a[20, 56, 0] == 255
    # ...and is round: the cap's corner (52.5, 16.5) is outside the radius-4 disc.
    assert a[16, 53, 0] > a[20, 53, 0]


def test_transparent_background_and_antialiased_edges():
    a = render_frame_array(horizontal_line(y=20.3, width=3.0), 0, background="transparent")
    assert a[0, 0, 3] == 0 and a[20, 30, 3] == 255
    edge = a[:, 30, 3]
    assert ((edge > 0) & (edge < 255)).any()  # antialiasing leaves partial coverage


def test_stroke_alpha_is_applied():
    a = render_frame_array(horizontal_line(color="#00000080"), 0)
    assert abs(int(a[20, 30, 0]) - 127) <= 2  # half-transparent black over white


def test_frames_differ_and_out_of_range_is_refused():
    g = horizontal_line(n_frames=2)
    a0, a1 = render_frame_array(g, 0), render_frame_array(g, 1)
    assert a0[20, 30, 0] < 50 and a1[20, 30, 0] == 255 and a1[30, 30, 0] < 50
    with pytest.raises(IndexError, match="out of range"):
        render_frame(g, 2)


def test_onion_skin_shows_the_previous_frame_faded():
    g = horizontal_line(n_frames=2)
    a = render_frame_array(g, 1, onion_skin=1)
    assert 100 < a[20, 30, 0] < 230  # the ghost of frame 0: partly inked
    assert a[30, 30, 0] < 50  # the current frame at full strength
    assert render_frame_array(g, 0, onion_skin=3)[30, 30, 0] == 255  # no frames before 0


def test_video_frame_is_drawn_behind_the_strokes():
    g = horizontal_line()
    video = np.zeros((20, 30, 3), dtype=np.uint8)
    video[..., 1] = 200  # green, half the canvas resolution: stretched over it
    a = render_frame_array(g, 0, video_frame=video)
    assert tuple(a[5, 5, :3]) == (0, 200, 0)
    assert tuple(a[20, 30, :3]) == (0, 0, 0)


def test_image_to_array_unpremultiplies():
    a = image_to_array(render_frame(horizontal_line(color="#ff000080"), 0, background=None))
    assert a.dtype == np.uint8 and a.shape == (40, 60, 4)
    r, g, b, alpha = (int(v) for v in a[20, 30])
    assert abs(alpha - 128) <= 2 and r >= 250 and g == 0 and b == 0


def test_renders_without_an_app_or_a_display():
    # A batch export has no QGuiApplication and no DISPLAY: the renderer makes its own.
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "QT_QPA_PLATFORM",
                                                             "WAYLAND_DISPLAY")}
    code = (
        "import sys; sys.path.insert(0, 'tests')\n"
        "from browser.synthetic import two_strokes\n"
        "from livesketch.render import render_frame_array\n"
        "a = render_frame_array(two_strokes(), 3)\n"
        "print(a.shape, int((a[..., 0] < 128).sum()) > 0)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         cwd=os.path.dirname(os.path.dirname(__file__)), timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "(180, 240, 4) True"


def test_paint_frame_on_any_painter_matches_render_frame():
    from PySide6.QtGui import QImage, QPainter

    g = two_strokes()
    image = QImage(480, 360, QImage.Format.Format_ARGB32_Premultiplied)
    image.fill(0xFFFFFFFF)
    painter = QPainter(image)
    painter.scale(2.0, 2.0)  # a canvas zoomed to 200 %
    paint_frame(painter, g, 3, onion_skin=2)
    painter.end()
    np.testing.assert_array_equal(image_to_array(image),
                                  render_frame_array(g, 3, scale=2.0, onion_skin=2))
