"""SVG import: shapes, transforms, viewBox, styles, tolerance sampling, bad files."""

from __future__ import annotations

import json

import numpy as np
import pytest
import svgpathtools
from conftest import shared_data_or_skip

from livesketch.core.errors import SketchError
from livesketch.io import svg_import
from livesketch.io.quickdraw import load_ndjson
from livesketch.io.sketch_file import load_sketch
from livesketch.io.svg_import import OUTLINE_WIDTH, load_svg

NS = 'xmlns="http://www.w3.org/2000/svg"'


def _svg(tmp_path, body: str, root_attrs: str = 'viewBox="0 0 200 100"', name="a.svg"):
    path = tmp_path / name
    path.write_text(f"<svg {NS} {root_attrs}>{body}</svg>")
    return path


def _segment_distance(points: np.ndarray, closed: bool, query: np.ndarray) -> np.ndarray:
    """Distance of each query point (q, 2) to the polyline."""
    a = points
    b = np.roll(points, -1, axis=0) if closed else points[1:]
    a = a if closed else points[:-1]
    ab = b - a
    t = np.clip(((query[:, None] - a[None]) * ab[None]).sum(-1)
                / np.maximum((ab * ab).sum(-1), 1e-300)[None], 0, 1)
    nearest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(query[:, None] - nearest, axis=-1).min(axis=1)


# -- shapes and geometry --------------------------------------------------------------------

def test_rect_line_polyline_polygon_exact(tmp_path):
    path = _svg(tmp_path, """
      <rect x="10" y="20" width="30" height="40" stroke="red" stroke-width="2" fill="none"/>
      <line x1="0" y1="0" x2="50" y2="5" stroke="#0f0"/>
      <polyline points="0,0 10,0 10,10" stroke="rgb(0, 0, 255)" fill="none"/>
      <polygon points="100 0, 110 0, 105 8" stroke="black"/>""")
    sk = load_svg(path)
    assert (sk.width, sk.height) == (200, 100)
    rect, line, poly, tri = sk.strokes
    assert np.array_equal(rect.points, [[10, 20], [40, 20], [40, 60], [10, 60]]) and rect.closed
    assert (rect.color, rect.width) == ("#ff0000", 2.0)
    assert np.array_equal(line.points, [[0, 0], [50, 5]]) and not line.closed
    assert line.color == "#00ff00" and line.width == 1.0
    assert np.array_equal(poly.points, [[0, 0], [10, 0], [10, 10]]) and not poly.closed
    assert poly.color == "#0000ff"
    assert np.array_equal(tri.points, [[100, 0], [110, 0], [105, 8]]) and tri.closed
    assert [s.id for s in sk.strokes] == [0, 1, 2, 3]


@pytest.mark.parametrize("tol", [1.0, 0.25, 0.05])
def test_circle_within_tolerance_with_few_points(tmp_path, tol):
    path = _svg(tmp_path, '<circle cx="100" cy="50" r="40" stroke="black" fill="none"/>')
    (c,) = load_svg(path, tolerance=tol).strokes
    assert c.closed
    r = np.linalg.norm(c.points - [100, 50], axis=1)
    assert np.allclose(r, 40)  # samples lie on the circle
    mids = (c.points + np.roll(c.points, -1, axis=0)) / 2
    assert (40 - np.linalg.norm(mids - [100, 50], axis=1)).max() <= tol  # chords within tol
    optimal = np.pi / np.arccos(1 - tol / 40)  # fewest chords that meet the tolerance
    assert len(c.points) <= 1.6 * optimal + 2


def test_rounded_rect_and_rotated_ellipse(tmp_path):
    path = _svg(tmp_path, """
      <rect x="0" y="0" width="100" height="60" rx="10" stroke="black" fill="none"/>
      <ellipse cx="50" cy="50" rx="30" ry="10" transform="rotate(30 50 50)" stroke="black"
               fill="none"/>""")
    rect, ell = load_svg(path).strokes
    assert rect.closed and ell.closed
    assert rect.points[:, 0].min() == pytest.approx(0)
    assert rect.points[:, 0].max() == pytest.approx(100)
    # straight sides are exact: points on the top edge have y = 0 only between the corners
    top = rect.points[np.isclose(rect.points[:, 1], 0)]
    assert top[:, 0].min() == pytest.approx(10) and top[:, 0].max() == pytest.approx(90)
    a = np.radians(-30)
    q = ell.points - 50
    local = q @ np.array([[np.cos(a), np.sin(a)], [-np.sin(a), np.cos(a)]])
    assert np.allclose((local[:, 0] / 30) ** 2 + (local[:, 1] / 10) ** 2, 1)


