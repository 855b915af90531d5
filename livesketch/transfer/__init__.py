"""Control-point transfer: object and sketch outlines, shape-context correspondence,
mean-value mapping of the points onto the drawing, and motion retargeting.

Functions over numpy arrays; they know nothing of the document model.
"""

from livesketch.transfer.mapping import PointTransfer, transfer_points
from livesketch.transfer.retarget import retarget
from livesketch.transfer.sketch_contour import sketch_contour
from livesketch.transfer.video_contour import ObjectContour, drawn_contour, video_object_contour

__all__ = [
    "ObjectContour",
    "PointTransfer",
    "drawn_contour",
    "retarget",
    "sketch_contour",
    "transfer_points",
    "video_object_contour",
]
