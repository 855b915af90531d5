"""The ranges export settings must lie in, shared by the command line, the app's Export
dialog (through :func:`livesketch.io.writers.options.validate_options`) and the project
loader (a project's stored export block). Each bound is what a format can hold or what
an export can finish; docs/formats.md lists them.
"""

from __future__ import annotations

#: Output frame rates: a GIF frame lasts at most 655.35 s (16-bit centiseconds), and
#: past 1000 fps no player shows the frames.
MIN_FPS = 0.1
MAX_FPS = 1000.0
#: Playback speed factor.
MIN_SPEED = 0.01
MAX_SPEED = 100.0
#: Every source frame shown at its rate times the speed (a GIF drops frames past 50 fps).
MAX_PLAYBACK_FPS = MAX_FPS * MAX_SPEED
#: Play count: a GIF's loop extension holds 16 bits.
MAX_LOOP = 65535
#: SVG / Lottie rounding step in sketch units: coordinates are whole multiples of it,
#: which must stay exact in a 64-bit float (below 2^53).
MIN_PRECISION = 1e-4
MAX_PRECISION = 100.0
#: Output pixels per sketch unit.
MIN_SCALE = 1e-3
MAX_SCALE = 1e3
#: Frames one export writes (frame range, fps and MP4 loop count together).
MAX_OUTPUT_FRAMES = 100_000
#: Largest output side in pixels: beyond it a frame takes gigabytes, and Qt images,
#: video encoders and browsers refuse or fail on it anyway.
MAX_OUTPUT_PX = 16384
