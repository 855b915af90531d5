"""Motion extraction: the paper's interactive point tracker (Eq. 1-2, Figs. 4-6).

:class:`TrackerSession` is the entry point; the modules below it are functions over
numpy arrays: descriptors (SIFT of 9x9 patches), candidates (appearance search and
Lucas-Kanade), shortest_path (Eq. 1), ambiguity (Eq. 2).
"""

from livesketch.tracking.params import TrackerParams
from livesketch.tracking.session import TrackerSession, TrackResult

__all__ = ["TrackerParams", "TrackerSession", "TrackResult"]
