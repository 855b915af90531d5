"""Live Sketch: video-driven dynamic deformation of static drawings (CHI 2018)."""

__version__ = "0.1.0"
