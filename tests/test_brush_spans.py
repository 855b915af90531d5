"""Brushes act on the part of a stroke under them (issue 16, item 1).

A real artist's SVG has its whole outline as one path: painting Rigid on the horse's
head must make the head's span rigid, not the whole outline, and the exported drawing
must still be one continuous line.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from PySide6.QtTest import QTest
from test_ui_sketch_support import drag_path

from livesketch.core.commands import Macro, SplitStroke
from livesketch.core.document import Document
from livesketch.core.model import Project
from livesketch.core.project_file import project_from_dict, project_to_dict
from livesketch.core.stroke_chains import chains, cut_polyline, stroke_continues
from livesketch.deform.animate import deform_animation
from livesketch.deform.metrics import procrustes_residual
from livesketch.io.svg_import import load_svg
from livesketch.io.writers.options import ExportOptions
from livesketch.io.writers.svg import write_svg
from livesketch.ui.sketch_pane import RIGID_COLOR, SketchPane
from livesketch.ui.sketch_tools import DECORATION, RIGID

# A horse standing, facing right, drawn as ONE closed path (as OpenMoji draws every
# outline): back, neck up to the head (x > 128, y < 40), nose, throat, chest, front
# legs, belly, hind legs, tail.
HORSE = [(30, 45), (110, 45), (128, 20), (140, 8), (160, 12), (166, 26), (158, 30),
         (146, 28), (136, 48), (132, 70), (130, 110), (122, 110), (118, 75), (50, 75),
         (46, 110), (38, 110), (34, 78), (24, 70), (14, 80), (18, 58)]
HEAD = (128.0, 40.0)  # the head is x >= 128, y <= 40


def horse_svg(tmp_path):
    d = "M " + " L ".join(f"{x} {y}" for x, y in HORSE) + " Z"
    path = tmp_path / "horse.svg"
    path.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 180 120" '
                    f'width="180" height="120"><path d="{d}" fill="none" stroke="#000" '
                    'stroke-width="2"/></svg>')
    return path


def in_head(points) -> np.ndarray:
    p = np.asarray(points)
    return (p[:, 0] >= HEAD[0] - 1e-6) & (p[:, 1] <= HEAD[1] + 1e-6)


class Panel:
    """The tool settings and command sink the pane's tools talk to, without a window."""

    color, width, rigidity, layer_id = "#000000", 2.0, 5.0, 0

    def __init__(self, document):
        self.document, self.done, self.messages = document, [], []

    def push(self, *commands, text=""):
        for c in commands:
            c.do(self.document)
            self.done.append(c)
        return True

    def status(self, text):
        self.messages.append(text)

    def selection_changed(self, ids):
        self.selected = list(ids)


@pytest.fixture
def horse_pane(qtbot, tmp_path):
    project = Project(sketch=load_svg(horse_svg(tmp_path)))
    document = Document(project)
    panel = Panel(document)
    pane = SketchPane(document, panel=panel)
    qtbot.addWidget(pane)
    pane.resize(720, 480)
    pane.show()
    qtbot.waitExposed(pane)
    pane.fit()
    return pane, panel, project


def head_brush_path():
    # along the head's outline from the top of the neck over the ears to the nose
    return [(131, 17), (140, 9), (152, 10), (161, 14), (165, 25), (155, 29), (145, 28)]


def paint_head(pane):
    pane.tools.set_tool(RIGID)
    pane.tools.set_brush_px(6.0)
    drag_path(pane, head_brush_path())


def pixel(pane, xy):
    image = pane.grab().toImage()
    at = pane.to_widget(*xy)
    return image.pixelColor(int(round(at.x())), int(round(at.y())))


def test_the_horse_is_one_path(horse_pane):
    _, _, project = horse_pane
    (stroke,) = project.sketch.strokes
    assert stroke.closed


def test_rigid_on_the_head_makes_only_the_head_span_rigid(horse_pane):
    pane, panel, project = horse_pane
    paint_head(pane)
    strokes = project.sketch.strokes
    rigid = [s for s in strokes if s.rigidity > 1.0]
    rest = [s for s in strokes if s.rigidity == 1.0]
    assert rigid and rest  # the outline was cut: before, the whole outline turned rigid
    assert all(in_head(s.points).all() for s in rigid)
    assert sum(in_head(s.points).all() for s in rest) == 0  # the body is not rigid
    assert all(s.rigidity == 5.0 for s in rigid)
    # the pieces still make the one closed outline, in order, at rest exactly
    (order, closed), = chains(stroke_continues(project.sketch))
    assert closed and sorted(order) == list(range(len(strokes)))
    pieces = [strokes[k].points for k in order]
    for a, b in zip(pieces, pieces[1:] + pieces[:1], strict=True):
        assert np.array_equal(a[-1], b[0])
    # one undo step, and undo gives back the single outline
    assert len(panel.done) == 1 and isinstance(panel.done[0], Macro)
    panel.done[0].undo(pane.document)
    (whole,) = project.sketch.strokes
    assert whole.closed and whole.rigidity == 1.0 and whole.continues is None


