"""Enclosed areas holding a handle are meshed, and touching strokes move together."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import shared_data_or_skip

from livesketch.cli import main
from livesketch.core.errors import DeformError
from livesketch.deform.animate import build_rig, deform_animation, stroke_points
from livesketch.deform.locate import locate
from livesketch.deform.mesh import build_mesh
from livesketch.deform.rig import precompute
from livesketch.deform.strokes import contact_triangles

# A colleague's repro: a closed 36-point ring and an inner stroke; handle 1 is inside the
# ring but on neither stroke, and was rejected as "outside every mesh".
_TH = np.linspace(0, 2 * np.pi, 36, endpoint=False)
RING = np.column_stack([100 + 60 * np.cos(_TH), 100 + 60 * np.sin(_TH)])
INNER = np.array([[90.0, 90.0], [110.0, 110.0]])
HANDLES = np.array([[100.0, 100.0], [99.1, 107.4], [60.0, 100.0]])


def euler(V, F) -> int:
    """V - E + F: 1 for a disc, 0 for a ring (one hole)."""
    e = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    return len(V) - len(np.unique(e, axis=0)) + len(F)


def moving_targets(frames=4):
    T = np.repeat(HANDLES[None], frames, axis=0).copy()
    T[:, 1, 0] += 5.0 * np.arange(frames)
    return T


def test_handle_inside_a_closed_ring_is_meshed_by_deform_animation():
    T = moving_targets()
    g = deform_animation([RING, INNER], HANDLES, T, closed=[True, False])
    assert g.n_frames == 4
    # the handle is met on every frame (it rides on a mesh triangle, exactly)
    tri, bary = locate(g.mesh_vertices, g.mesh_triangles, HANDLES)
    assert (tri >= 0).all()
    for f in range(4):
        got = np.einsum("hk,hkd->hd", bary, g.mesh_frames[f][g.mesh_triangles[tri]])
        assert np.abs(got - T[f]).max() < 1e-6


def test_handle_inside_a_closed_ring_build_rig_and_precompute():
    rig, _ = build_rig([RING, INNER], HANDLES, closed=[True, False])
    assert np.abs(rig.handle_positions(rig.solve(HANDLES)) - HANDLES).max() < 1e-9
    V, F = build_mesh([RING, INNER], closed=[True, False], fill_points=HANDLES)
    assert euler(V, F) == 1  # the ring's inside is filled: one disc
    rig = precompute(V, F, HANDLES, strokes=[RING, INNER], closed=[True, False])
    assert np.abs(rig.handle_positions(rig.solve(HANDLES)) - HANDLES).max() < 1e-9


def test_a_ring_with_points_on_its_rim_only_is_meshed_filled():
    # Control point transfer puts points on the outline: the inside must still be mesh
    # (it was a hole: any enclosed area over (6r)^2 holding no point stayed open).
    rim = RING[[0, 12, 24]]
    rig, _ = build_rig([RING], rim, closed=[True])
    V, F = rig.layers[0].V, rig.layers[0].F
    assert euler(V, F) == 1  # a disc, not a ring
    assert locate(V, F, np.array([[100.0, 100.0], [80.0, 115.0]]))[0].min() >= 0
    V, F = build_mesh([RING, INNER], closed=[True, False])
    assert euler(V, F) == 1  # no fill points needed


def test_holes_on_request_and_precompute_says_why():
    V, F = build_mesh([RING, INNER], closed=[True, False], max_fill_area=(6 * 5.0) ** 2)
    assert euler(V, F) == 0  # a large enclosed area without a handle stays a hole
    with pytest.raises(DeformError, match=r"control point 1 at \(99\.1, 107\.4\) lies in an "
                                          r"enclosed area .* fill points"):
        precompute(V, F, HANDLES)


def test_handle_inside_a_closed_ring_through_the_deform_command(tmp_path):
    ring_d = "M " + " L ".join(f"{x:.6f} {y:.6f}" for x, y in RING) + " Z"
    svg = (f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 200 200" width="200" '
           f'height="200"><path d="{ring_d}" stroke="#000" stroke-width="2" fill="none"/>'
           '<path d="M 90 90 L 110 110" stroke="#000" stroke-width="2" fill="none"/></svg>')
    (tmp_path / "s.svg").write_text(svg)
    T = moving_targets(3)
    doc = {"fps": 12, "points": [{"id": h, "rest": HANDLES[h].tolist(),
                                  "track": T[:, h].tolist()} for h in range(3)]}
    (tmp_path / "t.json").write_text(json.dumps(doc))
    out = tmp_path / "a.npz"
    assert main(["deform", str(tmp_path / "s.svg"), "--targets", str(tmp_path / "t.json"),
                 "--out", str(out)]) == 0
    with np.load(out) as d:
        V, F, frames = d["mesh_vertices"], d["mesh_triangles"], d["mesh_frames"]
    tri, bary = locate(V, F, HANDLES)
    assert (tri >= 0).all()
    got = np.einsum("hk,hkd->hd", bary, frames[2][F[tri]])
    assert np.abs(got - T[2]).max() < 1e-6


def test_openmoji_heart_with_handles_inside_meshes_filled():
    path = shared_data_or_skip("sketches/openmoji/2764_heart.svg")
    from livesketch.io.svg_import import load_svg

    sk = load_svg(path)
    strokes = [np.asarray(s.points, dtype=np.float64) for s in sk.strokes]
    closed = [bool(s.closed) for s in sk.strokes]
    inside = np.array([[36.0, 30.0], [26.0, 24.0], [46.0, 24.0], [36.0, 45.0]])
    rig, _ = build_rig(strokes, inside, closed=closed, vertex_budget=600)
    L = rig.layers[0]
    assert euler(L.V, L.F) == 1  # a filled heart, not a ring
    assert (locate(L.V, L.F, inside)[0] >= 0).all()


def test_contact_triangles_tie_a_touching_end_and_a_shared_end():
    a = np.array([[0.0, 0.0], [10.0, 0.0], [20.0, 0.0]])
    b = np.array([[10.0, 1.0], [10.0, 11.0]])  # starts 1 unit above a's middle
    c = np.array([[20.0, 0.0], [30.0, 0.0]])  # shares a's last point
    tris = contact_triangles([a, b, c], [False, False, False], reach=2.0)
    rows = {tuple(t) for t in tris.tolist()}
    # b's first sample (3) in the frame of a's nearest segment; a's middle (1) on b's
    assert (3, 0, 1) in rows or (3, 1, 2) in rows
    assert (1, 3, 4) in rows
    # a's end (2) and c's start (5) coincide: both tied to c's far end (6) and a's
    # neighbour (1) (and symmetrically to a's far end and c's neighbour)
    assert {(2, 6, 1), (5, 6, 1)} <= rows
    assert {(5, 1, 6), (2, 1, 6)} <= rows
    assert contact_triangles([a, b], [False, False], reach=0.5).shape == (0, 3)


def l_shape():
    """Two strokes meeting at a corner, drawn separately (an outline and a fin)."""
    arm = np.column_stack([np.linspace(0.0, 100.0, 30), np.zeros(30)])
    fin = np.column_stack([np.full(30, 101.0), np.linspace(1.5, 80.0, 30)])
    return [arm, fin]


@pytest.mark.parametrize("handles", [[[0.0, 0.0], [101.0, 80.0]],
                                     [[10.0, 0.0], [90.0, 0.0], [101.0, 80.0]]])
def test_touching_strokes_stay_together_when_the_mesh_bends(handles):
    strokes = l_shape()
    H = np.array(handles)
    frames = 5
    T = np.repeat(H[None], frames, axis=0).copy()
    for f in range(frames):  # swing the fin's handle about the corner, hold the arm's
        a = 0.8 * f / (frames - 1)
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        T[f, -1] = (H[-1] - [100.0, 0.0]) @ R.T + [100.0, 0.0]
    rig, info = build_rig(strokes, H, joints=None, vertex_budget=700)
    rest_gap = np.linalg.norm(strokes[0][-1] - strokes[1][0])
    worst = 0.0
    for f in range(frames):
        U = rig.solve(T[f])
        end_arm = stroke_points(rig, info, U, 0)[-1]
        start_fin = stroke_points(rig, info, U, 1)[0]
        worst = max(worst, float(np.linalg.norm(end_arm - start_fin)))
    # without contact triangles each stroke keeps its own shape and they drift apart
    # (to 2.5 and 23 units here)
    assert worst < rest_gap + 0.1


def test_precompute_ties_touching_strokes_unless_told_not_to():
    strokes = l_shape()
    V, F = build_mesh(strokes, vertex_budget=500)
    H = np.array([[0.0, 0.0], [101.0, 80.0]])
    contact_group = 2 + len(strokes)  # after the mesh, the links and one group per stroke
    tied = precompute(V, F, H, strokes=strokes).tiers[0].system
    assert np.count_nonzero(tied.groups == contact_group) >= 2
    untied = precompute(V, F, H, strokes=strokes, contact_radius=0.0).tiers[0].system
    assert np.count_nonzero(untied.groups == contact_group) == 0


def test_a_layer_holding_part_of_an_outline_gets_its_share_of_the_inside():
    # The layer brush painted the left half of a one-path ring into layer 1: each half
    # alone encloses nothing, yet the handles inside the ring must ride on a mesh (it was
    # "outside every mesh"), each on the layer whose half is nearer.
    half = np.linspace(0.5 * np.pi, 1.5 * np.pi, 19)  # the pieces share their ends
    left = np.column_stack([100 + 60 * np.cos(half), 100 + 60 * np.sin(half)])
    right = np.column_stack([100 - 60 * np.cos(half), 100 - 60 * np.sin(half)])
    inside = np.array([[75.0, 100.0], [125.0, 100.0], [90.0, 60.0], [110.0, 140.0]])
    rig, info = build_rig([left, right], inside, layers=[1, 0])
    left_layer, right_layer = info["layer_ids"].index(1), info["layer_ids"].index(0)
    assert [a.layer for a in rig.anchors] == [left_layer, right_layer, left_layer,
                                              right_layer]
    for L in rig.layers:
        assert euler(L.V, L.F) == 1  # each half is a filled half disc, not an arc
    assert len(info["joints"]) >= 1  # the halves overlap where the ring was cut
    T = inside @ np.array([[0.0, -1.0], [1.0, 0.0]]).T + [200.0, 0.0]  # a quarter turn
    U = rig.solve(T)
    assert np.abs(rig.handle_positions(U) - T).max() < 1e-9
    assert rig.joint_gaps(U).max() < 1e-9
    # a decoration span of the outline closes the inside too, and takes no part of it
    g = build_rig([left, right], inside[1:2], roles=["decoration", "normal"])[0]
    assert euler(g.layers[0].V, g.layers[0].F) == 1
    assert locate(g.layers[0].V, g.layers[0].F, np.array([[110.0, 100.0]]))[0][0] >= 0
