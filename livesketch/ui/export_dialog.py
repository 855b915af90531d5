"""The export dialog: every format with its options, a first-frame preview, progress, Cancel.

The animation is computed once when the dialog opens (in a worker thread, from the
same mapped points the live preview uses) and written in a worker thread with
:func:`~livesketch.io.writers.write_animation`, so the window never stalls; Cancel
stops the writer and leaves no file behind (the writers write through a temporary
name). At the end "Open Folder" shows the file where it was written.

Nothing is replaced without asking: a file that exists is asked about through the
window's dialogs unless the save dialog (Browse…) just confirmed that very path, PNG
frames already in the folder are always asked about (and the ones the new export does
not write are removed once the user agreed), and the project's own video is never
written over.
"""

from __future__ import annotations

import copy
import threading
from pathlib import Path

from PySide6.QtCore import QObject, QRectF, Qt, QTimer, Signal
from PySide6.QtGui import QColor, QPainter, QPen, QPixmap
from PySide6.QtWidgets import (
    QCheckBox,
    QColorDialog,
    QComboBox,
    QDialog,
    QDoubleSpinBox,
    QFormLayout,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QProgressBar,
    QPushButton,
    QSpinBox,
    QVBoxLayout,
)

from livesketch.core.animation import fit_canvas
from livesketch.core.commands import RenamePoint
from livesketch.core.model import ExportSettings
from livesketch.ui.tasks import run_in_background
from livesketch.ui.workflow import stale_warning

#: (ending, what the user sees); PNG frames are written into a folder.
FORMATS = (
    (".gif", "Animated GIF (.gif)"),
    (".svg", "Animated SVG for the web (.svg)"),
    (".mp4", "H.264 video (.mp4)"),
    (".json", "Lottie animation (.json)"),
    (".png", "PNG frames (a folder)"),
    (".npz", "Geometry arrays for programs (.npz)"),
)
PREVIEW_PX = 260
#: After a change of the project, the animation is computed again once it has been
#: still this long (a brush stroke or a run of drags is one change, not many).
PREPARE_AGAIN_MS = 400
#: The long side of the output when the project has no width of its own: an OpenMoji
#: drawing is 72 units, and exported "as drawn" it made a GIF the size of an icon.
DEFAULT_LONG_SIDE_PX = 512


def compute_geometry(project, transfers):
    """The export's animation (worker thread): deform every frame.

    Returns ``(drawn, fitted, offset)``: the animation on the drawing's own canvas, on
    one grown to hold every frame, and where the drawing's canvas starts in the grown one.
    """
    from livesketch.pipeline import deform_project

    drawn = deform_project(project, transfers)
    return (drawn, *fit_canvas(drawn))


def default_width(width: float, height: float, long_side: int = DEFAULT_LONG_SIDE_PX) -> int:
    """The output width that gives ``long_side`` pixels on the canvas's longer side."""
    return max(1, round(long_side * width / max(width, height)))


def _names_only(step) -> bool:
    """Whether an undo step only renames points (it changes nothing of the animation)."""
    commands = getattr(step, "commands", None)
    return bool(commands) and all(isinstance(c, RenamePoint) for c in commands)


class _Relay(QObject):
    """Carries the writer thread's progress to the UI thread (queued signal)."""

    progress = Signal(int, int)