def test_the_head_span_shows_green_and_the_body_black(horse_pane, qtbot):
    pane, _, project = horse_pane
    paint_head(pane)
    pane.tools.set_tool(DECORATION)  # any tool: the rest view shows rigid spans green
    qtbot.wait(10)
    head = pixel(pane, (140 + 0.3 * 12, 8 + 0.3 * 4))  # on the head's top edge
    body = pixel(pane, (70, 45))  # on the back
    assert (head.red(), head.green(), head.blue()) == (RIGID_COLOR.red(), RIGID_COLOR.green(),
                                                        RIGID_COLOR.blue())
    assert (body.red(), body.green(), body.blue()) == (0, 0, 0)


def test_the_brush_circle_shows_the_radius_and_a_dab_picks_only_what_is_under_it(
        horse_pane, qtbot):
    pane, panel, project = horse_pane
    pane.tools.set_tool(RIGID)
    pane.tools.set_brush_px(12.0)
    # hover: the circle is drawn at the pointer, 12 screen pixels across its radius
    centre = pane.to_widget(80, 60)  # inside the body, 15 units from the back and belly
    QTest.mouseMove(pane, centre.toPoint())
    qtbot.wait(10)
    image = pane.grab().toImage()
    cx, cy = round(centre.x()), round(centre.y())

    def darkest(dx, dy, radii):
        return min(image.pixelColor(cx + r * dx, cy + r * dy).lightness() for r in radii)

    for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        assert darkest(dx, dy, (11, 12, 13)) < 150  # the circle's dark line at 12 px
        assert darkest(dx, dy, (0, 4, 8)) > 200  # its inside is left clear
        assert darkest(dx, dy, (16, 18)) > 200  # and nothing beyond it
    # ] and [ size the brush in screen pixels, whatever the zoom
    pane.setFocus()
    QTest.keyClick(pane, "]")
    assert pane.tools.brush_px == pytest.approx(15.0)
    QTest.keyClick(pane, "[")
    assert pane.tools.brush_px == pytest.approx(12.0)
    # a dab there is 12 px from nothing: 15 units at this zoom is more than 12 px
    assert 15 * pane.zoom > 12 + 2
    drag_path(pane, [(80, 60)])
    assert len(project.sketch.strokes) == 1 and project.sketch.strokes[0].rigidity == 1.0
    assert panel.messages and "touched no stroke" in panel.messages[-1]
    # a dab on the back paints a span about two radii long, centred there
    drag_path(pane, [(80, 45)])
    (rigid,) = [s for s in project.sketch.strokes if s.rigidity > 1.0]
    length = np.linalg.norm(np.diff(rigid.points, axis=0), axis=1).sum()
    reach = 12 / pane.zoom + 1.0  # the radius in sketch units, plus half the line width
    assert abs(length - 2 * reach) < 0.25 * reach
    assert np.allclose(rigid.points[:, 1], 45.0)
    assert abs(rigid.points[:, 0].mean() - 80.0) < 0.2 * reach


def bend(rest, frames=6):
    """Targets that bend the horse: the head end rises and turns, the tail end drops."""
    T = np.repeat(rest[None], frames, axis=0).copy()
    for t in range(frames):
        a = 0.5 * t / (frames - 1)
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        right = rest[:, 0] > 90
        T[t, right] = (rest[right] - [90, 60]) @ R.T + [90, 60]
        T[t, ~right, 1] += 8.0 * t / (frames - 1)
    return T


HANDLES = np.array([[20.0, 60.0], [40.0, 100.0], [126.0, 100.0], [150.0, 20.0], [90.0, 45.0],
                    [120.0, 50.0]])


def deform(sketch):
    s = sketch.strokes
    return deform_animation(
        [x.points for x in s], HANDLES, bend(HANDLES), rigidity=[x.rigidity for x in s],
        roles=[x.role for x in s],
        widths=[x.width for x in s], colors=[x.color for x in s],
        closed=[x.closed for x in s], continues=stroke_continues(sketch),
        width=sketch.width, height=sketch.height, vertex_budget=1200)


