"""Projects in the window: New, Open, Save, Save As, recent files, drops, autosave, restore.

Every path that reads user files ends in one of two ways: the new document replaces the
current one whole, or a dialog says in plain words what was wrong and the current project
stays exactly as it was. Slow steps (opening a video counts its frames by decoding;
writing a file) run in a background thread.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from pathlib import Path

from livesketch.core.document import Document
from livesketch.core.errors import LiveSketchError, SketchError
from livesketch.core.model import Motion, Project, Sketch, VideoRef
from livesketch.core.project_commands import RelocateVideo, ReplaceSketch
from livesketch.core.project_file import load_project, save_project
from livesketch.ui import autosave, save_worker
from livesketch.ui.dialogs import PROJECT_FILTER, SKETCH_FILTER, VIDEO_FILTER
from livesketch.ui.tasks import run_in_background
from livesketch.ui.workflow import stale_warning

PROJECT_SUFFIX = ".livesketch"
VIDEO_SUFFIXES = (".mp4", ".m4v", ".avi", ".mov", ".webm", ".mkv", ".gif")
SKETCH_SUFFIXES = (".svg", ".ndjson")
MAX_RECENT = 8


#: Decoded frames the app keeps for display (the tracking helper keeps its own).
DISPLAY_CACHE_BYTES = 256 * 2**20


def open_video_source(path: str | Path):
    """Open a video for the app (in a worker thread); VideoError in plain words."""
    from livesketch.io.video import open_video

    return open_video(path, cache_bytes=DISPLAY_CACHE_BYTES)


def load_sketch_file(path: str | Path, record: int = 0) -> Sketch:
    from livesketch.io.sketch_file import load_sketch

    return load_sketch(path, record=record)


def video_ref(path: Path, video) -> VideoRef:
    return VideoRef(str(path), float(video.fps), int(video.width), int(video.height),
                    int(video.n_frames))


def check_video_fits(ref: VideoRef, video, path: Path) -> None:
    """Refuse a video that is not the one the project was made with (tracks would not fit)."""
    problems = []
    if ref.frames and ref.frames != video.n_frames:
        problems.append(f"{video.n_frames} frames instead of {ref.frames}")
    if ref.width and (ref.width, ref.height) != (video.width, video.height):
        problems.append(f"{video.width}x{video.height} pixels instead of "
                        f"{ref.width}x{ref.height}")
    if problems:
        raise LiveSketchError(
            f"{path} does not look like this project's video: it has "
            + " and ".join(problems) + ". Choose the video the project was made with.")


class ProjectActions:
    """The File menu's work, for one main window."""

    def __init__(self, window) -> None:
        self.window = window
        self.saving = False
        self.autosaving = False  # one autosave helper at a time: a slow disk never piles up
        #: Names this window's unsaved side file (unique to the run, never the pid).
        self.run_key = autosave.new_key()
        #: The side file a restore came from: kept (and held) until the restored work is
        #: saved or autosaved again, so a second crash before then loses nothing.
        self.restored_side: Path | None = None

    @property
    def dialogs(self):
        return self.window.dialogs

    # -------------------------------------------------------------- asking first
    def maybe_save_changes(self) -> bool:
        """Before replacing or closing the document: True when it is fine to go on."""
        w = self.window
        if not w.is_modified():
            return True
        name = w.document_name()
        choice = self.dialogs.choose(w, "Unsaved changes",
                                     f"Save the changes to {name} first?",
                                     ["Save", "Don't Save", "Cancel"])
        if choice == 0:
            return self.save_now()
        return choice == 1

    # -------------------------------------------------------------- new
    def new_project(self, video_path: str | None = None, sketch_path: str | None = None,
                    keep_sketch: bool = False) -> None:
        """A new project from a video (asked for when None) and optionally a sketch."""
        w = self.window
        if not self.maybe_save_changes():
            return
        # The sketch is asked for only once the video has opened: a video that cannot be
        # read is said at once, not after a second file dialog.
        ask_sketch = video_path is None and sketch_path is None and not keep_sketch
        if video_path is None:
            video_path = self.dialogs.open_file(w, "New project: choose a video", VIDEO_FILTER)
            if not video_path:
                return
        sketch = copy.deepcopy(w.document.project.sketch) if keep_sketch else Sketch()
        if sketch_path:
            try:
                sketch = load_sketch_file(sketch_path)
            except SketchError as exc:
                w.error("Could not read the sketch", str(exc))
                return
        path = Path(video_path).resolve()

        def opened(video) -> None:
            drawing, problem = sketch, None
            if ask_sketch:
                chosen = self.dialogs.open_file(
                    w, "Choose a sketch (optional: Cancel to add one later)", SKETCH_FILTER)
                if chosen:
                    try:
                        drawing = load_sketch_file(chosen)
                    except SketchError as exc:
                        problem = str(exc)
            project = Project(motions=[Motion(0, video_ref(path, video))], sketch=drawing)
            w.install(Document(project), video, modified=True)
            w.status(f"New project with {path.name}. Click on the moving object to add "
                     "control points.")
            if problem is not None:
                w.error("Could not read the sketch",
                        f"{problem}\n\nThe project was made without a drawing: use Import "
                        "Sketch to add one.")

        self._open_video_then(path, opened, "Could not open the video")

    # -------------------------------------------------------------- open
    def open_dialog(self) -> None:
        path = self.dialogs.open_file(self.window, "Open project", PROJECT_FILTER,
                                      self.window.last_folder())
        if path:
            self.open_project(path)

    def open_project(self, path: str | Path, ask_to_save: bool = True) -> None:
        """Open a project file; any problem is a dialog and the current project stays."""
        w = self.window
        path = Path(path).resolve()
        if ask_to_save and not self.maybe_save_changes():
            return
        try:
            project = load_project(path)
        except LiveSketchError as exc:
            w.error("Could not open the project", str(exc))
            if not path.exists():
                self.forget_recent(path)
            return
        modified = False
        restored = None
        side = autosave.leftover_for(path)
        if side is not None:
            choice = self.dialogs.choose(
                w, "Restore autosaved changes?",
                f"Live Sketch did not close cleanly while {path.name} was open. An "
                "autosaved copy with newer changes was found. Restore it?",
                ["Restore", "Open the saved file", "Cancel"])
            if choice == 2:
                return
            if choice == 0:
                try:
                    project, _ = autosave.read_autosave(side)
                    modified = True
                except LiveSketchError as exc:
                    w.error("Could not restore the autosaved copy", str(exc))
                    return
                restored = side
            else:
                autosave.remove_autosave(side)
        self._open_with_video(Document(project, path=path), modified, restored)

    def _install(self, document: Document, video, modified: bool,
                 restored: Path | None) -> None:
        self.window.install(document, video, modified=modified)
        if restored is not None:
            autosave.hold(restored)
            self.restored_side = restored

    def forget_restored(self) -> None:
        """The restored work was saved, autosaved anew, or discarded: its side file goes."""
        side, self.restored_side = self.restored_side, None
        if side is not None and side != self.window.autosave_file():
            autosave.remove_autosave(side)

    def _open_with_video(self, document: Document, modified: bool,
                         restored: Path | None = None) -> None:
        """Find the project's video (offer to locate a moved one), open it, install.

        ``restored`` is the side file the document was restored from: it is kept until
        the restored work is saved or autosaved again.
        """
        w = self.window
        project = document.project
        if not project.motions:
            self._install(document, None, modified, restored)
            return
        ref = project.motions[0].video
        video_path = Path(ref.path)
        relocated: VideoRef | None = None
        if not video_path.exists():
            choice = self.dialogs.choose(
                w, "Video not found",
                f"The project's video was not found at\n{video_path}\nIt may have been "
                "moved or renamed. Locate it to go on tracking.",
                ["Locate…", "Open without the video", "Cancel"])
            if choice == 2:
                return
            if choice == 1:
                self._install(document, None, modified, restored)
                stale = stale_warning(project, False)
                w.status(stale or "The video is missing: File ▸ Locate Video… when you "
                         "find it.")
                return
            found = self.dialogs.open_file(w, f"Locate {video_path.name}", VIDEO_FILTER,
                                           str(video_path.parent))
            if not found:
                return
            video_path = Path(found).resolve()
            relocated = VideoRef(str(video_path), ref.fps, ref.width, ref.height, ref.frames)

        def opened(video) -> None:
            try:
                check_video_fits(ref, video, video_path)
            except LiveSketchError as exc:
                video.close()
                choice = self.dialogs.choose(
                    w, "Wrong video", f"{exc}\n\nOpen the project without its video? "
                    "(Its points and tracks are kept; locate the right video later.)",
                    ["Open without the video", "Cancel"])
                if choice == 0:
                    self._install(document, None, modified, restored)
                return
            self._install(document, video, modified, restored)
            if relocated is not None:
                w.undo.push(RelocateVideo(video_ref(video_path, video)))
            if document.path is not None:
                self.add_recent(document.path)

        self._open_video_then(video_path, opened, "Could not open the project's video")

    def locate_video(self) -> None:
        """File ▸ Locate Video…: point the project at its moved video."""
        w = self.window
        project = w.document.project
        if not project.motions:
            return
        ref = project.motions[0].video
        found = self.dialogs.open_file(w, "Locate the video", VIDEO_FILTER,
                                       str(Path(ref.path).parent))
        if not found:
            return
        path = Path(found).resolve()

        def opened(video) -> None:
            try:
                check_video_fits(ref, video, path)
            except LiveSketchError as exc:
                video.close()
                w.error("Wrong video", str(exc))
                return
            w.undo.push(RelocateVideo(video_ref(path, video)))
            w.set_video(video)

        self._open_video_then(path, opened, "Could not open the video")

    def _open_video_then(self, path: Path, on_open: Callable[[object], None],
                         title: str) -> None:
        w = self.window
        w.begin_busy(f"Opening {path.name}…")

        def failed(message: str) -> None:
            w.end_busy()
            w.error(title, message)

        def succeeded(video) -> None:
            w.end_busy()
            on_open(video)

        w.track_task(run_in_background(lambda: open_video_source(path), succeeded, failed,
                                       f"opening {path.name}"))

    # -------------------------------------------------------------- sketch
    def import_sketch(self, path: str | None = None) -> None:
        w = self.window
        if path is None:
            path = self.dialogs.open_file(w, "Import a sketch", SKETCH_FILTER, w.last_folder())
            if not path:
                return
        record = 0
        try:
            if Path(path).suffix.lower() == ".ndjson":
                record = self._choose_record(path)
                if record is None:
                    return
        except SketchError as exc:
            w.error("Could not read the sketch", str(exc))
            return
        name = Path(path).name
        w.begin_busy(f"Importing {name}…")

        def failed(message: str) -> None:
            w.end_busy()
            w.error("Could not read the sketch", message)

        def imported(sketch: Sketch) -> None:
            w.end_busy()
            w.undo.push(ReplaceSketch(sketch), text=f"Import {name}")
            w.status(f"Imported {name}: {len(sketch.strokes)} strokes.")

        # a large drawing takes seconds to parse: the window stays responsive meanwhile
        w.track_task(run_in_background(lambda: load_sketch_file(path, record), imported,
                                       failed, f"importing {name}"))

    def _choose_record(self, path: str) -> int | None:
        """Which drawing of a Quick, Draw! file to import (they hold many); None: cancel."""
        from livesketch.io.quickdraw import count_records

        n = count_records(path)
        if n <= 1:
            return 0
        number = self.dialogs.number(self.window, "Choose a drawing",
                                     f"{Path(path).name} holds {n} drawings. Which one?",
                                     1, 1, n)
        return None if number is None else number - 1

    # -------------------------------------------------------------- dropping files
    def open_any(self, path: str | Path) -> None:
        """A dropped (or recent) file: a project opens, a video starts a new project with
        the current sketch, a sketch is imported."""
        suffix = Path(path).suffix.lower()
        if suffix == PROJECT_SUFFIX:
            self.open_project(path)
        elif suffix in VIDEO_SUFFIXES or Path(path).is_dir():
            self.new_project(str(path), keep_sketch=True)
        elif suffix in SKETCH_SUFFIXES:
            self.import_sketch(str(path))
        else:
            self.window.error(
                "Cannot open this file",
                f"{Path(path).name} is not a project (.livesketch), a video "
                f"({', '.join(VIDEO_SUFFIXES)}) or a sketch ({', '.join(SKETCH_SUFFIXES)}).")

    # -------------------------------------------------------------- saving
    def save(self) -> None:
        if self.window.document.path is None:
            self.save_as()
        else:
            self._save_in_background(self.window.document.path)

    def save_as(self) -> None:
        w = self.window
        suggested = str(w.document.path or Path(w.last_folder()) / "untitled.livesketch")
        path = self.dialogs.save_file(w, "Save project as", PROJECT_FILTER, suggested)
        if not path:
            return
        path = Path(path)
        if path.suffix.lower() != PROJECT_SUFFIX:
            path = path.with_name(path.name + PROJECT_SUFFIX)
        self._save_in_background(path.resolve())

    def _save_in_background(self, path: Path) -> None:
        """Write a copy of the project in a thread; the stack's clean state follows."""
        w = self.window
        if self.saving:
            return
        self.saving = True
        payload = save_worker.snapshot(w.document.project, path)
        document = w.document
        index = w.undo_stack.index()
        w.begin_busy(f"Saving {path.name}…")

        def done(_result) -> None:
            self.saving = False
            w.end_busy()
            if w.document is not document:
                return
            old_side = w.autosave_file()
            document.path = path
            if w.undo_stack.index() == index:
                w.undo_stack.setClean()
            if old_side != w.autosave_file():
                autosave.remove_autosave(old_side)
            autosave.remove_autosave(w.autosave_file())
            self.forget_restored()
            self.add_recent(path)
            w.update_title()
            w.status(f"Saved {path}")
            w.saved.emit(str(path))

        def failed(message: str) -> None:
            self.saving = False
            w.end_busy()
            w.error("Could not save the project",
                    f"{message}\n\nYour work is still open; try another folder.")

        w.track_task(run_in_background(lambda: save_worker.write_in_helper(payload), done,
                                       failed, f"saving {path.name}"))

    def save_now(self) -> bool:
        """Save on the UI thread (closing the window: nothing else happens meanwhile)."""
        w = self.window
        path = w.document.path
        if path is None:
            chosen = self.dialogs.save_file(w, "Save project as", PROJECT_FILTER,
                                            str(Path(w.last_folder()) / "untitled.livesketch"))
            if not chosen:
                return False
            path = Path(chosen)
            if path.suffix.lower() != PROJECT_SUFFIX:
                path = path.with_name(path.name + PROJECT_SUFFIX)
            path = path.resolve()
        try:
            save_project(w.document.project, path)
        except LiveSketchError as exc:
            w.error("Could not save the project", str(exc))
            return False
        autosave.remove_autosave(w.autosave_file())
        w.document.path = path
        w.undo_stack.setClean()
        self.forget_restored()
        self.add_recent(path)
        w.update_title()
        return True

    # -------------------------------------------------------------- autosave
    def autosave_now(self) -> None:
        """Write the side file if there are unsaved changes (the timer calls this)."""
        w = self.window
        if not w.is_modified() or self.saving or self.autosaving:
            return
        self.autosaving = True
        side = w.autosave_file()
        autosave.hold(side)  # a running window's side file is never offered as a crash's
        payload = save_worker.snapshot(w.document.project, side, autosave_of=w.document.path)

        def failed(message: str) -> None:
            self.autosaving = False
            w.status(f"Autosave failed: {message}")

        def written(_result) -> None:
            self.autosaving = False
            if not w.is_modified() or w.autosave_file() != side:
                autosave.remove_autosave(side)  # saved meanwhile: the side file is stale
            else:
                self.forget_restored()  # the restored work is in the new side file now
                w.status("Autosaved.")

        w.track_task(run_in_background(lambda: save_worker.write_in_helper(payload),
                                       written, failed, "autosave"))

    def offer_unsaved_restore(self) -> bool:
        """On start: each unsaved project a crash left behind is offered back, newest
        first, until one is restored (the others are offered on the next start).

        Returns True when the user chose to restore one (it opens in the background).
        """
        w = self.window
        leftovers = autosave.leftover_unsaved(w.autosave_dir)
        for k, side in enumerate(leftovers):
            which = "" if len(leftovers) == 1 else f" ({k + 1} of {len(leftovers)})"
            choice = self.dialogs.choose(
                w, "Restore unsaved work?",
                "Live Sketch did not close cleanly, and an unsaved project was autosaved"
                f"{which}. Restore it?", ["Restore", "Discard"])
            if choice != 0:
                autosave.remove_autosave(side)
                continue
            try:
                project, owner = autosave.read_autosave(side)
            except LiveSketchError as exc:
                w.error("Could not restore the autosaved project", str(exc))
                continue
            self._open_with_video(Document(project, path=owner), modified=True,
                                  restored=side)
            return True
        return False

    # -------------------------------------------------------------- recent files
    def recent(self) -> list[str]:
        value = self.window.settings.value("recent_files", [])
        if isinstance(value, str):
            value = [value]
        return [str(v) for v in (value or [])]

    def add_recent(self, path: Path) -> None:
        files = [str(path)] + [p for p in self.recent() if p != str(path)]
        self.window.settings.setValue("recent_files", files[:MAX_RECENT])
        self.window.settings.setValue("last_folder", str(Path(path).parent))
        self.window.rebuild_recent_menu()

    def forget_recent(self, path: Path) -> None:
        files = [p for p in self.recent() if p != str(path)]
        self.window.settings.setValue("recent_files", files)
        self.window.rebuild_recent_menu()