class ExportDialog(QDialog):
    """Choose format, file and options; see the first frame; export with progress.

    Parameters
    ----------
    window : MainWindow
        Gives the document, the preview's mapping, dialogs and the status bar.
    """

    def __init__(self, window) -> None:
        super().__init__(window)
        self.window = window
        self.setWindowTitle("Export Animation")
        self.setMinimumWidth(780)
        self.geometry_ = None  # what is exported: ``drawn`` or ``fitted``
        self.drawn = self.fitted = None
        self.written: Path | None = None
        self.error_message = ""
        self._cancel = threading.Event()
        self._relay = _Relay()
        self._relay.progress.connect(self._progress)
        self.task = None
        self.export_task = None
        self.confirmed_path = ""  # what the save dialog last returned (it asked already)
        settings: ExportSettings = window.document.project.export
        self.background = settings.background or "#ffffff"

        self.format_combo = QComboBox()
        self.format_combo.setToolTip("The kind of file to write")
        for ending, text in FORMATS:
            self.format_combo.addItem(text, ending)
        self.path_edit = QLineEdit()
        self.path_edit.setToolTip("Where the animation is saved")
        self.path_edit.setMinimumWidth(300)
        browse = QPushButton("Browse…")
        browse.setToolTip("Choose the file name and folder")
        browse.clicked.connect(self.browse)
        path_row = QHBoxLayout()
        path_row.addWidget(self.path_edit, 1)
        path_row.addWidget(browse)

        self.width_spin = QSpinBox()
        self.width_spin.setRange(0, 8000)
        self.width_spin.setSpecialValueText("as drawn")
        self.width_spin.setToolTip("Output width in pixels (the height follows)")
        self.width_spin.setValue(int(settings.width))
        self.size_label = QLabel("")
        self.size_label.setToolTip("The size of the file's frames")
        width_row = QHBoxLayout()
        width_row.addWidget(self.width_spin)
        width_row.addWidget(self.size_label, 1)
        self.fps_spin = QDoubleSpinBox()
        self.fps_spin.setRange(0, 120)
        self.fps_spin.setSpecialValueText("the video's")
        self.fps_spin.setToolTip("Frames per second of the output")
        self.fps_spin.setValue(float(settings.fps))
        # One speed: the Motion panel's, which the preview plays too (a second one here
        # multiplied it, and the user could not tell which did what).
        motions = window.document.project.motions
        speed = window.document.project.adjustment(motions[0].id).speed if motions else 1.0
        self.speed_label = QLabel(f"{speed:g}× (the Motion panel's Speed, as the preview "
                                  "plays it)")
        self.speed_label.setWordWrap(True)
        self.speed_label.setToolTip("Change the speed in the Motion panel beside the "
                                    "drawing; the export follows it")
        self.grow_box = QCheckBox("Grow the canvas to keep the whole drawing in view")
        self.grow_box.setChecked(True)
        self.grow_box.setToolTip("Off: the drawing's own canvas; what moves beyond it is "
                                 "cut off")
        self.grow_box.hide()
        self.loop_spin = QSpinBox()
        self.loop_spin.setRange(0, 1000)
        self.loop_spin.setSpecialValueText("forever")
        self.loop_spin.setValue(int(settings.loop_count))
        self.loop_spin.setToolTip("How many times a GIF or SVG plays")
        self.background_button = QPushButton()
        self.background_button.setToolTip("Background colour")
        self.background_button.clicked.connect(self.pick_background)
        self.transparent_box = QCheckBox("Transparent")
        self.transparent_box.setToolTip("No background (GIF, SVG, Lottie, PNG)")
        self.precision_spin = QDoubleSpinBox()
        self.precision_spin.setRange(0.001, 10.0)
        self.precision_spin.setDecimals(3)
        self.precision_spin.setValue(float(settings.svg_precision or 0.1))
        self.precision_spin.setToolTip("Rounding of SVG / Lottie coordinates: smaller is "
                                       "more exact, larger makes smaller files")
        bg_row = QHBoxLayout()
        bg_row.addWidget(self.background_button)
        bg_row.addWidget(self.transparent_box)
        self._show_background()

        form = QFormLayout()
        form.addRow("Format", self.format_combo)
        form.addRow("File", path_row)
        form.addRow("Width", width_row)
        form.addRow("Frame rate", self.fps_spin)
        form.addRow("Speed", self.speed_label)
        form.addRow("Canvas", self.grow_box)
        form.addRow("Repeat", self.loop_spin)
        form.addRow("Background", bg_row)
        form.addRow("Precision", self.precision_spin)
        self.precision_row_label = form.labelForField(self.precision_spin)
        self.loop_row_label = form.labelForField(self.loop_spin)

        self.preview_label = QLabel("Preparing the animation…")
        self.preview_label.setAlignment(Qt.AlignmentFlag.AlignCenter)
        self.preview_label.setMinimumSize(PREVIEW_PX, PREVIEW_PX * 2 // 3)
        self.preview_label.setToolTip("The first frame as it will be exported")
        self.preview_label.setStyleSheet("background: #3a3a3a; color: #ddd;")
        self.progress = QProgressBar()
        self.progress.setRange(0, 1000)
        self.progress.hide()
        self.message = QLabel("")
        self.message.setWordWrap(True)

        self.export_button = QPushButton("Export")
        self.export_button.setDefault(True)
        self.export_button.setToolTip("Write the file")
        self.export_button.clicked.connect(self.start_export)
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setToolTip("Stop writing; nothing is left behind")
        self.cancel_button.clicked.connect(self.cancel_export)
        self.cancel_button.hide()
        self.open_folder_button = QPushButton("Open Folder")
        self.open_folder_button.setToolTip("Show the exported file in its folder")
        self.open_folder_button.clicked.connect(self.open_folder)
        self.open_folder_button.hide()
        close = self.close_button = QPushButton("Close")
        close.setToolTip("Close the dialog (a running export is cancelled)")
        close.clicked.connect(self.reject)
        buttons = QHBoxLayout()
        buttons.addWidget(self.open_folder_button)
        buttons.addStretch(1)
        buttons.addWidget(self.cancel_button)
        buttons.addWidget(self.export_button)
        buttons.addWidget(close)
        for b in (browse, self.export_button, self.cancel_button, self.open_folder_button,
                  close):
            b.setMinimumHeight(34)

        top = QHBoxLayout()
        top.addLayout(form, 1)
        top.addWidget(self.preview_label)
        column = QVBoxLayout(self)
        column.addLayout(top)
        column.addWidget(self.progress)
        column.addWidget(self.message)
        column.addLayout(buttons)

        start = settings.path or str(Path(window.last_folder()) / "animation.gif")
        self.path_edit.setText(start)
        self._select_format_for(start)
        self.format_combo.currentIndexChanged.connect(self._format_changed)
        self.width_spin.valueChanged.connect(self._show_preview)
        self.grow_box.toggled.connect(self._canvas_chosen)
        self.transparent_box.toggled.connect(self._show_preview)
        self._format_changed()
        self._generation = 0  # of _prepare: an older computation's result is dropped
        self._prepare()
        # The dialog is not modal: the project can change while it is open (a re-solve
        # that lands, a drag, a brush stroke). The animation is computed again a moment
        # after the last change, so what is written is the project as it is now.
        self._again = QTimer(self)
        self._again.setSingleShot(True)
        self._again.setInterval(PREPARE_AGAIN_MS)
        self._again.timeout.connect(self._prepare_again)
        self._seen_index = window.undo_stack.index()
        window.undo_stack.indexChanged.connect(self._project_changed)

    # -------------------------------------------------------------- the animation
    def _prepare(self) -> None:
        flow = self.window.sketch_flow
        project = self.window.document.project
        flow.refresh()
        transfers = flow.engine.current_transfers(project)
        if not project.sketch.strokes or not transfers:
            text = (flow.engine.message or "Press Map Points first.")
            self.preview_label.setText(text)
            self.message.setText(f"Nothing to export yet. {text}")
            self.export_button.setEnabled(False)
            return
        self.export_button.setEnabled(False)
        work = copy.deepcopy(project)
        self._generation += 1
        current = self._generation
        self.task = run_in_background(
            lambda: compute_geometry(work, transfers),
            lambda g: self._geometry_ready(g) if current == self._generation else None,
            lambda m: self._prepare_failed(m) if current == self._generation else None,
            "Computing the animation")

    def _project_changed(self, index: int) -> None:
        # Only steps that can change the animation: a rename (or its undo) changes none
        # of what is computed, and computing again would take the Export button away
        # for as long as that takes.
        seen, self._seen_index = self._seen_index, index
        if not self.isVisible():
            return
        lo, hi = sorted((seen, index))
        try:
            steps = [self.window.undo_stack.command(i) for i in range(lo, hi)]
        except RuntimeError:  # the stack is being deleted: the window is closing
            return
        if steps and all(_names_only(step) for step in steps):
            return
        self._again.start()

    def _prepare_again(self) -> None:
        if self.task_running():
            self._again.start()  # the file being written keeps what it started with
        else:
            self._prepare()

    def _prepare_failed(self, message: str) -> None:
        self.preview_label.setText("No preview")
        self.message.setText(f"The animation could not be computed: {message}")

    def _geometry_ready(self, geometries) -> None:
        self.drawn, self.fitted, self._canvas_offset = geometries
        grown = self.fitted is not self.drawn
        self.grow_box.setVisible(grown)
        self.geometry_ = self.fitted if self.grow_box.isChecked() else self.drawn
        self.export_button.setEnabled(True)
        if self.width_spin.value() == 0 and not self.window.document.project.export.width:
            self.width_spin.setValue(default_width(self.geometry_.width, self.geometry_.height))
        self._show_message()
        self._show_preview()

    def _canvas_chosen(self, grow: bool) -> None:
        if self.drawn is None:
            return
        self.geometry_ = self.fitted if grow else self.drawn
        self._show_message()
        self._show_preview()

    def _show_message(self) -> None:
        g, d, f = self.geometry_, self.drawn, self.fitted
        text = (f"{g.n_frames} frames at {g.fps:g} fps, {g.width:.0f} x {g.height:.0f} "
                "units.")
        if f is not d:
            # The motion (a Scale of 1.5, a leap) takes the drawing past its canvas: say
            # so, rather than showing a canvas of another shape without a word.
            text += (f" The drawing moves beyond its {d.width:.4g} x {d.height:.4g} canvas "
                     f"(dashed in the preview): the export's canvas grows to "
                     f"{f.width:.4g} x {f.height:.4g} to keep it in view. To keep the "
                     "drawing's own canvas, untick Grow (what moves beyond it is cut off), "
                     "or lower the Motion panel's Scale, or enlarge the Canvas.")
        # Tracks made before a drag's re-solve carry the drag's one-frame jump into the
        # file: say so before it is written.
        w = self.window
        stale = stale_warning(w.document.project, w.video is not None,
                              w.workflow.resolving())
        self.message.setText(f"{text} {stale}" if stale else text)

    def output_size(self) -> tuple[int, int] | None:
        """The frames' size in pixels, as the writers will make it (None before the
        animation is ready)."""
        g = self.geometry_
        if g is None:
            return None
        width = self.width_spin.value()
        scale = width / g.width if width else 1.0
        return max(1, round(g.width * scale)), max(1, round(g.height * scale))

    def _show_preview(self, *_args) -> None:
        from livesketch.render.frame import render_frame

        g = self.geometry_
        if g is None:
            return
        w, h = self.output_size()
        self.size_label.setText(f"→ {w} x {h} px")
        scale = min(PREVIEW_PX / g.width, PREVIEW_PX / g.height)
        image = render_frame(g, 0, scale=scale, background=self.background_value())
        if g is self.fitted and self.fitted is not self.drawn:
            # Where the drawing's own canvas sits in the grown one.
            offset = self._canvas_offset
            painter = QPainter(image)
            painter.setPen(QPen(QColor(0, 0, 0, 150), 1, Qt.PenStyle.DashLine))
            painter.drawRect(QRectF(offset[0] * scale, offset[1] * scale,
                                    self.drawn.width * scale, self.drawn.height * scale))
            painter.end()
        self.preview_label.setPixmap(QPixmap.fromImage(image))

    # -------------------------------------------------------------- options
    def ending(self) -> str:
        return str(self.format_combo.currentData())

    def _select_format_for(self, path: str) -> None:
        suffix = Path(path).suffix.lower() or ".png"
        for i, (ending, _t) in enumerate(FORMATS):
            if ending == suffix:
                self.format_combo.setCurrentIndex(i)

    def _format_changed(self, *_args) -> None:
        ending = self.ending()
        path = Path(self.path_edit.text() or "animation")
        stem = path.stem if path.suffix else path.name
        if ending == ".png":
            self.path_edit.setText(str(path.with_name(f"{stem}_frames")) + "/")
        else:
            self.path_edit.setText(str(path.parent / f"{stem.removesuffix('_frames')}{ending}"))
        vector = ending in (".svg", ".json")
        self.precision_spin.setEnabled(vector)
        self.loop_spin.setEnabled(ending in (".gif", ".svg"))
        self.transparent_box.setEnabled(ending in (".gif", ".svg", ".json", ".png"))
        if not self.transparent_box.isEnabled():
            self.transparent_box.setChecked(False)

    def browse(self) -> None:
        ending = self.ending()
        what = dict(FORMATS)[ending]
        chosen = self.window.dialogs.save_file(self, "Export animation as",
                                               f"{what} (*{ending});;All files (*)",
                                               self.path_edit.text())
        if chosen:
            self.path_edit.setText(chosen)
            self.confirmed_path = chosen

    def pick_background(self) -> None:
        color = QColorDialog.getColor(QColor(self.background), self, "Background colour")
        if color.isValid():
            self.background = color.name()
            self._show_background()

    def _show_background(self) -> None:
        self.background_button.setText(self.background)
        self.background_button.setStyleSheet(f"background: {self.background};")
        self._show_preview()

    def background_value(self) -> str:
        return "transparent" if self.transparent_box.isChecked() else self.background

    def options(self):
        from livesketch.io.writers import ExportOptions

        return ExportOptions(
            width=self.width_spin.value() or None, fps=self.fps_spin.value() or None,
            background=self.background_value(),
            loop=int(self.loop_spin.value()), precision=float(self.precision_spin.value()))

    # -------------------------------------------------------------- export
    def start_export(self) -> None:
        from livesketch.io.writers import write_animation

        if self.geometry_ is None or self.task_running():
            return
        text = self.path_edit.text().strip()
        if not text:
            self.message.setText("Choose where to save the animation (Browse…).")
            return
        if self.ending() == ".png" and not text.endswith(("/", "\\")) \
                and Path(text).suffix.lower() != ".png":
            text += "/"  # PNG frames go into a folder (or a name pattern ending in .png)
        path = text
        replace_frames = self._may_replace(path)
        if replace_frames is None:
            return
        folder = Path(text.rstrip("/")).parent
        try:
            folder.mkdir(parents=True, exist_ok=True)  # a folder typed in is made for the user
        except OSError as exc:
            self.message.setText(f"Cannot make the folder {folder}: {exc.strerror or exc}")
            return
        options = self.options()
        geometry = self.geometry_
        self._cancel.clear()
        self.written = None
        self.error_message = ""
        self.progress.setValue(0)
        self.progress.show()
        self.cancel_button.show()
        self.open_folder_button.hide()
        self.export_button.setEnabled(False)
        self.message.setText(f"Writing {path}…")
        relay = self._relay
        cancel = self._cancel

        def work():
            return write_animation(geometry, path, options=options, cancel=cancel,
                                   progress=lambda d, t: relay.progress.emit(int(d), int(t)),
                                   replace_frames=replace_frames)

        self.export_task = run_in_background(work, self._written, self._failed, "The export")

    def _may_replace(self, path: str) -> bool | None:
        """Whether the export may go on over what is at ``path``; None stops it.

        Returns True when PNG frames already there may be replaced (the stale ones then
        removed), False when nothing is there or the save dialog confirmed the file.
        """
        from livesketch.commands.export import project_videos
        from livesketch.commands.overwrite import refuse_inputs, same_file
        from livesketch.core.errors import ExportError
        from livesketch.io.writers.frame_names import existing_outputs, is_frames_target

        # The command line's own check (frames into an image-folder video included).
        try:
            refuse_inputs([path], project_videos(self.window.document.project))
        except ExportError:
            self.message.setText(f"Not exported: {path} is the project's video, which "
                                 f"would be replaced. Choose another file.")
            return None
        existing = existing_outputs(path)
        frames = is_frames_target(path)
        confirmed = bool(self.confirmed_path) and same_file(path, self.confirmed_path)
        if not existing or (not frames and confirmed):
            return False
        if frames:
            many = len(existing) > 1
            question = (f"{path} holds {len(existing)} frame file{'s' if many else ''} "
                        f"({existing[0].name}{', …' if many else ''}). Replace "
                        f"{'them' if many else 'it'}? Frames of the same name the new "
                        f"export does not write are removed.")
        else:
            question = f"{path} exists. Replace it?"
        choice = self.window.dialogs.choose(self, "Replace?", question, ["Replace", "Cancel"],
                                            default=1)
        if choice != 0:
            self.message.setText(f"Not exported: {path} was kept.")
            return None
        return frames

    def task_running(self) -> bool:
        """True while a file is being written."""
        return self.export_task is not None and self.export_task._thread.is_alive()

    def _progress(self, done: int, total: int) -> None:
        if total > 0:
            self.progress.setValue(int(1000 * done / total))

    def cancel_export(self) -> None:
        self._cancel.set()
        self.message.setText("Cancelling…")

    def _written(self, path) -> None:
        self.written = Path(path)
        self.progress.setValue(1000)
        self.cancel_button.hide()
        self.export_button.setEnabled(True)
        self.open_folder_button.show()
        self.message.setText(f"Saved {self.written}.")
        self._remember()
        self.window.status(f"Exported {self.written}")

    def _failed(self, message: str) -> None:
        self.cancel_button.hide()
        self.progress.hide()
        self.export_button.setEnabled(self.geometry_ is not None)
        cancelled = self._cancel.is_set()
        self.error_message = "" if cancelled else message
        self.message.setText("Export cancelled: no file was written." if cancelled
                             else f"The export did not work: {message}")

    def _remember(self) -> None:
        """Keep the choices in the project so the dialog reopens as the user left it."""
        s = self.window.document.project.export
        s.path = self.path_edit.text()
        s.width = int(self.width_spin.value())
        s.fps = float(self.fps_spin.value())
        s.background = self.background
        s.loop_count = int(self.loop_spin.value())
        s.svg_precision = float(self.precision_spin.value())

    def folder(self) -> Path | None:
        if self.written is None:
            return None
        return self.written if self.written.is_dir() else self.written.parent

    def open_folder(self) -> None:
        folder = self.folder()
        if folder is not None:
            self.window.dialogs.open_folder(self, str(folder))

    def reject(self) -> None:  # noqa: D102 - closing while writing cancels the write
        if self.task_running():
            self._cancel.set()
        # A computation still running is for nothing now (a dialog is made anew at each
        # opening): its result is dropped, and no new one starts.
        self._generation += 1
        self._again.stop()
        super().reject()

