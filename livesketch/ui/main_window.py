"""The main window: video pane and sketch pane side by side over a shared timeline.

The window holds the current :class:`~livesketch.core.document.Document`, one undo stack,
the tracking runner and the view state (current frame, selection, layout). It shows the
model and never owns it: edits go through the undo stack, redraws follow change events.
"""

from __future__ import annotations

import sys
from pathlib import Path

from PySide6.QtCore import QSettings, QStandardPaths, Qt, QTimer, Signal
from PySide6.QtGui import QUndoStack
from PySide6.QtWidgets import (
    QHBoxLayout,
    QLabel,
    QMainWindow,
    QProgressBar,
    QPushButton,
    QSplitter,
    QToolButton,
    QVBoxLayout,
    QWidget,
)

from livesketch.core.document import Document
from livesketch.tracking.lost import LOST_FRAMES
from livesketch.ui import autosave
from livesketch.ui.dialogs import Dialogs
from livesketch.ui.frame_marks import KEYFRAMES, frame_marks, lost_from, next_mark
from livesketch.ui.hint_bar import with_hint_bar
from livesketch.ui.notes import MAPPING, NotesPanel, notes_button
from livesketch.ui.projects import ProjectActions
from livesketch.ui.sketch_panel import SketchArea
from livesketch.ui.sketch_workflow import SketchWorkflow
from livesketch.ui.tasks import BackgroundTask
from livesketch.ui.timeline import FrameCursor, Playback, Timeline
from livesketch.ui.tracking_runner import TrackingRunner
from livesketch.ui.undo import UndoController
from livesketch.ui.video_pane import VideoPane
from livesketch.ui.window_actions import WindowActions
from livesketch.ui.workflow import PointWorkflow

APP_NAME = "Live Sketch"
NOTES_HEIGHT = 110  # px: the Notes list's height when it opens by itself
NOTES_OPEN_MIN_H = 720  # px: a shorter window keeps its height for the panes
AUTOSAVE_MS = 60_000


def app_settings() -> QSettings:
    """The app's settings (an ini file in the user's config folder)."""
    return QSettings(QSettings.Format.IniFormat, QSettings.Scope.UserScope, "LiveSketch",
                     "livesketch")


def default_autosave_dir() -> Path:
    location = QStandardPaths.writableLocation(QStandardPaths.StandardLocation.AppDataLocation)
    return Path(location or Path.home() / ".livesketch") / "autosave"


