"""A control point between two layers' meshes (inside the drawing, on neither layer)."""

from __future__ import annotations

import numpy as np
import pytest

from livesketch.core.errors import DeformError
from livesketch.deform.animate import deform_animation

# Two strokes 8 units apart, each its own layer: each mesh reaches 2.5 units from its
# stroke (2.5% of the drawing's diagonal), so y = 4 lies 1.5 units outside both.
STROKES = [np.column_stack([np.linspace(0, 100, 21), np.zeros(21)]),
           np.column_stack([np.linspace(0, 100, 21), np.full(21, 8.0)])]
LAYERS = [0, 1]


def _run(handles, targets):
    return deform_animation(STROKES, handles, targets, layers=LAYERS, joints=None,
                            widths=[1.0, 1.0])


def test_a_point_just_between_the_layers_drives_the_nearest_and_translation_is_exact():
    handles = np.array([[10.0, 0.0], [90.0, 8.0], [50.0, 4.0]])
    shift = np.array([5.0, -3.0])
    targets = np.stack([handles, handles + shift, handles + 2 * shift])
    geo = _run(handles, targets)
    for t in range(3):
        np.testing.assert_allclose(geo.frames[t], geo.rest_points + t * shift, atol=1e-9)


def test_a_point_far_from_every_layer_is_still_refused():
    handles = np.array([[10.0, 0.0], [90.0, 8.0], [50.0, 40.0]])
    with pytest.raises(DeformError, match=r"control point 2 at \(50.0, 40.0\) lies outside"):
        _run(handles, handles[None])
