"""The Qt application (see :func:`livesketch.ui.app.run_app`).

``main_window`` assembles the panes, timeline, menus and undo stack; ``projects`` holds
New / Open / Save / autosave; ``workflow`` turns the video pane's point tool into core
commands and tracking jobs; ``tracking_runner`` runs those jobs off the UI thread (in the
helper process of ``tracking_jobs``); ``save_worker`` writes project files in a helper
process. ``tracking_jobs``, ``save_worker`` and ``autosave`` import no Qt, so the helper
processes start without it.

The sketch half: ``sketch_panel`` (tool buttons, pen, rigidity slider, layers, motion
and canvas panel) around ``sketch_pane`` (the drawing, overlays and the preview painted
with ``render.paint_frame``); ``sketch_tools`` turns pointer input into one core command
per drag (``stroke_geometry`` smooths strokes and finds the strokes a brush covers);
``outline_tool`` is the video pane's outline pen; ``sketch_workflow`` runs Map Points
and keeps the ``preview_engine`` (the rig, rebuilt only when needed, frames solved on
demand, the slider's low-rank rigidity path) in step with the model; ``export_dialog``
writes every format in a worker thread.
"""
