"""After Track All the Notes list says where points were not found for a while, the
status bar points there, and a click on a note shows the point on that frame; a drag
that finds the point again takes its note away, and an undo brings it back."""

from __future__ import annotations

import numpy as np
from test_ui_support import make_window, track_covered_clip, wait_idle

from livesketch.tracking.lost import hidden_stretches


def test_track_all_lists_the_covered_point_and_a_drag_updates_the_list(qtbot, tmp_path):
    window, dialogs = make_window(qtbot, tmp_path)
    sc = track_covered_clip(qtbot, window, tmp_path)  # point 0 covered on frames 15-24
    assert dialogs.errors() == []
    motion = window.document.project.motions[0]
    hidden = {p.id: hidden_stretches(p.track.visible, 5) for p in motion.points}
    every = window.notes_panel.notes()
    notes = [n for n in every if "was not found" in n.text]
    folds = [n for n in every if n not in notes]  # where tracks cross, first
    assert every == folds + notes and len(folds) <= 1
    assert [n.point_ids for n in notes] == [(pid,) for pid in sorted(
        (pid for pid in hidden if hidden[pid]),
        key=lambda pid: -max(b - a for a, b in hidden[pid]))]
    covered = next(n for n in notes if n.point_ids == (0,))
    a, b = max(hidden[0], key=lambda r: r[1] - r[0])
    assert 15 <= a and b <= 25  # within the bar's pass
    assert covered.frame == (a + b - 1) // 2
    assert covered.text.startswith(f"Control point 1 was not found on frames {a + 1} to "
                                   f"{b}")
    n = len(notes)
    # The status bar names the crossing if there is one, else says where to look.
    assert window.statusBar().currentMessage() == "Tracking finished. " + (
        folds[0].text if folds else f"{n} point{'s were' if n > 1 else ' was'} not found "
        "on some frames: the Notes (the button below) say where to look.")
    # A click on the note shows the point on its frame.
    window.notes_panel.chosen.emit(covered)
    assert window.cursor.frame == covered.frame
    # The user drags it where it is on every frame of the stretch: found again there,
    # its note goes.
    for t in range(a, b):
        window.workflow.move_point(0, t, *map(float, sc.tracks[t, 0]))
        wait_idle(qtbot, window)
    assert not np.any(~motion.points[0].track.visible[a:b])
    assert all(n.point_ids != (0,) for n in window.notes_panel.notes()
               if "was not found" in n.text)

    # Undoing the drags brings the lost stretch, and its note, back.
    def noted():
        return any(n.point_ids == (0,) for n in window.notes_panel.notes()
                   if "was not found" in n.text)

    while window.undo_stack.canUndo() and not noted():
        window.undo_stack.undo()
    assert noted() and window.undo_stack.canUndo()  # before Track All itself is undone
