"""Bad input and interruptions: a clear ExportError or Cancelled, and never a partial file."""

from __future__ import annotations

import errno
import threading

import numpy as np
import pytest
from browser.synthetic import two_strokes

from livesketch.core.animation import AnimationGeometry
from livesketch.core.errors import Cancelled, ExportError
from livesketch.io.writers import SUPPORTED_ENDINGS, ExportOptions, common, write_animation


@pytest.fixture(autouse=True)
def _full_qt_app(qapp):
    """Render inside pytest-qt's QApplication: a bare QGuiApplication made by the renderer
    would stay for the whole session and break the widget tests that run later."""
    return qapp


ENDINGS = [".svg", ".json", ".gif", ".mp4", "_%02d.png"]


def _out(folder, ending):
    return folder / f"out{ending}"


def test_unknown_ending_lists_the_supported_ones(tmp_path):
    with pytest.raises(ExportError) as err:
        write_animation(two_strokes(), tmp_path / "out.avi")
    msg = str(err.value)
    assert ".avi" in msg
    for ending in SUPPORTED_ENDINGS:
        assert ending in msg
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("ending", ENDINGS)
def test_missing_folder_says_so(tmp_path, ending):
    target = tmp_path / "no" / "such" / f"out{ending}"
    with pytest.raises(ExportError, match="does not exist"):
        write_animation(two_strokes(n_frames=2), target)
    assert list(tmp_path.iterdir()) == []


def test_a_file_in_place_of_the_folder_says_so(tmp_path):
    (tmp_path / "notes.txt").write_text("x")
    with pytest.raises(ExportError, match="is a file, not a folder"):
        write_animation(two_strokes(n_frames=2), tmp_path / "notes.txt" / "out.gif")


class _FullDisk:
    """A file object whose writes fail the way a full disk fails."""

    def __init__(self, path):
        self._fh = open(path, "wb")  # the temporary file exists, as on a real disk
        self.written = 0

    def write(self, data):
        if self.written + len(data) > 64:
            raise OSError(errno.ENOSPC, "No space left on device")
        self.written += len(data)
        return self._fh.write(data)

    def __getattr__(self, name):
        return getattr(self._fh, name)


@pytest.mark.parametrize("ending", [".svg", ".json", ".gif", "_%02d.png"])
def test_full_disk_leaves_nothing_and_says_why(tmp_path, monkeypatch, ending):
    monkeypatch.setattr(common, "open_output", _FullDisk)
    with pytest.raises(ExportError, match="disk is full") as err:
        write_animation(two_strokes(n_frames=3), _out(tmp_path, ending))
    assert "nothing was written" in str(err.value)
    assert list(tmp_path.iterdir()) == []


def test_full_disk_during_mp4_encoding_leaves_nothing(tmp_path, monkeypatch):
    from livesketch.io.writers import mp4

    def stops_on_a_full_disk(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(mp4.subprocess, "Popen", stops_on_a_full_disk)
    with pytest.raises(ExportError, match="disk is full"):
        write_animation(two_strokes(n_frames=3), tmp_path / "out.mp4")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("ending", ENDINGS)
def test_cancel_by_event_mid_export_leaves_nothing(tmp_path, ending):
    stop = threading.Event()

    def progress(done, total):
        if done == 2:
            stop.set()  # the user presses Cancel while frame 3 is due

    with pytest.raises(Cancelled, match="nothing was written"):
        write_animation(two_strokes(n_frames=6), _out(tmp_path, ending), progress=progress,
                        cancel=stop)
    assert list(tmp_path.iterdir()) == []


def test_cancel_by_callable_and_into_a_new_folder(tmp_path):
    with pytest.raises(Cancelled):
        write_animation(two_strokes(n_frames=4), str(tmp_path / "frames") + "/",
                        cancel=lambda: True)
    assert list(tmp_path.iterdir()) == []  # the folder made for the frames is gone too


def test_cancel_leaves_an_existing_file_untouched(tmp_path):
    target = tmp_path / "keep.gif"
    target.write_bytes(b"old animation")
    with pytest.raises(Cancelled):
        write_animation(two_strokes(n_frames=4), target, cancel=lambda: True)
    assert target.read_bytes() == b"old animation"
    assert [p.name for p in tmp_path.iterdir()] == ["keep.gif"]


def test_zero_frames_is_a_clear_error(tmp_path):
    g = two_strokes()
    g.frames = np.zeros((0, len(g.rest_points), 2))
    with pytest.raises(ExportError, match="no frames"):
        write_animation(g, tmp_path / "a.svg")
    assert list(tmp_path.iterdir()) == []


def test_empty_drawing_is_a_clear_error(tmp_path):
    g = AnimationGeometry(rest_points=np.zeros((0, 2)), stroke_offsets=np.array([0]),
                          frames=np.zeros((5, 0, 2)), fps=24.0, width=100, height=100)
    for ending in (".svg", ".gif"):
        with pytest.raises(ExportError, match="drawing is empty"):
            write_animation(g, tmp_path / f"a{ending}")
    assert list(tmp_path.iterdir()) == []


def test_non_finite_points_name_the_frame(tmp_path):
    g = two_strokes()
    g.frames[3, 5, 0] = np.nan
    with pytest.raises(ExportError, match="frame 3 has coordinates that are not numbers"):
        write_animation(g, tmp_path / "a.json")


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (ExportOptions(speed=0), "speed must be a positive number"),
        (ExportOptions(scale=2, width=100), "either an output scale or an output width"),
        (ExportOptions(width=0), "output width"),
        (ExportOptions(fps=-1), "frame rate"),
        (ExportOptions(background="blurple"), "background: 'blurple' is not a colour"),
        (ExportOptions(start=5, stop=3), "frame range 5:3"),
        (ExportOptions(stop=99), "frame range 0:99 is not inside the animation's frames 0:8"),
        (ExportOptions(loop=-1), "loop count"),
        (ExportOptions(precision=0), "precision"),
    ],
)
def test_bad_options_say_which(tmp_path, options, message):
    with pytest.raises(ExportError, match=message):
        write_animation(two_strokes(), tmp_path / "a.svg", options=options)
    assert list(tmp_path.iterdir()) == []


def test_transparent_mp4_is_refused_with_alternatives(tmp_path):
    with pytest.raises(ExportError, match="cannot be transparent.*gif"):
        write_animation(two_strokes(), tmp_path / "a.mp4",
                        options=ExportOptions(background="transparent"))
    assert list(tmp_path.iterdir()) == []


def test_one_png_for_many_frames_explains_how_to_ask(tmp_path):
    with pytest.raises(ExportError, match="OUT/.*frame_%04d.png"):
        write_animation(two_strokes(), tmp_path / "a.png")