def test_cubic_sampling_is_within_tolerance_and_lines_cost_two_points(tmp_path):
    d = "M10 80 C 40 10, 65 10, 95 80 S 150 150, 180 80"
    path = _svg(tmp_path, f"""
      <path d="{d}" stroke="black" fill="none"/>
      <path d="M0 0 L150 90" stroke="black"/>
      <path d="M0 0 C 10 0 20 0 30 0" stroke="black"/>""")
    curve, line, flat = load_svg(path, tolerance=0.1).strokes
    dense = svgpathtools.parse_path(d)
    t = np.linspace(0, 1, 4001)
    truth = np.concatenate([np.asarray(seg.point(t)) for seg in dense])
    truth = np.column_stack([truth.real, truth.imag])
    assert _segment_distance(curve.points, False, truth).max() <= 0.1
    assert len(curve.points) < 80
    assert len(line.points) == 2 and len(flat.points) == 2


def test_subpaths_become_strokes_and_closed_ones_are_marked(tmp_path):
    d = "M0 0 L10 0 L10 10 Z m 5 5 l 1 0 M20 20 L30 20 M30 20 L30 30 M40 0 h 5 v 5 h -5 v -5"
    path = _svg(tmp_path, f'<path stroke="black" fill="none" d="{d}"/>')
    strokes = load_svg(path).strokes
    assert len(strokes) == 5
    assert np.array_equal(strokes[0].points, [[0, 0], [10, 0], [10, 10]]) and strokes[0].closed
    # relative moveto after Z starts from the closed subpath's start (0, 0)
    assert np.array_equal(strokes[1].points, [[5, 5], [6, 5]]) and not strokes[1].closed
    # an M that starts where the previous subpath ended still starts a new stroke
    assert np.array_equal(strokes[2].points, [[20, 20], [30, 20]])
    assert np.array_equal(strokes[3].points, [[30, 20], [30, 30]])
    # a path that returns to its start is closed, without the repeated point
    assert strokes[4].closed and len(strokes[4].points) == 4


def test_nested_transforms_and_viewbox(tmp_path):
    path = _svg(tmp_path, """
      <g transform="translate(10,20)">
        <g transform="scale(2)">
          <line x1="1" y1="1" x2="2" y2="1" transform="matrix(1 0 0 1 5 0)" stroke="black"
                stroke-width="3"/>
        </g>
        <line x1="0" y1="10" x2="0" y2="20" transform="skewX(45)" stroke="black"/>
        <line x1="10" y1="0" x2="20" y2="0" transform="skewY(45) rotate(90)" stroke="black"/>
      </g>""", root_attrs='viewBox="10 20 100 50" width="400" height="200"')
    sk = load_svg(path)
    assert (sk.width, sk.height) == (100, 50)  # viewBox size, not the 400x200 viewport
    a, b, c = sk.strokes
    # translate(10,20) scale(2) translate(5,0): (1,1) -> (22, 22) -> minus viewBox origin
    assert np.allclose(a.points, [[12, 2], [14, 2]])
    assert a.width == pytest.approx(6)  # the stroke width scales with the transform
    assert np.allclose(b.points, [[10, 10], [20, 20]])  # skewX(45): x += y
    # rotate(90): (10,0)->(0,10); skewY(45): y += x -> (0,10); then translate and viewBox
    assert np.allclose(c.points, [[0, 10], [0, 20]])


def test_width_and_height_without_viewbox(tmp_path):
    path = _svg(tmp_path, '<line x1="0" y1="0" x2="5" y2="5" stroke="black"/>',
                root_attrs='width="3in" height="120px"')
    sk = load_svg(path)
    assert (sk.width, sk.height) == (288, 120)


def test_inherited_styles(tmp_path):
    path = _svg(tmp_path, """
      <style>.thin { stroke-width: 0.5 } #special { stroke: orange }</style>
      <g stroke="blue" style="stroke-width:4" fill="none">
        <line x1="0" y1="0" x2="1" y2="0"/>
        <line x1="0" y1="0" x2="1" y2="0" stroke="inherit" stroke-width="inherit"/>
        <line x1="0" y1="0" x2="1" y2="0" style="stroke: #abc"/>
        <line x1="0" y1="0" x2="1" y2="0" class="thin"/>
        <line x1="0" y1="0" x2="1" y2="0" id="special" stroke="red"/>
        <g stroke="rgb(255, 0, 0)" opacity="0.5"><line x1="0" y1="0" x2="1" y2="0"/></g>
        <line x1="0" y1="0" x2="1" y2="0" stroke="rgba(0, 0, 255, 0.5)" stroke-opacity="50%"/>
        <line x1="0" y1="0" x2="1" y2="0" stroke="none"/>
        <line x1="0" y1="0" x2="1" y2="0" display="none"/>
        <line x1="0" y1="0" x2="1" y2="0" style="color: green" stroke="currentColor"/>
      </g>
      <defs><line x1="0" y1="0" x2="1" y2="0" stroke="black"/></defs>""")
    got = [(s.color, s.width) for s in load_svg(path).strokes]
    assert got == [
        ("#0000ff", 4.0), ("#0000ff", 4.0), ("#aabbcc", 4.0), ("#0000ff", 0.5),
        ("#ffa500", 4.0), ("#ff000080", 4.0), ("#0000ff40", 4.0), ("#008000", 4.0),
    ]


