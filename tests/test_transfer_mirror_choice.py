"""The mirrored match: measured both ways, forced on request (the undecided case, on
real drawings, is in test_ui_flip_mirror.py)."""

from __future__ import annotations

import numpy as np

from livesketch.transfer.mapping import transfer_points


def _boot(n: int = 120) -> np.ndarray:
    """An asymmetric outline (a boot: the toe points right), closed, (n, 2)."""
    corners = np.array([[0, 0], [30, 0], [30, 60], [80, 60], [80, 90], [0, 90]], float)
    t = np.linspace(0, len(corners), n, endpoint=False)
    i = t.astype(int)
    f = (t - i)[:, None]
    return corners[i] * (1 - f) + corners[(i + 1) % len(corners)] * f


def test_a_drawing_facing_the_other_way_takes_the_mirror_clearly():
    video = _boot()
    drawing = video * (-1, 1) + (100, 0)  # the boot's toe points left
    toe = np.array([[78.0, 75.0]])
    t = transfer_points(video, drawing, toe)
    assert t.mirrored and not t.mirror_undecided
    assert t.costs["mirrored"] < 0.85 * t.costs["direct"]
    np.testing.assert_allclose(t.sketch_points, [[22.0, 75.0]], atol=1.5)
    forced = transfer_points(video, drawing, toe, mirror=False)
    assert not forced.mirrored
    assert forced.sketch_points[0, 0] > 22.0 + 10  # the direct match puts it elsewhere

