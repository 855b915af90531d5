"""The npz geometry export: exactly the documented arrays, consistent shapes, atomic writes."""

from __future__ import annotations

import numpy as np
import pytest

from livesketch.core.animation import AnimationGeometry
from livesketch.core.errors import ExportError
from livesketch.deform.animate import deform_animation
from livesketch.io.geometry_npz import ARRAYS, load_npz, save_npz

STROKES = [np.column_stack([np.linspace(0, 60, 20), 5 * np.sin(np.linspace(0, 3, 20))]),
           np.array([[30.0, 10.0], [31.0, 12.0]])]
HANDLES = np.array([[0.0, 0.0], [60.0, 5 * np.sin(3)]])


@pytest.fixture(scope="module")
def geometry():
    T = np.repeat(HANDLES[None], 5, 0) + np.arange(5)[:, None, None] * [[0, 0], [0, 3.0]]
    return deform_animation(STROKES, HANDLES, T, roles=["normal", "decoration"], fps=12,
                            vertex_budget=300)


def test_npz_has_exactly_the_documented_arrays(tmp_path, geometry):
    out = save_npz(geometry, tmp_path / "anim.npz")
    with np.load(out) as data:
        assert sorted(data.files) == sorted(ARRAYS)
        assert set(ARRAYS) == {"rest_points", "stroke_offsets", "frames", "mesh_vertices",
                               "mesh_triangles", "mesh_frames", "handle_vertices",
                               "handle_targets", "fps"}
        N, T, V, H = len(data["rest_points"]), 5, len(data["mesh_vertices"]), 2
        assert data["rest_points"].shape == (N, 2)
        assert data["stroke_offsets"].tolist()[0] == 0 and data["stroke_offsets"][-1] == N
        assert data["stroke_offsets"].shape == (3,)
        assert data["frames"].shape == (T, N, 2)
        assert data["mesh_triangles"].shape[1] == 3 and data["mesh_triangles"].max() < V
        assert data["mesh_frames"].shape == (T, V, 2)
        assert data["handle_vertices"].shape == (H,) and data["handle_vertices"].max() < V
        assert data["handle_targets"].shape == (T, H, 2)
        assert data["fps"].shape == () and float(data["fps"]) == 12.0
        assert np.array_equal(data["frames"][0], geometry.frames[0])
    assert [p.name for p in tmp_path.iterdir()] == ["anim.npz"]  # no temporary left


def test_round_trip(tmp_path, geometry):
    back = load_npz(save_npz(geometry, tmp_path / "a.npz"))
    for name in ARRAYS[:-1]:
        assert np.array_equal(getattr(back, name), getattr(geometry, name)), name
    assert back.fps == geometry.fps


def test_inconsistent_geometry_writes_nothing(tmp_path, geometry):
    bad = AnimationGeometry(rest_points=geometry.rest_points,
                            stroke_offsets=geometry.stroke_offsets,
                            frames=geometry.frames[:, :-1], fps=24.0, width=1, height=1)
    with pytest.raises(ExportError, match="frames must have shape"):
        save_npz(bad, tmp_path / "bad.npz")
    assert list(tmp_path.iterdir()) == []


def test_load_errors_are_clear(tmp_path):
    with pytest.raises(ExportError, match="no such file"):
        load_npz(tmp_path / "missing.npz")
    (tmp_path / "text.npz").write_text("hello")
    with pytest.raises(ExportError, match="not a readable npz"):
        load_npz(tmp_path / "text.npz")
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(ExportError, match="missing rest_points"):
        load_npz(tmp_path / "other.npz")
