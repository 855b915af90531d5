"""The Qt application (see :func:`livesketch.ui.app.run_app`).

``main_window`` assembles the panes, timeline, menus and undo stack; ``projects`` holds
New / Open / Save / autosave; ``workflow`` turns the video pane's point tool into core
commands and tracking jobs; ``tracking_runner`` runs those jobs off the UI thread (in the
helper process of ``tracking_jobs``); ``save_worker`` writes project files in a helper
process. ``tracking_jobs``, ``save_worker`` and ``autosave`` import no Qt, so the helper
processes start without it.
"""