def test_filled_shapes_without_stroke_become_outlines(tmp_path):
    path = _svg(tmp_path, """
      <circle cx="50" cy="50" r="20" fill="purple"/>
      <path d="M0 0 L10 0 L10 10"/>
      <rect x="0" y="0" width="5" height="5" fill="none" stroke="none"/>""")
    circle, path_outline = load_svg(path).strokes
    assert circle.closed and circle.color == "#800080" and circle.width == OUTLINE_WIDTH
    # no style at all: SVG's default is a black fill, so its outline (closed by the fill)
    assert path_outline.closed and path_outline.color == "#000000"
    assert np.array_equal(path_outline.points, [[0, 0], [10, 0], [10, 10]])


def test_use_instances_defs_and_symbols(tmp_path):
    path = _svg(tmp_path, """
      <defs><path id="tick" d="M0 0 L4 0"/></defs>
      <symbol id="pair"><line x1="0" y1="0" x2="0" y2="3"/><use href="#tick" y="1"/></symbol>
      <g stroke="green">
        <use href="#tick" x="10" y="20"/>
        <use xmlns:xlink="http://www.w3.org/1999/xlink" xlink:href="#pair" x="50"
             transform="scale(2)"/>
        <use href="#missing"/>
      </g>""")
    a, b, c = load_svg(path).strokes
    assert np.array_equal(a.points, [[10, 20], [14, 20]]) and a.color == "#008000"
    # scale(2) then translate(50, 0): the symbol's line and its nested use of the tick
    assert np.array_equal(b.points, [[100, 0], [100, 6]])
    assert np.array_equal(c.points, [[100, 2], [108, 2]])


def test_use_cycles_bombs_and_deep_nesting_are_refused(tmp_path):
    cycle = _svg(tmp_path, '<g id="a" stroke="black"><line x2="1"/><use href="#a"/></g>',
                 name="cycle.svg")
    _assert_sketch_error(cycle, "refers to #a from inside itself")
    levels = ['<g id="u0"><line x2="1" stroke="black"/></g>'] + [
        f'<g id="u{i}">' + f'<use href="#u{i - 1}"/>' * 10 + "</g>" for i in range(1, 9)]
    bomb = _svg(tmp_path, "<defs>" + "".join(levels) + '</defs><use href="#u8"/>',
                name="bomb.svg")
    _assert_sketch_error(bomb, "<use> copies")
    deep = _svg(tmp_path, "<g>" * 500 + '<line x2="1" stroke="black"/>' + "</g>" * 500,
                name="deep.svg")
    _assert_sketch_error(deep, "nested")


# -- bad files --------------------------------------------------------------------------------

def _assert_sketch_error(path, *needles, **kwargs):
    with pytest.raises(SketchError) as info:
        load_svg(path, **kwargs)
    message = str(info.value)
    assert str(path) in message
    for needle in needles:
        assert needle in message
    return message


def test_invalid_xml(tmp_path):
    path = tmp_path / "bad.svg"
    path.write_text(f"<svg {NS}><path d='M0 0 L1 1'></svg>")
    _assert_sketch_error(path, "not valid XML", "line 1")


def test_not_an_svg_root(tmp_path):
    path = tmp_path / "html.svg"
    path.write_text("<html><body/></html>")
    _assert_sketch_error(path, "not <svg>")


def test_nothing_drawable(tmp_path):
    path = _svg(tmp_path, '<text x="0" y="0">hi</text><rect width="0" height="5"/>'
                '<line x1="0" y1="0" x2="1" y2="1" stroke="none"/>')
    _assert_sketch_error(path, "nothing drawable")


def test_missing_file(tmp_path):
    _assert_sketch_error(tmp_path / "none.svg", "no such file")


def test_file_over_the_byte_limit(tmp_path, monkeypatch):
    monkeypatch.setattr(svg_import, "MAX_FILE_BYTES", 2000)
    path = _svg(tmp_path, "<!-- padding -->" * 200 + '<line x2="1" stroke="black"/>')
    _assert_sketch_error(path, "MB")


