"""A plain text progress bar on stderr for the command line."""

from __future__ import annotations

import sys
import time


class ProgressBar:
    """Callable progress reporter: ``bar(done, total)``; prints at most ~10 times a second.

    Parameters
    ----------
    label : str
        What is being done ("tracking", "deforming", ...).
    stream : file, optional
        Where to print; stderr by default. Nothing is drawn when it is not a terminal,
        except one final line, so logs stay readable.
    """

    def __init__(self, label: str, stream=None) -> None:
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self._last = 0.0
        self._tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self._finished = False

    def __call__(self, done: float, total: float) -> None:
        now = time.monotonic()
        if done < total and now - self._last < 0.1:
            return
        self._last = now
        frac = 0.0 if total <= 0 else min(1.0, done / total)
        if self._tty:
            filled = int(round(30 * frac))
            bar = "#" * filled + "-" * (30 - filled)
            self.stream.write(f"\r{self.label:<12} [{bar}] {100 * frac:5.1f}%")
            self.stream.flush()
        if done >= total and not self._finished:
            self._finished = True
            if self._tty:
                self.stream.write("\n")
            else:
                self.stream.write(f"{self.label}: done\n")
            self.stream.flush()