def test_the_split_outline_deforms_and_exports_as_one_continuous_line(horse_pane, tmp_path):
    pane, _, project = horse_pane
    before = deform(project.sketch)
    paint_head(pane)
    after = deform(project.sketch)
    # one output stroke, closed, however many pieces
    assert len(project.sketch.strokes) > 1
    assert after.n_strokes == 1 and bool(after.closed[0])
    last = after.n_frames - 1
    # the head keeps its shape (the rigid span), the rest deforms as before
    head_b, head_a = in_head(before.stroke(0)), in_head(after.stroke(0))
    res_b = procrustes_residual(before.stroke(0)[head_b], before.stroke(0, last)[head_b])
    res_a = procrustes_residual(after.stroke(0)[head_a], after.stroke(0, last)[head_a])
    assert res_a < 0.5 * res_b
    far = lambda g: np.linalg.norm(g.stroke(0) - [150, 20], axis=1) > 60  # noqa: E731
    body_b = before.stroke(0, last)[far(before)] - before.stroke(0)[far(before)]
    body_a = after.stroke(0, last)[far(after)] - after.stroke(0)[far(after)]
    assert np.abs(body_b).max() > 5.0  # the body really moves
    # compare the body's motion point for point where both have the same rest point
    rest_b, rest_a = before.stroke(0)[far(before)], after.stroke(0)[far(after)]
    common = [(i, j) for i, p in enumerate(rest_b)
              for j in np.flatnonzero(np.all(np.abs(rest_a - p) < 1e-9, axis=1))[:1]]
    assert len(common) >= 8
    diff = max(np.linalg.norm(body_b[i] - body_a[j]) for i, j in common)
    assert diff < 0.15 * np.abs(body_b).max()
    # the exported SVG: one path, one M (no gap), closed once (no doubled end)
    out = write_svg(after, tmp_path / "horse.svg", ExportOptions())
    root = ET.parse(out).getroot()
    paths = [e for e in root.iter() if e.tag.endswith("path")]
    assert len(paths) == 1
    d = paths[0].get("d")
    assert len(re.findall(r"[Mm]", d)) == 1 and d.rstrip().endswith(("z", "Z"))
    frames = [e.get("values") for e in root.iter() if e.tag.endswith("animate")]
    for values in frames:
        for frame_d in values.split(";"):
            assert len(re.findall(r"[Mm]", frame_d)) == 1
    # every consecutive point pair of the exported line is close: no jump at the cuts
    pts = after.stroke(0, last)
    steps = np.linalg.norm(np.diff(np.vstack([pts, pts[:1]]), axis=0), axis=1)
    rest_steps = np.linalg.norm(np.diff(np.vstack([after.stroke(0), after.stroke(0)[:1]]),
                                        axis=0), axis=1)
    assert steps.max() < 2.0 * rest_steps.max()


def test_split_stroke_do_undo_redo_and_the_project_file_keeps_the_pieces(tmp_path):
    project = Project(sketch=load_svg(horse_svg(tmp_path)))
    doc = Document(project)
    original = project.sketch.strokes[0]
    saved = project_to_dict(project)
    split = SplitStroke(original.id, (30.0, 90.0, 200.0))
    split.do(doc)
    ids = [s.id for s in project.sketch.strokes]
    assert ids == [original.id, *split.new_ids] and len(ids) == 3  # closed: 3 cuts, 3 pieces
    assert [s.continues for s in project.sketch.strokes] == [ids[2], ids[0], ids[1]]
    data = project_to_dict(project)
    assert data["version"] == 2
    loaded = project_from_dict(data).sketch.strokes
    assert [(s.id, s.continues, s.closed) for s in loaded] == [
        (s.id, s.continues, s.closed) for s in project.sketch.strokes]
    for a, b in zip(loaded, project.sketch.strokes, strict=True):
        assert np.abs(a.points - b.points).max() < 1e-4  # the file keeps 4 decimals
    for a, b in zip(loaded, loaded[1:] + loaded[:1], strict=True):
        assert np.array_equal(a.points[-1], b.points[0])  # still meeting exactly
    split.undo(doc)
    assert project.sketch.strokes == [original]
    split.do(doc)  # redo: the same ids
    assert [s.id for s in project.sketch.strokes] == ids
    # a version 1 file (no "continues") is read as it was: every stroke its own line
    saved["version"] = 1
    old = project_from_dict(saved)
    assert [s.continues for s in old.sketch.strokes] == [None]
    # a continues that names no stroke is refused, naming the field
    data["sketch"]["strokes"][1]["continues"] = 99
    with pytest.raises(Exception, match=r"sketch\.strokes\[1\]\.continues"):
        project_from_dict(data)