class MainWindow(WindowActions, QMainWindow):
    """Live Sketch's window.

    Parameters
    ----------
    document : Document
        The project to show first.
    video : VideoSource, optional
        Its opened video.
    settings : QSettings, optional
        Where layout, geometry and recent files live (tests pass a temporary one).
    dialogs : Dialogs, optional
        The dialog hook (tests answer dialogs through it).
    autosave_dir : Path, optional
        Where unsaved projects autosave.
    """

    document_installed = Signal()
    saved = Signal(str)

    def __init__(self, document: Document | None = None, video=None,
                 settings: QSettings | None = None, dialogs: Dialogs | None = None,
                 autosave_dir: Path | None = None, runner: TrackingRunner | None = None) -> None:
        super().__init__()
        self.settings = settings if settings is not None else app_settings()
        self.dialogs = dialogs if dialogs is not None else Dialogs()
        self.autosave_dir = autosave_dir if autosave_dir is not None else default_autosave_dir()
        self.document = document if document is not None else Document()
        self.video = None
        self._busy_count = 0
        self._tasks: list[BackgroundTask] = []

        self.undo_stack = QUndoStack(self)
        self.undo = UndoController(self.document, self.undo_stack,
                                   lambda m: self.error("That edit is not possible", m))
        self.runner = runner if runner is not None else TrackingRunner()
        self.cursor = FrameCursor()
        self.playback = Playback(self.cursor)
        self.workflow = PointWorkflow(self, self.runner)
        self.projects = ProjectActions(self)

        self.video_pane = VideoPane(self.document, self.cursor, self.workflow)
        self.sketch_flow = SketchWorkflow(self)
        self.sketch_area = SketchArea(self, self.sketch_flow)
        self.sketch_pane = self.sketch_area.pane
        self.export_dialog = None
        self.splitter = QSplitter(Qt.Orientation.Horizontal)
        self.maximise_buttons: list[QToolButton] = []
        self.splitter.addWidget(self._titled(with_hint_bar(self.video_pane),
                                             "Video: track the motion", 0))
        self.splitter.addWidget(self._titled(self.sketch_area,
                                            "Sketch: map, tune and preview", 1))
        self.splitter.setChildrenCollapsible(True)
        self.timeline = Timeline(self.cursor, self.playback)
        central = QWidget()
        column = QVBoxLayout(central)
        column.setContentsMargins(0, 0, 0, 0)
        column.setSpacing(0)
        column.addWidget(self.splitter, 1)
        column.addWidget(self.timeline)
        self.setCentralWidget(central)
        self.notes_panel = NotesPanel(self)
        self.addDockWidget(Qt.DockWidgetArea.BottomDockWidgetArea, self.notes_panel)
        self.notes_panel.hide()
        self._notes_opened_for: list = []
        self.setAcceptDrops(True)
        self.setMinimumSize(720, 460)

        self._build_status_bar()
        self._build_actions()
        self._build_menus_and_toolbar()
        self._build_shortcuts()
        self._connect()

        self.autosave_timer = QTimer(self)
        self.autosave_timer.setInterval(AUTOSAVE_MS)
        self.autosave_timer.timeout.connect(self.projects.autosave_now)
        self.autosave_timer.start()

        self.install(self.document, video, modified=False)
        self.restore_layout()

    # -------------------------------------------------------------- building
    def _titled(self, widget: QWidget, title: str, index: int) -> QWidget:
        """A pane under a header with its name and a Maximise / Show Both button."""
        box = QWidget()
        layout = QVBoxLayout(box)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.setSpacing(2)
        header = QHBoxLayout()
        label = QLabel(f"<b>{title}</b>")
        label.setContentsMargins(6, 2, 6, 2)
        button = QToolButton()
        button.setText("Maximise")
        button.setToolTip("Give this pane the whole width (Ctrl+1 / Ctrl+2; Ctrl+3 both)")
        button.setFocusPolicy(Qt.FocusPolicy.NoFocus)
        button.setMinimumHeight(28)
        button.clicked.connect(lambda: self.toggle_maximise(index))
        self.maximise_buttons.append(button)
        header.addWidget(label, 1)
        header.addWidget(button)
        layout.addLayout(header)
        layout.addWidget(widget, 1)
        return box

    def toggle_maximise(self, index: int) -> None:
        sizes = self.splitter.sizes()
        alone = sizes[index] > 0 and sizes[1 - index] == 0
        self.maximise_pane(None if alone else index)

    def _build_status_bar(self) -> None:
        bar = self.statusBar()
        self.progress = QProgressBar()
        self.progress.setRange(0, 1000)
        self.progress.setMaximumWidth(260)
        self.progress.setTextVisible(True)
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setMinimumHeight(30)
        self.cancel_button.clicked.connect(self.workflow.cancel_tracking)
        self.busy_label = QLabel()
        self.notes_button = notes_button(self.notes_panel)
        bar.addPermanentWidget(self.busy_label)
        bar.addPermanentWidget(self.notes_button)
        bar.addPermanentWidget(self.progress)
        bar.addPermanentWidget(self.cancel_button)
        self.progress.hide()
        self.cancel_button.hide()

    def _connect(self) -> None:
        # Bound methods, not lambdas: Qt drops them when the window goes, so a stack
        # emitting while it is destroyed does not call into a deleted window.
        self.undo_stack.cleanChanged.connect(self.update_title)
        self.undo_stack.indexChanged.connect(self._update_actions)
        # Tracks change by commands (Track All, a re-solve, an undo): the tracking notes
        # follow, so a note never names a point that was found again or deleted.
        self.undo_stack.indexChanged.connect(self.workflow.refresh_tracking_notes)
        # The timeline's strip too: the selected point's hidden frames and keyframes.
        self.undo_stack.indexChanged.connect(self.refresh_frame_marks)
        self.video_pane.selection_changed.connect(self.refresh_frame_marks)
        self.cursor.range_changed.connect(self.refresh_frame_marks)
        self.cursor.range_changed.connect(self._update_actions)
        self.video_pane.selection_changed.connect(self._update_actions)
        self.splitter.splitterMoved.connect(self._show_maximise_state)
        w = self.workflow
        w.tracking_started.connect(self._tracking_started)
        w.tracking_progress.connect(lambda f: self.progress.setValue(int(1000 * f)))
        w.tracking_finished.connect(self._tracking_finished)
        self.sketch_flow.notes_changed.connect(self._mapping_notes_changed)
        self.notes_panel.chosen.connect(self.show_note)

    # -------------------------------------------------------------- document
    def install(self, document: Document, video, modified: bool = False) -> None:
        """Show ``document`` (with its opened ``video`` or None) in place of the current one."""
        self.workflow.forget_jobs()
        self.playback.pause()
        self.close_export_dialog()
        self.notes_panel.clear()  # they are about the project being replaced
        if self.document is not document:
            autosave.remove_autosave(self.autosave_file())
            self.projects.forget_restored()
        self.document = document
        self.undo.document = document
        self.undo_stack.clear()
        if modified:
            self.undo_stack.resetClean()
        self.video_pane.set_document(document)
        self.sketch_flow.set_document(document)
        self.sketch_area.set_document(document)
        self.set_video(video)
        self.cursor.set(0, force=True)
        self.update_title()
        self._update_actions()
        self.workflow.refresh_tracking_notes()  # the opened project's tracks
        self.refresh_frame_marks()
        self.document_installed.emit()

    def refresh_frame_marks(self, *_args) -> None:
        """Show on the timeline's strip where the selected point (or, with none
        selected, every point) was not found, and its keyframes."""
        motion = self.video_pane.motion()
        selected = self.video_pane.selected
        marks = frame_marks(motion, self.cursor.n_frames, selected)
        label = ""
        if motion is not None and any(p.id == selected for p in motion.points):
            label = motion.point(selected).label
        self.timeline.strip.set_marks(marks, label)

    def go_to_mark(self, kind: str, step: int) -> None:
        """Go to the strip's next (``step`` 1) or previous (-1) keyframe or lost stretch
        (:func:`livesketch.ui.frame_marks.next_mark`); the status bar says where, or
        that there is none that way."""
        strip = self.timeline.strip
        frame = next_mark(strip.marks, self.cursor.frame, step, kind)
        point = f"point {strip.label}" if strip.label else ""
        way = "after" if step > 0 else "before"
        if frame is None:
            if kind == KEYFRAMES:
                text = f"No keyframe{' of ' + point if point else ''} lies"
            else:
                text = (f"No stretch of {LOST_FRAMES} frames or more where "
                        f"{point or 'a point'} is not found begins")
            self.status(f"{text} {way} frame {self.cursor.frame + 1}.")
            return
        self.cursor.set(frame)
        if kind == KEYFRAMES:
            self.status(f"Frame {frame + 1}: a keyframe{' of ' + point if point else ''}.")
        else:
            what = lost_from(strip.marks, frame)
            advice = ("their places there are estimated: check them, drag each where it "
                      "drifts" if what.startswith("points ") else
                      "its place there is estimated: check it, drag it where it drifts")
            self.status(f"Frame {frame + 1}: {what}; {advice}.")

    def set_video(self, video) -> None:
        old = self.video
        self.video = video
        self.runner.set_video(video)
        self.video_pane.set_video(video)
        if video is None:
            self.cursor.set_range(0, 24.0)
        else:
            self.cursor.set_range(video.n_frames, video.fps)
        if old is not None and old is not video:
            # The worker may still be reading it: close only when it is idle.
            self._close_when_idle(old)
        if video is not old:
            self.sketch_flow.video_changed()  # a located video lets stored places preview
            self.workflow.resolve_stale()  # a drag saved before its re-solve came
        self._update_actions()

    def _close_when_idle(self, video) -> None:
        if self.runner.busy():
            QTimer.singleShot(200, lambda: self._close_when_idle(video))
        else:
            video.close()

    def is_modified(self) -> bool:
        return not self.undo_stack.isClean()

    def document_name(self) -> str:
        return self.document.path.name if self.document.path is not None else "Untitled"

    def update_title(self, *_args) -> None:
        self.setWindowTitle(f"{self.document_name()}[*] — {APP_NAME}")
        self.setWindowModified(self.is_modified())

    def autosave_file(self) -> Path:
        return autosave.autosave_path(self.document.path, self.autosave_dir,
                                      self.projects.run_key)

    def last_folder(self) -> str:
        return str(self.settings.value("last_folder", str(Path.home())))

    # -------------------------------------------------------------- feedback
    def status(self, message: str, ms: int = 8000) -> None:
        self.statusBar().showMessage(message, ms)

    def error(self, title: str, message: str) -> None:
        """Tell the user what went wrong, in their words; the work stays open."""
        self.dialogs.error(self, title, message)

    def _mapping_notes_changed(self) -> None:
        notes = self.sketch_flow.note_items
        self.notes_panel.set_notes(MAPPING, notes)
        if notes and notes != self._notes_opened_for and self.height() >= NOTES_OPEN_MIN_H:
            # Fresh warnings on the placements: open the list (docked, off the drawing);
            # the same ones back after an undo and redo leave it as the user left it. On
            # a short screen the bold Notes (n) button says they are there instead.
            self._notes_opened_for = list(notes)
            self.notes_panel.show()
            # A few lines high: the panes keep the height (the list scrolls).
            self.resizeDocks([self.notes_panel], [NOTES_HEIGHT], Qt.Orientation.Vertical)

    def show_note(self, note) -> None:
        """Select the points a note is about (both panes) and go to its frame."""
        if note.frame is not None:
            self.cursor.set(note.frame)
        ids = [i for i in note.point_ids]
        self.video_pane.mark(ids)
        self.sketch_pane.mark([(note.motion_id, i) for i in ids])
        if ids:
            self.status(f"{note.about()} selected.")

    def begin_busy(self, text: str) -> None:
        self._busy_count += 1
        self.busy_label.setText(text)

    def end_busy(self) -> None:
        self._busy_count = max(0, self._busy_count - 1)
        if self._busy_count == 0:
            self.busy_label.setText("")

    def track_task(self, task: BackgroundTask) -> None:
        self._tasks = [t for t in self._tasks if t._thread.is_alive()] + [task]

    def tasks_running(self) -> bool:
        """True while a video opens, a save or an autosave is being written."""
        return any(t._thread.is_alive() for t in self._tasks)

    def wait_for_tasks(self, timeout: float = 30.0) -> None:
        """Block until background opens and saves end (shutdown, tests)."""
        for t in list(self._tasks):
            t.wait(timeout)

    # -------------------------------------------------------------- actions
    def _update_actions(self, *_args) -> None:
        tracking = self.workflow.track_job is not None
        has_video = self.video is not None
        has_points = bool(self.document.project.motions
                          and self.document.project.motions[0].points)
        selected = self.video_pane.selected is not None
        self.track_all_action.setEnabled(has_video and has_points and not tracking)
        self.track_one_action.setEnabled(has_video and selected and not tracking)
        self.cancel_track_action.setEnabled(tracking)
        self.delete_action.setEnabled(selected and not tracking)
        self.rename_action.setEnabled(selected)
        # Undo during a run would take back edits the running job was given.
        stack = self.undo_stack
        self.undo_action.setEnabled(not tracking and stack.canUndo())
        self.redo_action.setEnabled(not tracking and stack.canRedo())
        for action, verb, text in ((self.undo_action, "Undo", stack.undoText()),
                                   (self.redo_action, "Redo", stack.redoText())):
            action.setToolTip(f"{verb} {text}" if text else verb)
            action.setStatusTip(action.toolTip())
        self.new_action.setEnabled(not tracking)
        self.open_action.setEnabled(not tracking)
        self.locate_video_action.setEnabled(bool(self.document.project.motions))
        for action in (self.next_key_action, self.prev_key_action, self.next_lost_action,
                       self.prev_lost_action):
            action.setEnabled(has_points and self.cursor.n_frames > 0)

    def _rename_selected(self) -> None:
        if self.video_pane.selected is not None:
            self.workflow.rename_point(self.video_pane.selected)

    def _track_selected(self) -> None:
        if self.video_pane.selected is not None:
            self.workflow.track([self.video_pane.selected])

    def _tracking_started(self, text: str) -> None:
        self.progress.setValue(0)
        self.progress.setFormat(f"{text}: %p%")
        self.progress.show()
        self.cancel_button.show()
        self.status(f"{text}… you can scrub and zoom meanwhile.", 0)
        self._update_actions()

    def _tracking_finished(self, message: str) -> None:
        self.progress.hide()
        self.cancel_button.hide()
        self.status(message, 15000)  # it may name frames to correct: time to read it
        self._update_actions()

    def open_export_dialog(self):
        """Show the export dialog (it computes the animation in the background)."""
        from livesketch.ui.export_dialog import ExportDialog

        self.playback.pause()
        self.close_export_dialog()
        self.export_dialog = ExportDialog(self)
        self.export_dialog.show()
        return self.export_dialog

    def close_export_dialog(self) -> None:
        """Close the export dialog: it shows the project it was opened on (left open, it
        exported the old drawing after New Project)."""
        dialog, self.export_dialog = self.export_dialog, None
        if dialog is not None:
            dialog.reject()  # a write in progress is cancelled, its file not left behind
            dialog.deleteLater()

    def escape(self) -> None:
        """Escape: cancel the drag in progress, else stop tracking, else deselect."""
        if self.sketch_pane.tools.drag is not None:
            self.sketch_pane.tools.cancel()
        elif self.video_pane.tool.drag is not None:
            self.video_pane.tool.cancel()
        elif self.workflow.track_job is not None:
            self.workflow.cancel_tracking()
        else:
            self.video_pane.select(None)

    def _fit_panes(self) -> None:
        self.video_pane.fit()
        self.sketch_pane.fit()

    def maximise_pane(self, index: int | None) -> None:
        """Give one pane the whole width (None: both side by side)."""
        total = max(2, sum(self.splitter.sizes()))
        if index is None:
            self.splitter.setSizes([total // 2, total - total // 2])
        else:
            sizes = [0, 0]
            sizes[index] = total
            self.splitter.setSizes(sizes)
        self._show_maximise_state()

    def _show_maximise_state(self, *_args) -> None:
        sizes = self.splitter.sizes()
        for i, button in enumerate(self.maximise_buttons):
            alone = sizes[i] > 0 and sizes[1 - i] == 0
            button.setText("Show Both" if alone else "Maximise")

    def rebuild_recent_menu(self) -> None:
        self.recent_menu.clear()
        files = self.projects.recent()
        for path in files:
            self.recent_menu.addAction(Path(path).name,
                                       lambda p=path: self.projects.open_project(p)
                                       ).setToolTip(path)
        self.recent_menu.setEnabled(bool(files))

    # -------------------------------------------------------------- layout memory
    def restore_layout(self) -> None:
        s = self.settings
        geometry = s.value("window/geometry")
        if geometry is not None:
            self.restoreGeometry(geometry)
        else:
            self.resize(1280, 760)
        state = s.value("window/state")
        if state is not None:
            self.restoreState(state)
        splitter = s.value("window/splitter")
        if splitter is not None:
            self.splitter.restoreState(splitter)
        else:
            self.splitter.setSizes([10_000, 10_000])  # halves, whatever the size hints
        self._show_maximise_state()

    def save_layout(self) -> None:
        s = self.settings
        s.setValue("window/geometry", self.saveGeometry())
        s.setValue("window/state", self.saveState())
        s.setValue("window/splitter", self.splitter.saveState())
        s.setValue("last_project", str(self.document.path) if self.document.path else "")
        s.sync()

    # -------------------------------------------------------------- drops and closing
    def dragEnterEvent(self, event) -> None:  # noqa: N802 - Qt's name
        if event.mimeData().hasUrls() and any(u.isLocalFile() for u in event.mimeData().urls()):
            event.acceptProposedAction()

    def dropEvent(self, event) -> None:  # noqa: N802
        paths = [u.toLocalFile() for u in event.mimeData().urls() if u.isLocalFile()]
        if paths:
            event.acceptProposedAction()
            # After the drop returns: a dialog inside a drop handler freezes some platforms.
            QTimer.singleShot(0, lambda: self.projects.open_any(paths[0]))

    def closeEvent(self, event) -> None:  # noqa: N802
        if self.workflow.track_job is not None:
            self.workflow.cancel_tracking()
        if not self.projects.maybe_save_changes():
            event.ignore()
            return
        self.save_layout()
        self.autosave_timer.stop()
        self.wait_for_tasks(10.0)
        autosave.remove_autosave(self.autosave_file())
        self.projects.forget_restored()
        self.runner.shutdown()
        if self.video is not None:
            self.video.close()
        # The preview's factored solvers (cholespy) go now, not at interpreter exit after
        # their module (which then reports them as "leaked instances").
        self.sketch_flow.engine.clear("")
        event.accept()


def excepthook(window_ref):
    """Show an unexpected error as a dialog (a bug must not kill unsaved work silently)."""

    def hook(kind, value, tb) -> None:
        sys.__excepthook__(kind, value, tb)  # the details go to the terminal for a report
        window = window_ref()
        if window is not None:
            window.error("Something went wrong",
                         f"An unexpected error happened ({kind.__name__}: {value}). Your "
                         "work is still open: save it, and please report the problem.")

    return hook
