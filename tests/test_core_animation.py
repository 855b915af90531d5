"""The geometry contract: canvas fitting, and atomic writes keep ordinary file modes."""

from __future__ import annotations

import os

import numpy as np
import pytest

from livesketch.core.animation import AnimationGeometry, fit_canvas
from livesketch.core.atomic import atomic_path, atomic_write_text


def geometry(frames: np.ndarray, width=100.0, height=50.0) -> AnimationGeometry:
    rest = frames[0]
    return AnimationGeometry(rest, np.array([0, len(rest)]), frames, 24.0, width, height,
                             widths=np.array([4.0]),
                             mesh_vertices=rest.copy(), mesh_frames=frames.copy(),
                             handle_vertices=np.array([0]), handle_targets=frames[:, :1].copy())


def test_an_animation_inside_its_canvas_is_left_alone():
    frames = np.array([[[10.0, 10.0], [50.0, 20.0]], [[12.0, 11.0], [60.0, 30.0]]])
    g = geometry(frames)
    fitted, offset = fit_canvas(g, margin=1.0)
    assert fitted is g and offset.tolist() == [0.0, 0.0]


def test_an_animation_that_leaves_the_canvas_gets_a_canvas_that_holds_it():
    frames = np.array([[[10.0, 10.0], [50.0, 20.0]], [[-30.0, 11.0], [160.0, 45.0]]])
    g, offset = fit_canvas(geometry(frames), margin=1.0)
    pad = 1.0 + 2.0  # margin + half the stroke width
    assert g.width == pytest.approx(160.0 + pad - (-30.0 - pad))
    assert g.height == pytest.approx(50.0)  # y never left [0, 50] beyond the pad
    shift = np.array([30.0 + pad, 0.0])
    np.testing.assert_allclose(offset, shift)
    np.testing.assert_allclose(g.frames, frames + shift)
    np.testing.assert_allclose(g.rest_points, frames[0] + shift)
    np.testing.assert_allclose(g.mesh_frames, frames + shift)
    np.testing.assert_allclose(g.handle_targets, frames[:, :1] + shift)
    everything = g.frames.reshape(-1, 2)
    assert (everything >= pad - 1e-9).all() and (everything <= (g.width, g.height)).all()


def test_atomic_writes_give_ordinary_file_modes(tmp_path):
    mask = os.umask(0o022)
    os.umask(mask)
    path = tmp_path / "out.txt"
    atomic_write_text(path, "hello")
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask


def test_atomic_path_leaves_nothing_when_the_writer_fails(tmp_path):
    path = tmp_path / "out.bin"
    path.write_bytes(b"old")
    with pytest.raises(RuntimeError), atomic_path(path) as tmp:
        tmp.write_bytes(b"half")
        raise RuntimeError("disk on fire")
    assert path.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.bin"]
