"""The export dialog and the canvas on real drawings (issue 16, item 6)."""

from __future__ import annotations

import pytest
import shiboken6
from conftest import shared_data_or_skip
from PIL import Image
from PySide6.QtWidgets import QDoubleSpinBox, QLabel
from test_ui_mapping_support import open_saved, swan_project, write_swan_clip
from test_ui_sketch_support import drag_path, map_points
from test_ui_support import wait_idle

from livesketch.ui.sketch_tools import DRAW


@pytest.fixture
def cat(qtbot, tmp_path):
    """A mapped project whose drawing is the 72-unit OpenMoji cat."""
    svg = shared_data_or_skip("sketches", "openmoji", "1F408_cat.svg")
    window, _loaded = open_saved(qtbot, tmp_path, swan_project(write_swan_clip(tmp_path / "c")))
    window.projects.import_sketch(str(svg))
    wait_idle(qtbot, window)  # the import runs in the background
    map_points(qtbot, window)
    assert window.sketch_flow.engine.ready, window.sketch_flow.engine.message
    return window


def _dialog(qtbot, window):
    dialog = window.open_export_dialog()
    qtbot.waitUntil(lambda: dialog.geometry_ is not None, timeout=60_000)
    return dialog


def _export(qtbot, dialog, path):
    dialog.path_edit.setText(str(path))
    dialog.confirmed_path = str(path)
    dialog.export_button.click()
    qtbot.waitUntil(lambda: dialog.written is not None or bool(dialog.error_message),
                    timeout=120_000)
    assert dialog.written is not None, dialog.error_message
    return Image.open(dialog.written)


def test_the_export_dialog_goes_with_its_project(qtbot, cat, tmp_path):
    dialog = _dialog(qtbot, cat)
    assert dialog.isVisible()
    cat.undo_stack.setClean()
    cat.projects.new_project(str(tmp_path / "c"))
    qtbot.waitUntil(lambda: not cat.document.project.sketch.strokes)
    # It stayed open with the old drawing and exported that; now it goes with it.
    assert not shiboken6.isValid(dialog) or not dialog.isVisible()
    assert cat.export_dialog is None


def test_the_width_defaults_to_512_px_on_the_long_side_and_is_shown(qtbot, cat, tmp_path):
    assert cat.document.project.export.width == 0  # the project chose no width
    dialog = _dialog(qtbot, cat)
    g = dialog.geometry_
    w, h = dialog.output_size()
    assert max(w, h) == 512  # "as drawn" made a 76 px GIF
    assert dialog.width_spin.value() == w
    assert dialog.size_label.text() == f"→ {w} x {h} px"
    assert abs(w / h - g.width / g.height) < 0.01
    image = _export(qtbot, dialog, tmp_path / "cat.gif")
    assert image.size == (w, h)


def test_one_speed_the_motion_panels(qtbot, cat, tmp_path):
    area = cat.sketch_area
    area.adjust_widgets["speed"].setValue(2.0)
    area.commit_adjust()
    dialog = _dialog(qtbot, cat)
    # No second speed to multiply the first: the row says whose speed the export plays.
    speeds = [w for w in dialog.findChildren(QDoubleSpinBox) if w.maximum() == 8.0]
    assert speeds == []
    field = dialog.layout().itemAt(0).layout().itemAt(0).layout().labelForField(
        dialog.speed_label)
    assert isinstance(field, QLabel) and field.text() == "Speed"
    assert dialog.speed_label.text().startswith("2×") and "Motion panel" in \
        dialog.speed_label.text()
    assert dialog.options().speed == 1.0


def test_a_drawing_pushed_off_its_canvas_is_said_shown_and_can_be_kept(qtbot, cat, tmp_path):
    area = cat.sketch_area
    area.adjust_widgets["scale"].setValue(1.5)
    area.adjust_widgets["offset_x"].setValue(30.0)  # the head goes past the right edge
    area.commit_adjust()
    dialog = _dialog(qtbot, cat)
    text = dialog.message.text()
    assert "moves beyond its 72 x 72 canvas" in text, text
    assert dialog.grow_box.isVisible() and dialog.grow_box.isChecked()
    grown = dialog.geometry_
    assert grown.width > 72
    pixmap = dialog.preview_label.pixmap()
    assert abs(pixmap.width() / pixmap.height() - grown.width / grown.height) < 0.02
    # The drawing's own (square) canvas, what an artist who set it up expects.
    dialog.grow_box.setChecked(False)
    assert (dialog.geometry_.width, dialog.geometry_.height) == (72, 72)
    pixmap = dialog.preview_label.pixmap()
    assert pixmap.width() == pixmap.height()
    image = _export(qtbot, dialog, tmp_path / "square.gif")
    assert image.size[0] == image.size[1] == dialog.output_size()[0]


def test_a_stroke_drawn_past_the_canvas_is_said(qtbot, cat):
    area = cat.sketch_area
    area.set_tool(DRAW)
    drag_path(cat.sketch_pane, [(60.0, 30.0), (70.0, 30.0), (80.0, 30.0), (90.0, 30.0)])
    assert len(cat.document.project.sketch.strokes) > 1
    assert "past the canvas (72 x 72" in cat.statusBar().currentMessage()


def test_on_a_small_screen_the_panel_gives_way_to_the_drawing(qtbot, cat):
    area, pane = cat.sketch_area, cat.sketch_pane
    cat.resize(1024, 640)
    qtbot.waitUntil(lambda: not area.panel_scroll.isVisible())
    assert pane.width() >= 400  # 160 px with the panel beside it
    area.panel_button.click()  # the user can still open it
    assert area.panel_scroll.isVisible()
    area.panel_button.click()
    cat.resize(1440, 900)
    qtbot.waitUntil(area.panel_scroll.isVisible)
    assert area.panel_button.isChecked()
