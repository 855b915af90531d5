"""The limb clip of the tracking benchmark (``synthetic.limb_clip``): its ground truth is
where the drawn body and legs are, the legs turn and cross, and the back leg's points are
hidden exactly while the front leg covers them."""

import numpy as np
import pytest

from livesketch.tracking.synthetic import _photo, limb_clip

N_BODY = 6


@pytest.fixture(scope="module", params=[1.0, 2.0, 3.0])
def scene(request):
    return request.param, limb_clip(320, 240, n_frames=48, speed=request.param,
                                    n_body_points=N_BODY)


def test_layout_and_the_look_alike_tips(scene):
    _, sc = scene
    assert sc.frames.shape == (48, 240, 320, 3) and sc.frames.dtype == np.uint8
    assert sc.tracks.shape == (48, N_BODY + 4, 2) and sc.visible.shape == (48, N_BODY + 4)
    assert sc.lookalike == (N_BODY + 1, N_BODY + 3)
    # Every point is visible at the query frame, and every point stays in the frame.
    assert sc.visible[0].all()
    assert (sc.tracks >= 0).all() and (sc.tracks[..., 0] <= 319).all()
    assert (sc.tracks[..., 1] <= 239).all()


def test_body_points_move_with_the_body(scene):
    speed, sc = scene
    # A rigid translation with a vertical bob: the x motion is the same for every body
    # point, 0.16 of the frame's width over the clip at speed 1.
    dx = sc.tracks[:, :N_BODY, 0] - sc.tracks[0, :N_BODY, 0]
    np.testing.assert_allclose(dx, dx[:, :1].repeat(N_BODY, axis=1), atol=1e-9)
    np.testing.assert_allclose(dx[-1, 0], 0.16 * 320 / 48 * 47 * speed, rtol=1e-9)
    # Some are under the sweeping bar for a while, and none for the whole clip.
    hidden = ~sc.visible[:, :N_BODY]
    assert hidden.any() and not hidden.all(axis=0).any()


def test_leg_points_turn_about_their_hips_and_the_tips_cross(scene):
    _, sc = scene
    mid, tip = sc.tracks[:, N_BODY::2], sc.tracks[:, N_BODY + 1::2]  # (T, 2 legs, 2)
    # Middle and tip lie on one line from the hip: the leg's direction turns by up to
    # 35 degrees either way.
    direction = tip - mid
    angle = np.degrees(np.arctan2(direction[..., 0], direction[..., 1]))
    assert angle.max() == pytest.approx(35.0, abs=1.5)
    assert angle.min() == pytest.approx(-35.0, abs=1.5)
    # The legs swing in opposite phase and their tips change sides.
    side = np.sign(tip[:, 0, 0] - tip[:, 1, 0])
    assert (side > 0).any() and (side < 0).any()


def test_the_back_leg_is_hidden_where_the_front_leg_covers_it(scene):
    _, sc = scene
    front = sc.visible[:, N_BODY:N_BODY + 2]
    back = sc.visible[:, N_BODY + 2:]
    assert front.all()
    assert (~back).any() and back.mean() > 0.5
    # Hidden back-leg points are within the front leg's width of its axis.
    hip_line = sc.tracks[:, N_BODY + 1] - sc.tracks[:, N_BODY]
    unit = hip_line / np.linalg.norm(hip_line, axis=1, keepdims=True)
    for k in range(2):
        p = sc.tracks[:, N_BODY + 2 + k] - sc.tracks[:, N_BODY]
        off_axis = np.abs(p[:, 0] * unit[:, 1] - p[:, 1] * unit[:, 0])
        assert np.all(off_axis[~back[:, k]] <= 9.6 + 2.0 + 1.0)  # half width, dilation


def test_leg_points_sit_on_leg_texture_not_background(scene):
    _, sc = scene
    # The background photo is still: a visible leg point on a pixel the photo shows
    # unchanged would be off its leg (each is drawn over the photo, in front of it).
    background = _photo("coffee", 320, 240)
    legs = sc.tracks[:, N_BODY:]
    pix = np.rint(legs).astype(int)
    t = np.arange(len(sc.frames))[:, None]
    drawn = sc.frames[t, pix[..., 1], pix[..., 0]].astype(int)
    same = np.all(drawn == background[pix[..., 1], pix[..., 0]].astype(int), axis=-1)
    assert not same[sc.visible[:, N_BODY:]].any()
    # And a point 3 leg half-widths beside a tip, across the leg, is on the photo most
    # of the time (the body, the other leg and the bar cover it now and then).
    tip, mid = sc.tracks[:, N_BODY + 1], sc.tracks[:, N_BODY]
    along = (tip - mid) / np.linalg.norm(tip - mid, axis=1, keepdims=True)
    aside = np.rint(tip + 3 * 9.6 * np.column_stack([along[:, 1], -along[:, 0]])).astype(int)
    aside = np.clip(aside, 0, [319, 239])
    off = sc.frames[np.arange(len(sc.frames)), aside[:, 1], aside[:, 0]]
    assert np.mean(np.all(off == background[aside[:, 1], aside[:, 0]], axis=-1)) > 0.5
