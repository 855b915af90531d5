"""The main window's actions, menus, tool bar and keyboard shortcuts.

A mixin of :class:`~livesketch.ui.main_window.MainWindow`, kept apart so the window's
file stays readable: every command a user can give is listed here in one place.
"""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtGui import QAction, QKeySequence, QShortcut
from PySide6.QtWidgets import QStyle

from livesketch.ui.frame_marks import KEYFRAMES, LOST


class WindowActions:
    """Builds ``self.*_action``, the menus, the tool bar and the window shortcuts."""

    def _undo_step(self) -> None:
        # Says what was undone: the status bar may still describe the step itself
        # ("Deleted point 2. Undo brings it back.").
        text = self.undo_stack.undoText()
        self.undo_stack.undo()
        if text:
            self.status(f"Undone: {text}.")

    def _redo_step(self) -> None:
        text = self.undo_stack.redoText()
        self.undo_stack.redo()
        if text:
            self.status(f"Redone: {text}.")

    def _action(self, text: str, slot, shortcut=None, tip: str = "",
                icon: QStyle.StandardPixmap | None = None) -> QAction:
        action = QAction(text, self)
        if icon is not None:
            action.setIcon(self.style().standardIcon(icon))
        if shortcut is not None:
            action.setShortcut(QKeySequence(shortcut))
        if tip:
            action.setToolTip(tip)
            action.setStatusTip(tip)
        action.triggered.connect(lambda _checked=False: slot())
        return action

    def _build_actions(self) -> None:
        sp = QStyle.StandardPixmap
        p = self.projects
        self.new_action = self._action("&New Project…", p.new_project, QKeySequence.StandardKey.New,
                                       "Start from a video (and optionally a sketch)",
                                       sp.SP_FileIcon)
        self.open_action = self._action("&Open…", p.open_dialog, QKeySequence.StandardKey.Open,
                                        "Open a .livesketch project", sp.SP_DialogOpenButton)
        self.save_action = self._action("&Save", p.save, QKeySequence.StandardKey.Save,
                                        "Save the project", sp.SP_DialogSaveButton)
        self.save_as_action = self._action("Save &As…", p.save_as,
                                           QKeySequence.StandardKey.SaveAs)
        self.import_sketch_action = self._action("&Import Sketch…", p.import_sketch, None,
                                                 "Import an SVG drawing to animate")
        self.locate_video_action = self._action("&Locate Video…", p.locate_video)
        self.quit_action = self._action("&Quit", self.close, QKeySequence.StandardKey.Quit)
        # Own actions rather than the stack's: those put the whole step name on the
        # tool bar button; here it goes into the tooltip and the Edit menu's status tip.
        self.undo_action = self._action("&Undo", self._undo_step,
                                        QKeySequence.StandardKey.Undo, "Undo",
                                        sp.SP_ArrowBack)
        self.redo_action = self._action("&Redo", self._redo_step, "Ctrl+Shift+Z", "Redo",
                                        sp.SP_ArrowForward)
        self.redo_action.setShortcuts([QKeySequence("Ctrl+Shift+Z"), QKeySequence("Ctrl+Y")])
        w = self.workflow
        self.rename_action = self._action("Re&name Point…", self._rename_selected, "F2")
        self.delete_action = self._action("&Delete Point", w.delete_point,
                                          QKeySequence.StandardKey.Delete,
                                          "Delete the selected control point")
        self.delete_action.setShortcuts([QKeySequence.StandardKey.Delete,
                                         QKeySequence(Qt.Key.Key_Backspace)])
        self.track_all_action = self._action("&Track All Points", lambda: w.track(None),
                                             "Ctrl+T", "Follow every control point through "
                                             "the video", sp.SP_MediaPlay)
        self.track_one_action = self._action("Track &Selected Point", self._track_selected,
                                             "Ctrl+Shift+T", "Track only the selected point")
        self.cancel_track_action = self._action("&Cancel Tracking", w.cancel_tracking, None,
                                                "Stop tracking (finished tracks are kept)",
                                                sp.SP_BrowserStop)
        # Where to look next (the marks of the timeline's strip): After Effects' J / K
        # for keyframes; N for where the selected point is lost (not found for a while).
        any_point = "(any point, with none selected)"
        for name, text, kind, step, key, tip in (
                ("next_key", "Next &Keyframe", KEYFRAMES, 1, "K",
                 f"Go to the selected point's next keyframe {any_point}"),
                ("prev_key", "Previous Ke&yframe", KEYFRAMES, -1, "J",
                 f"Go to the selected point's previous keyframe {any_point}"),
                ("next_lost", "Next &Lost Stretch", LOST, 1, "N",
                 f"Go to where the selected point {any_point} is next not found for a "
                 "while: its place there is estimated, check it"),
                ("prev_lost", "Previous L&ost Stretch", LOST, -1, "Shift+N",
                 "Go back to the start of the previous stretch where the selected point "
                 f"{any_point} is not found")):
            setattr(self, f"{name}_action", self._action(
                text, lambda kind=kind, step=step: self.go_to_mark(kind, step),
                key, tip))
        self.map_points_action = self._action(
            "&Map Points", lambda: self.sketch_flow.map_points(), "Ctrl+M",
            "Place the tracked points on the drawing (matches the outlines)")
        self.flip_action = self._action(
            "&Flip Drawing", lambda: self.sketch_flow.flip_drawing(), None,
            "Mirror the drawing left to right; the points are mapped again")
        self.export_action = self._action("&Export Animation…", self.open_export_dialog,
                                          "Ctrl+E", "Save the animation as GIF, SVG, MP4, "
                                          "Lottie or PNG frames", sp.SP_DialogSaveButton)
        self.fit_action = self._action("&Fit to Window", self._fit_panes, "Ctrl+0",
                                       "Show the whole video and sketch")
        self.max_video_action = self._action("Maximise &Video Pane",
                                             lambda: self.maximise_pane(0), "Ctrl+1")
        self.max_sketch_action = self._action("Maximise S&ketch Pane",
                                              lambda: self.maximise_pane(1), "Ctrl+2")
        self.both_panes_action = self._action("Show &Both Panes",
                                              lambda: self.maximise_pane(None), "Ctrl+3")

    def _build_menus_and_toolbar(self) -> None:
        bar = self.menuBar()
        file_menu = bar.addMenu("&File")
        for a in (self.new_action, self.open_action):
            file_menu.addAction(a)
        self.recent_menu = file_menu.addMenu("Open &Recent")
        file_menu.addSeparator()
        for a in (self.save_action, self.save_as_action):
            file_menu.addAction(a)
        file_menu.addSeparator()
        file_menu.addAction(self.import_sketch_action)
        file_menu.addAction(self.locate_video_action)
        file_menu.addAction(self.export_action)
        file_menu.addSeparator()
        file_menu.addAction(self.quit_action)
        edit = bar.addMenu("&Edit")
        for a in (self.undo_action, self.redo_action):
            edit.addAction(a)
        edit.addSeparator()
        edit.addAction(self.rename_action)
        edit.addAction(self.delete_action)
        track = bar.addMenu("&Track")
        for a in (self.track_all_action, self.track_one_action, self.cancel_track_action,
                  None, self.prev_key_action, self.next_key_action, self.prev_lost_action,
                  self.next_lost_action):
            track.addSeparator() if a is None else track.addAction(a)
        sketch = bar.addMenu("&Sketch")
        sketch.addAction(self.import_sketch_action)
        sketch.addAction(self.map_points_action)
        sketch.addAction(self.flip_action)
        sketch.addAction(self.export_action)
        view = bar.addMenu("&View")
        for a in (self.fit_action, self.max_video_action, self.max_sketch_action,
                  self.both_panes_action):
            view.addAction(a)
        view.addSeparator()
        view.addAction(self.notes_panel.toggleViewAction())
        tools = self.addToolBar("Main")
        tools.setObjectName("main_toolbar")
        tools.setToolButtonStyle(Qt.ToolButtonStyle.ToolButtonTextBesideIcon)
        for a in (self.new_action, self.open_action, self.save_action, None, self.undo_action,
                  self.redo_action, None, self.track_all_action, self.track_one_action,
                  self.cancel_track_action, None, self.map_points_action, self.export_action,
                  None, self.fit_action):
            tools.addSeparator() if a is None else tools.addAction(a)
        self.rebuild_recent_menu()

    def _build_shortcuts(self) -> None:
        c = self.cursor

        def key(seq, slot) -> None:
            s = QShortcut(QKeySequence(seq), self)
            s.setContext(Qt.ShortcutContext.WindowShortcut)
            s.activated.connect(slot)

        key(Qt.Key.Key_Space, self.playback.toggle)
        key(Qt.Key.Key_Left, lambda: c.step(-1))
        key(Qt.Key.Key_Right, lambda: c.step(1))
        key(Qt.Key.Key_Home, lambda: c.set(0))
        key(Qt.Key.Key_End, lambda: c.set(c.n_frames - 1))
        key(Qt.Key.Key_Escape, self.escape)

