"""The export dialog: every format, options, first-frame preview, Cancel, bad paths."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image
from test_ui_sketch_support import example_window, map_points
from test_ui_sketch_tools import _fake_tracks

from livesketch.io.geometry_npz import load_npz
from livesketch.ui.export_dialog import FORMATS


@pytest.fixture
def mapped(qtbot, tmp_path):
    window, _dialogs = example_window(qtbot, tmp_path, track=False)
    _fake_tracks(window)
    map_points(qtbot, window)
    return window


def _dialog(qtbot, window):
    dialog = window.open_export_dialog()
    qtbot.waitUntil(lambda: dialog.geometry_ is not None, timeout=60_000)
    return dialog


def _choose(dialog, ending: str) -> None:
    endings = [dialog.format_combo.itemData(i) for i in range(dialog.format_combo.count())]
    dialog.format_combo.setCurrentIndex(endings.index(ending))


def _run(qtbot, dialog, path) -> None:
    dialog.path_edit.setText(str(path))
    dialog.export_button.click()
    qtbot.waitUntil(lambda: not dialog.task_running(), timeout=120_000)
    qtbot.waitUntil(lambda: dialog.written is not None or bool(dialog.error_message)
                    or "cancelled" in dialog.message.text(), timeout=5000)


def test_nothing_to_export_says_what_to_do(qtbot, tmp_path):
    window, _ = example_window(qtbot, tmp_path, track=False)
    dialog = window.open_export_dialog()
    assert not dialog.export_button.isEnabled()
    assert "Map Points" in dialog.message.text()


def test_every_format_is_written_with_its_options(qtbot, mapped, tmp_path):
    dialog = _dialog(qtbot, mapped)
    g = dialog.geometry_
    pixmap = dialog.preview_label.pixmap()
    assert not pixmap.isNull() and max(pixmap.width(), pixmap.height()) == 260
    assert [e for e, _ in FORMATS] == [".gif", ".svg", ".mp4", ".json", ".png", ".npz"]
    dialog.width_spin.setValue(120)
    dialog.fps_spin.setValue(12)
    out = tmp_path / "exports"
    for ending in (".gif", ".svg", ".json", ".npz", ".png", ".mp4"):
        _choose(dialog, ending)
        target = out / ("frames/" if ending == ".png" else f"anim{ending}")
        _run(qtbot, dialog, target)
        assert dialog.written is not None, dialog.error_message
        assert dialog.written.exists()
    with Image.open(out / "anim.gif") as im:
        assert im.size[0] == 120 and im.n_frames == g.n_frames // 2  # 24 fps -> 12 fps
    npz = load_npz(out / "anim.npz")
    assert np.allclose(npz.frames, g.frames[::2])  # every other frame at half the fps
    pngs = sorted((out / "frames").glob("*.png"))
    assert len(pngs) == g.n_frames // 2
    assert (out / "anim.mp4").stat().st_size > 1000
    assert "<svg" in (out / "anim.svg").read_text()[:400]
    # The choices are remembered for the next time the dialog opens.
    assert mapped.document.project.export.width == 120
    again = _dialog(qtbot, mapped)
    assert again.width_spin.value() == 120 and again.ending() == ".mp4"


def test_transparent_background_and_loop_count(qtbot, mapped, tmp_path):
    dialog = _dialog(qtbot, mapped)
    _choose(dialog, ".gif")
    dialog.width_spin.setValue(80)
    dialog.transparent_box.setChecked(True)
    dialog.loop_spin.setValue(2)
    assert dialog.options().transparent and dialog.options().loop == 2
    _run(qtbot, dialog, tmp_path / "clear.gif")
    with Image.open(tmp_path / "clear.gif") as im:
        assert "transparency" in im.info
    _choose(dialog, ".mp4")
    assert not dialog.transparent_box.isEnabled() and not dialog.transparent_box.isChecked()
    assert not dialog.loop_spin.isEnabled() and not dialog.precision_spin.isEnabled()


def test_cancel_leaves_no_file(qtbot, mapped, tmp_path):
    dialog = _dialog(qtbot, mapped)
    _choose(dialog, ".gif")
    dialog.width_spin.setValue(1500)  # slow enough to be cancelled half way
    dialog.path_edit.setText(str(tmp_path / "big.gif"))
    dialog.export_button.click()
    assert dialog.cancel_button.isVisibleTo(dialog)
    dialog.cancel_button.click()
    qtbot.waitUntil(lambda: not dialog.task_running(), timeout=60_000)
    qtbot.waitUntil(lambda: "cancelled" in dialog.message.text(), timeout=5000)
    assert dialog.written is None and not dialog.open_folder_button.isVisibleTo(dialog)
    assert list(tmp_path.glob("big*")) == []
    assert dialog.export_button.isEnabled()


def test_a_path_that_cannot_be_written_is_a_clear_message(qtbot, mapped, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    dialog = _dialog(qtbot, mapped)
    _choose(dialog, ".gif")
    dialog.path_edit.setText(str(blocker / "out.gif"))
    dialog.export_button.click()
    assert "Cannot make the folder" in dialog.message.text()
    assert not dialog.task_running() and blocker.read_text() == "not a folder"
    _choose(dialog, ".gif")
    _run(qtbot, dialog, tmp_path / "out.webp")
    assert dialog.written is None and "did not work" in dialog.message.text()
    assert ".gif" in dialog.error_message  # the writer lists the endings it knows
    assert not (tmp_path / "out.webp").exists()