def test_entity_expansion_bomb_is_refused(tmp_path):
    path = tmp_path / "bomb.svg"
    lol = "".join(f'<!ENTITY l{i} "{f"&l{i - 1};" * 10}">' for i in range(1, 10))
    path.write_text(f'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY l0 "lol">{lol}]>'
                    f'<svg {NS}><text>&l9;</text></svg>')
    _assert_sketch_error(path, "entities")


def test_billions_of_repeated_arcs_are_refused_quickly(tmp_path):
    path = _svg(tmp_path, '<path stroke="black" d="M0 0' + " a1 1 0 0 1 2 0" * 80_000 + '"/>')
    _assert_sketch_error(path, "segments")


@pytest.mark.parametrize("radius", ["1e300", "1e400"])
def test_absurd_coordinates_are_refused(tmp_path, radius):
    path = _svg(tmp_path, f'<circle cx="0" cy="0" r="{radius}" stroke="black"/>')
    _assert_sketch_error(path)


def test_bad_transform_and_bad_path_data(tmp_path):
    a = _svg(tmp_path, '<line x2="1" stroke="black" transform="wobble(3)"/>', name="a.svg")
    _assert_sketch_error(a, "transform")
    b = _svg(tmp_path, '<path id="p7" stroke="black" d="M0 0 L x 5"/>', name="b.svg")
    _assert_sketch_error(b, "p7", "path data")


def test_bad_tolerance(tmp_path):
    path = _svg(tmp_path, '<line x2="1" stroke="black"/>')
    with pytest.raises(SketchError, match="tolerance"):
        load_svg(path, tolerance=0)


def test_load_sketch_dispatches_by_ending(tmp_path):
    path = _svg(tmp_path, '<line x2="1" stroke="black"/>')
    assert len(load_sketch(path).strokes) == 1
    other = tmp_path / "a.png"
    other.write_bytes(b"png")
    with pytest.raises(SketchError, match="'.png' is not supported"):
        load_sketch(other)


# -- the shared real sketches ------------------------------------------------------------------

def _shared_svgs():
    folder = shared_data_or_skip("sketches")
    files = sorted(folder.glob("openmoji/*.svg")) + sorted(folder.glob("quickdraw/svg/*.svg"))
    assert files
    return files


def test_every_shared_svg_imports():
    for path in _shared_svgs():
        sk = load_svg(path)
        assert sk.strokes, path.name
        for s in sk.strokes:
            assert s.points.ndim == 2 and s.points.shape[1] == 2 and len(s.points) >= 1
            assert np.all(np.isfinite(s.points)), path.name
            # everything lies near the canvas (these files draw inside their viewBox)
            assert s.points.min() > -5 and s.points.max() < max(sk.width, sk.height) + 5


@pytest.mark.parametrize("name, count, closed", [
    ("openmoji/1F41F_fish.svg", 2, 1),  # body outline + gill arc (checked by eye)
    ("openmoji/2764_heart.svg", 2, 2),  # filled ring: outer and inner outline
    ("openmoji/1FA81_kite.svg", 4, 1),  # diamond, two spars, tail
    ("quickdraw/svg/fish_5385703221362688.svg", 4, 0),
    ("quickdraw/svg/cat_6411036099870720.svg", 15, 1),
    ("quickdraw/svg/tiger_4875224535269376.svg", 17, 0),
])
def test_stroke_counts_checked_by_eye(name, count, closed):
    sk = load_svg(shared_data_or_skip("sketches", *name.split("/")))
    assert len(sk.strokes) == count
    assert sum(s.closed for s in sk.strokes) == closed


def test_quickdraw_svgs_equal_their_ndjson_records():
    folder = shared_data_or_skip("sketches", "quickdraw")
    for svg in sorted((folder / "svg").glob("*.svg")):
        word, key = svg.stem.rsplit("_", 1)
        ndjson = folder / "ndjson" / f"{word}.ndjson"
        keys = [json.loads(line)["key_id"] for line in ndjson.read_text().splitlines()]
        a, b = load_ndjson(ndjson, keys.index(key)), load_svg(svg)
        assert len(a.strokes) == len(b.strokes), svg.name
        for sa, sb in zip(a.strokes, b.strokes, strict=True):
            assert np.array_equal(sa.points + 5, sb.points), svg.name  # viewBox starts at -5
            assert sa.closed == sb.closed


def test_bundled_example_sketch():
    from conftest import EXAMPLES

    sk = load_svg(EXAMPLES / "fish" / "sketch.svg")
    assert (sk.width, sk.height) == (270, 150)
    assert len(sk.strokes) == 14  # body, tail, 3 fins, gill, eye, pupil, mouth, 3 scales, 2 bubbles
    assert sum(s.closed for s in sk.strokes) == 4  # eye, pupil, bubbles
    assert {s.color for s in sk.strokes} == {"#1d2b3a", "#3a6e9a"}
