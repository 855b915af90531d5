"""Error types with messages meant for the user.

Every error the program raises on bad input derives from :class:`LiveSketchError`, so
the command line and the app can show ``str(error)`` as-is, never a traceback.
"""

import errno


class LiveSketchError(Exception):
    """Base class: the message is plain words a user can act on."""


class ProjectError(LiveSketchError):
    """A project file is missing, malformed, or of a version this program cannot read."""


class VideoError(LiveSketchError):
    """A video is missing, unreadable, truncated, empty or of an unsupported kind."""


class SketchError(LiveSketchError):
    """A sketch (SVG or Quick, Draw! file) is invalid, empty or too large."""


class PointsError(LiveSketchError):
    """A points, motion or targets file is malformed or does not fit its video / sketch."""


class TrackingError(LiveSketchError):
    """Tracking cannot run on the given points and video."""


class DeformError(LiveSketchError):
    """The drawing cannot be meshed or deformed with the given handles."""


class TransferError(LiveSketchError):
    """Control points cannot be carried from the video onto the sketch."""


class ExportError(LiveSketchError):
    """An animation cannot be written to the requested file."""


class Cancelled(LiveSketchError):  # noqa: N818 - reads better at the call sites
    """The user cancelled a long operation; nothing was written."""


def describe_os_error(exc: OSError) -> str:
    """An OS error in words a user can act on (a full disk, a read-only folder ...)."""
    if exc.errno == errno.ENOSPC:
        return "the disk is full (no space left on device)"
    if exc.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
        return "permission denied (the folder is read-only or not yours)"
    return exc.strerror or str(exc)
