"""The window warns when a point is clicked on a smooth patch of the video."""

from __future__ import annotations

import cv2
from test_tracking_trackability import FLAT, TEXTURED, frame
from test_ui_support import click, make_window, new_project


def test_a_click_on_an_even_patch_is_warned_and_a_click_on_texture_is_not(qtbot, tmp_path):
    folder = tmp_path / "clip"
    folder.mkdir()
    for t in range(4):
        cv2.imwrite(str(folder / f"frame{t:03d}.png"), frame(t)[..., ::-1])
    window, _ = make_window(qtbot, tmp_path)
    new_project(qtbot, window, folder)
    pane = window.video_pane
    motion = window.document.project.motions[0]

    click(pane, *TEXTURED)
    message = window.statusBar().currentMessage()
    assert message == "Added point 1 on frame 1. Add more, then Track."

    click(pane, *FLAT)
    message = window.statusBar().currentMessage()
    assert message.startswith("Added point 2 on frame 1. Point 2 sits on a smooth, even patch")
    assert len(motion.points) == 2  # warned, and placed all the same


def test_finished_tracking_names_the_points_that_cross_and_the_first_frame(qtbot, tmp_path):
    import numpy as np

    from livesketch.core.commands import SetTrack
    from livesketch.core.model import Track
    from livesketch.ui.tracking_runner import TRACK

    folder = tmp_path / "clip"
    folder.mkdir()
    n = 6
    for t in range(n):
        cv2.imwrite(str(folder / f"frame{t:03d}.png"), frame(t)[..., ::-1])
    window, _ = make_window(qtbot, tmp_path)
    new_project(qtbot, window, folder)
    pane = window.video_pane
    motion = window.document.project.motions[0]
    for x, y in [(40.0, 40.0), (80.0, 40.0), (60.0, 80.0), (120.0, 80.0)]:
        click(pane, x, y)
    # Point 3 moves up through the segment 1-2 (y = 40) between frames 4 and 5: triangle
    # 1-2-3 turns over on frame 5 (frame 6 counted from 1); triangle 2-4-3 does not.
    t = np.arange(n)[:, None]
    paths = {0: [40.0, 40.0] + 0 * t, 1: [80.0, 40.0] + 0 * t,
             2: np.column_stack([np.full(n, 60.0), 80.0 - 9.0 * np.arange(n)]),
             3: [120.0, 80.0] + 0 * t}
    workflow = window.workflow

    def finish(tracks):
        workflow.track_job, workflow.track_text = 99, "Track all points"
        for pid, pos in tracks.items():
            command = SetTrack(pid, Track(np.asarray(pos, float), np.ones(n, bool)),
                               motion_id=motion.id)
            command.do(window.document)
            workflow.applied.append(command)
        window.runner.job_finished.emit(TRACK, 99, "done", "")
        return window.statusBar().currentMessage()

    message = finish(paths)
    assert message == ("Tracking finished. Control points 1, 2, 3 cross over each other on "
                       "1 of 6 frames (from frame 6); the drawing folds there: check those "
                       "tracks and drag the points back where they drift.")
    # The Notes list keeps it, with its points and first frame (a click goes there).
    (note,) = window.notes_panel.notes()
    assert note.text == message.removeprefix("Tracking finished. ")
    assert note.point_ids == (0, 1, 2) and note.frame == 5

    paths[2] = np.column_stack([np.full(n, 60.0), 80.0 - 4.0 * np.arange(n)])  # stays below
    message = finish(paths)
    assert message == "Tracking finished. Scrub the timeline; drag a point that drifts."
    assert window.notes_panel.notes() == []  # tracked again without crossing


def _clip_folder(tmp_path, n=3):
    folder = tmp_path / "clip"
    folder.mkdir()
    for t in range(n):
        cv2.imwrite(str(folder / f"frame{t:03d}.png"), frame(t)[..., ::-1])
    return folder


def test_new_project_says_a_bad_video_before_asking_for_the_sketch(qtbot, tmp_path):
    from test_ui_support import wait_idle

    bad = tmp_path / "broken.mp4"
    bad.write_bytes(b"not a video at all")
    window, dialogs = make_window(qtbot, tmp_path)
    dialogs.answer(file=bad)
    window.projects.new_project()
    wait_idle(qtbot, window)
    kinds = [s.kind for s in dialogs.shown]
    assert kinds == ["open_file", "error"]  # no sketch chooser after a failed video
    assert window.video is None