def test_cut_polyline_and_chains():
    line = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
    a, b, c = cut_polyline(line, False, [5.0, 15.0])
    assert np.array_equal(a, [[0, 0], [5, 0]]) and np.array_equal(b, [[5, 0], [10, 0], [10, 5]])
    assert np.array_equal(c, [[10, 5], [10, 10]])
    sq = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]])
    p, q = cut_polyline(sq, True, [5.0, 25.0])
    assert np.array_equal(p, [[5, 0], [10, 0], [10, 10], [5, 10]])
    assert np.array_equal(q, [[5, 10], [0, 10], [0, 0], [5, 0]])
    assert chains([-1, 0, 1]) == [([0, 1, 2], False)]
    assert chains([2, 0, 1]) == [([0, 1, 2], True)]
    assert chains([-1, 7, 0, 0]) == [([0, 2], False), ([1], False), ([3], False)]
    with pytest.raises(ValueError):
        cut_polyline(line, False, [0.0])


def test_erasing_a_piece_unlinks_the_next_and_undo_links_it_again(tmp_path):
    from livesketch.core.commands import EraseStrokes

    project = Project(sketch=load_svg(horse_svg(tmp_path)))
    doc = Document(project)
    split = SplitStroke(project.sketch.strokes[0].id, (30.0, 90.0))
    split.do(doc)
    before = [s.continues for s in project.sketch.strokes]
    first, second = [s.id for s in project.sketch.strokes]
    erase = EraseStrokes((second,))
    erase.do(doc)
    assert project.sketch.stroke(first).continues is None  # it continued the erased piece
    assert project_from_dict(project_to_dict(project)).sketch.strokes[0].continues is None
    erase.undo(doc)
    assert [s.continues for s in project.sketch.strokes] == before


def test_decoration_on_the_head_keeps_only_the_head_still(horse_pane):
    pane, _, project = horse_pane
    pane.tools.set_tool(DECORATION)
    pane.tools.set_brush_px(6.0)
    drag_path(pane, head_brush_path())
    sk = project.sketch
    deco = [s for s in sk.strokes if s.role == "decoration"]
    assert deco and all(in_head(s.points).all() for s in deco)
    g = deform(sk)
    assert g.n_strokes == 1
    last = g.n_frames - 1
    for piece in deco:  # its points inside the span (its ends are the cuts): at rest
        rows = [np.flatnonzero(np.all(g.stroke(0) == p, axis=1))[0] for p in piece.points[1:-1]]
        assert np.array_equal(g.stroke(0, last)[rows], piece.points[1:-1])
    assert np.abs(g.stroke(0, last) - g.stroke(0)).max() > 5.0  # the body moves


def test_the_layer_brush_moves_only_the_leg_and_the_leg_turns_with_the_body(horse_pane):
    from livesketch.core.commands import AddLayer
    from livesketch.ui.sketch_tools import LAYER

    pane, panel, project = horse_pane
    AddLayer(name="front leg").do(pane.document)
    panel.layer_id = project.sketch.layers[-1].id
    pane.tools.set_tool(LAYER)
    pane.tools.set_brush_px(10.0)
    scrub = [(x, y) for k, y in enumerate(np.arange(80, 114, 3.0))
             for x in ((116, 136) if k % 2 == 0 else (136, 116))]
    drag_path(pane, scrub)
    sk = project.sketch
    leg = [s for s in sk.strokes if s.layer_id == panel.layer_id]
    assert leg and all((s.points[:, 0] > 110).all() and (s.points[:, 1] > 60).all()
                       for s in leg)
    assert sum(len(s.points) for s in leg) < sum(len(s.points) for s in sk.strokes) / 2
    # no control point on the leg: its joints hold it, and a rigid turn of the body's
    # points turns it exactly with the body
    H = np.array([[20.0, 60.0], [40.0, 100.0], [90.0, 45.0], [150.0, 20.0]])
    a = 0.4
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    c = np.array([80.0, 60.0])
    T = np.stack([H, (H - c) @ R.T + c])
    s = sk.strokes
    g = deform_animation([x.points for x in s], H, T, layers=[x.layer_id for x in s],
                         widths=[x.width for x in s], closed=[x.closed for x in s],
                         continues=stroke_continues(sk), vertex_budget=1500)
    assert g.n_strokes == 1
    np.testing.assert_allclose(g.frames[1], (g.rest_points - c) @ R.T + c, atol=1e-8)
