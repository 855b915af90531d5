"""Compact number text for the vector formats: a few characters per coordinate matter at 1 MB."""

from __future__ import annotations

import numpy as np


def grid_integers(values: np.ndarray, step: float) -> np.ndarray:
    """Round values to multiples of ``step`` and return the multiples as int64.

    Parameters
    ----------
    values : ndarray, any shape
    step : float
        Rounding step (the precision option), > 0.

    Returns
    -------
    ndarray of int64, same shape

    Raises
    ------
    ExportError
        When a multiple does not fit exactly in 53 bits (a tiny step on large values).
    """
    scaled = np.rint(np.asarray(values, dtype=np.float64) / step)
    if scaled.size and not np.abs(scaled).max() < 2.0**53:  # past it int64 and float differ
        from livesketch.core.errors import ExportError

        raise ExportError(
            f"coordinates up to {np.abs(values).max():g} cannot be written at a precision "
            f"of {step:g}: choose a coarser precision")
    return scaled.astype(np.int64)


def format_grid_values(ints: np.ndarray, step: float) -> list[str]:
    """Shortest decimal text of ``ints * step``, one string per element (flattened).

    Parameters
    ----------
    ints : ndarray of int, any shape
    step : float

    Returns
    -------
    list of str
        ``"12.3"``, ``"-0.5"``, ``"7"`` (no trailing ``.0``).
    """
    # Rounding to 9 decimals removes binary noise such as 0.30000000000000004 before repr.
    vals = np.round(np.asarray(ints, dtype=np.float64).ravel() * step, 9).tolist()
    return [f"{v:.15g}" for v in vals]


def join_signed(numbers: list[str]) -> str:
    """Join numbers for SVG path data: a minus sign already separates, so no space before it."""
    return " ".join(numbers).replace(" -", "-")


def format_number(value: float, decimals: int = 6) -> str:
    """Short decimal text of one number, rounded to ``decimals`` places (no trailing ``.0``)."""
    return f"{round(float(value), decimals):.15g}"