def test_new_project_asks_for_the_sketch_after_the_video_and_keeps_a_bad_one_out(
        qtbot, tmp_path):
    from test_ui_support import wait_idle

    folder = _clip_folder(tmp_path)
    not_svg = tmp_path / "drawing.svg"
    not_svg.write_text("this is not an SVG")
    window, dialogs = make_window(qtbot, tmp_path)
    dialogs.answer(file=folder).answer(file=not_svg)
    window.projects.new_project()
    wait_idle(qtbot, window)
    assert [s.kind for s in dialogs.shown] == ["open_file", "open_file", "error"]
    assert "Import Sketch" in dialogs.errors()[0].message
    assert window.video is not None  # the project was made with the video ...
    assert window.document.project.sketch.strokes == []  # ... and no drawing


def test_deleting_a_point_says_so_in_the_status_bar(qtbot, tmp_path):
    folder = _clip_folder(tmp_path)
    window, _ = make_window(qtbot, tmp_path)
    new_project(qtbot, window, folder)
    click(window.video_pane, *TEXTURED)
    assert window.statusBar().currentMessage().startswith("Added point 1")
    window.workflow.delete_point()  # the selected point: the one just added
    assert window.document.project.motions[0].points == []
    assert window.statusBar().currentMessage() == "Deleted point 1. Undo brings it back."


def test_point_digits_take_the_colour_that_contrasts_more():
    from livesketch.ui.point_display import label_color

    assert label_color("#bfef45") == "#000000"  # point 8's light lime: white was unreadable
    assert label_color("#ffffff") == "#000000"
    assert label_color("#000075") == "#ffffff"
    assert label_color("#000000") == "#ffffff"
    # Either side of the crossing luminance 0.179 (grey 118 has 0.181, grey 117 0.178).
    assert label_color("#767676") == "#000000"
    assert label_color("#757575") == "#ffffff"


def test_a_project_opened_without_its_video_draws_no_trails(qtbot, tmp_path):
    import shutil

    import numpy as np
    from test_ui_support import wait_idle

    from livesketch.core.commands import SetTrack
    from livesketch.core.model import Track

    folder = _clip_folder(tmp_path, n=4)
    window, dialogs = make_window(qtbot, tmp_path)
    new_project(qtbot, window, folder)
    click(window.video_pane, *TEXTURED)
    motion = window.document.project.motions[0]
    line = np.column_stack([np.linspace(20, 140, 4), np.full(4, 20.0)])
    window.undo.push(SetTrack(0, Track(line, np.ones(4, bool)), motion_id=motion.id))
    path = tmp_path / "work.livesketch"
    dialogs.answer(file=path)
    window.save_action.trigger()
    wait_idle(qtbot, window)
    shutil.move(str(folder), tmp_path / "gone")
    dialogs.answer(choice="Open without the video")
    window.projects.open_project(path, ask_to_save=False)
    wait_idle(qtbot, window)
    assert window.video is None and window.document.project.motions[0].points[0].track
    shot = window.video_pane.grab().toImage()
    shot.save(str(tmp_path / "pane.png"))
    hsv = cv2.cvtColor(cv2.imread(str(tmp_path / "pane.png")), cv2.COLOR_BGR2HSV)
    colourful = (hsv[..., 1] > 80) & (hsv[..., 2] > 60)  # the pane is grey, its text too
    assert colourful.sum() == 0  # neither a trail nor a point, only the "no video" text


def test_the_selected_point_is_named_once(qtbot, tmp_path):
    folder = _clip_folder(tmp_path)
    window, dialogs = make_window(qtbot, tmp_path)
    new_project(qtbot, window, folder)
    pane = window.video_pane
    click(pane, *TEXTURED)
    assert pane.hint_text().startswith("Point 1 selected: drag to move")
    dialogs.answer(text="nose")
    window.workflow.rename_point(0)
    assert pane.hint_text().startswith("Point 1 “nose” selected: drag to move")



def test_undo_and_redo_say_what_they_did(qtbot, tmp_path):
    folder = _clip_folder(tmp_path)
    window, _ = make_window(qtbot, tmp_path)
    new_project(qtbot, window, folder)
    click(window.video_pane, *TEXTURED)
    window.workflow.delete_point()
    window.undo_action.trigger()
    assert window.statusBar().currentMessage() == "Undone: Delete point 1."
    assert len(window.document.project.motions[0].points) == 1
    window.redo_action.trigger()
    assert window.statusBar().currentMessage() == "Redone: Delete point 1."
