"""Synthetic clips with exact ground truth, for the tracker's tests and benchmark.

A scene is a real photo background (bundled with scikit-image), a textured object that
moves and deforms non-rigidly, optionally an occluder sweeping over it, and optionally
two look-alike discs that cross each other (one passes in front of the other).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass
class Scene:
    """frames (T, H, W, 3) uint8; tracks (T, P, 2) ground truth (``tracks[0]`` are the
    query positions); visible (T, P) bool; lookalike: indices of the two crossing points."""

    frames: np.ndarray
    tracks: np.ndarray
    visible: np.ndarray
    lookalike: tuple[int, int] | None = None


def _photo(name: str, width: int, height: int) -> np.ndarray:
    from skimage import data

    img = getattr(data, name)()
    if img.ndim == 2:
        img = np.stack([img] * 3, axis=-1)
    return cv2.resize(img[..., :3], (width, height), interpolation=cv2.INTER_AREA)


def _busiest_patch(image: np.ndarray, size: int, height: int | None = None) -> np.ndarray:
    """The ``size`` x ``size`` crop (``size`` wide and ``height`` tall when given, both
    odd) with the most gradient energy (a well-textured part)."""
    height = size if height is None else height
    gray = cv2.cvtColor(image.astype(np.float32), cv2.COLOR_RGB2GRAY)
    energy = cv2.Sobel(gray, cv2.CV_32F, 1, 0) ** 2 + cv2.Sobel(gray, cv2.CV_32F, 0, 1) ** 2
    box = cv2.boxFilter(energy, -1, (size, height), normalize=False)
    hx, hy = size // 2, height // 2
    box = box[hy:box.shape[0] - hy, hx:box.shape[1] - hx]
    y, x = np.unravel_index(np.argmax(box), box.shape)
    return image[y:y + height, x:x + size].copy()


def _inverse_warp(t: int, n_frames: int, center0, velocity, amp: float, wave: float):
    """dst -> src map of the object at frame t (translation + a travelling sine wave)."""
    phase = 2 * np.pi * t / max(n_frames, 1)
    offset = np.asarray(center0) + np.asarray(velocity) * t

    def inv(x, y):
        u = x - offset[0]
        v = y - offset[1]
        su = u - amp * np.sin(wave * v + phase)
        sv = v - amp * np.sin(wave * u + 0.5 * phase)
        return su, sv  # object coordinates

    return inv


def object_clip(width: int = 192, height: int = 144, n_frames: int = 36, n_points: int = 8,
                occluder: bool = True, lookalikes: bool = True, seed: int = 0) -> Scene:
    """A deforming textured object over a photo, with an occluder and crossing look-alikes.

    The occluder (a flat gray bar) sweeps across the object's upper half and hides the
    points under it for about 7 frames. The look-alikes cross above it (y = 0.2 H), in
    the background, so the bar never covers them. The look-alikes are two discs with the same
    texture (one slightly marked) on crossing straight paths; the second passes in front.
    """
    rng = np.random.default_rng(seed)
    background = _photo("coffee", width, height).astype(np.float32)
    texture = _photo("astronaut", 256, 256).astype(np.float32)
    obj_r = 0.28 * min(width, height)
    center0 = np.array([0.35 * width, 0.5 * height])
    velocity = np.array([0.25 * width / n_frames, 0.0])
    amp, wave = 0.03 * obj_r, 2 * np.pi / obj_r
    # Query points spread over the object (object coordinates, then their frame-0 image).
    ang = rng.uniform(0, 2 * np.pi, n_points)
    rad = obj_r * np.sqrt(rng.uniform(0.05, 0.6, n_points))
    obj_pts = np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
    ys, xs = np.mgrid[0:height, 0:width].astype(np.float32)
    frames, tracks, visible = [], [], []
    la_texs = _lookalike_textures(texture)
    la_r = _disc_radius(width, height)
    la_start = np.array([[0.55 * width, 0.2 * height], [0.9 * width, 0.2 * height]])
    la_end = np.array([[0.9 * width, 0.2 * height], [0.55 * width, 0.2 * height]])
    bar_w = 0.1 * width
    # The bar covers a point for about 7 frames while it sweeps over the object.
    bar_speed = (bar_w + 8.0) / 7.0
    bar_x0 = center0[0] - obj_r - bar_w - 0.2 * n_frames * bar_speed
    for t in range(n_frames):
        inv = _inverse_warp(t, n_frames, center0, velocity, amp, wave)
        su, sv = inv(xs, ys)
        inside = su**2 + sv**2 < obj_r**2
        mapx = (su + 128).astype(np.float32)
        mapy = (sv + 128).astype(np.float32)
        obj = cv2.remap(texture, mapx, mapy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
        img = np.where(inside[..., None], obj, background)
        # Ground truth: forward-map the object points by fixed-point iteration on inv.
        pts = obj_pts + center0 + velocity * t
        for _ in range(30):
            su_p, sv_p = inv(pts[:, 0], pts[:, 1])
            pts = pts + (obj_pts - np.column_stack([su_p, sv_p]))
        vis = np.ones(len(pts), bool)
        if occluder:
            # A flat bar sweeping left to right over the object's upper half.
            bx = bar_x0 + bar_speed * t
            top, bottom = 0.3 * height, center0[1]
            cover = (xs > bx) & (xs < bx + bar_w) & (ys > top) & (ys < bottom)
            img = np.where(cover[..., None], 90.0, img)
            vis &= ~((pts[:, 0] > bx - 4) & (pts[:, 0] < bx + bar_w + 4)
                     & (pts[:, 1] > top - 4) & (pts[:, 1] < bottom + 4))
        all_pts = [pts]
        all_vis = [vis]
        if lookalikes:
            s = t / max(n_frames - 1, 1)
            cs = la_start + (la_end - la_start) * s
            for k in range(2):
                img = _draw_disc(img, xs, ys, cs[k], la_r, la_texs[k])
            la_vis = np.array([np.linalg.norm(cs[0] - cs[1]) > 2 * la_r - 4, True])
            all_pts.append(cs)
            all_vis.append(la_vis)
        frames.append(np.clip(img, 0, 255).astype(np.uint8))
        tracks.append(np.concatenate(all_pts))
        visible.append(np.concatenate(all_vis))
    look = (n_points, n_points + 1) if lookalikes else None
    return Scene(np.array(frames), np.array(tracks), np.array(visible), look)


def _lookalike_textures(texture: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two 32 x 32 disc textures, look-alike, not identical: the same busiest crop of
    ``texture``, the second with a dark mark in one quadrant of its centre."""
    plain = _busiest_patch(texture, 32)
    marked = plain.copy()
    marked[16 - 4:16, 16:16 + 4] *= 0.3
    return plain, marked


def _disc_radius(width: int, height: int) -> float:
    """The look-alike discs' radius: 8 px at 144 px high, growing with the frame."""
    return 8.0 * max(1.0, min(width, height) / 144.0)


def _draw_disc(img: np.ndarray, xs: np.ndarray, ys: np.ndarray, centre, radius: float,
               texture: np.ndarray) -> np.ndarray:
    """``img`` (H, W, 3) float with a disc of ``texture`` (32 x 32) at ``centre``."""
    u = xs - centre[0]
    v = ys - centre[1]
    disc = u**2 + v**2 < radius**2
    patch = cv2.remap(texture, (u + 16).astype(np.float32), (v + 16).astype(np.float32),
                      cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
    return np.where(disc[..., None], patch, img)


def bounce_clip(width: int = 320, height: int = 240, n_frames: int = 36,
                gap: float = 1.0) -> Scene:
    """Two look-alike discs that meet and turn back (a bounce: wing tips, hands).

    The discs of :func:`object_clip` (the second one marked) start at a quarter and three
    quarters of the width, move toward each other at constant speed until their centres
    are ``gap`` disc radii apart (at ``gap`` < 2 they overlap, the second in front), and
    go back the same way, over a still photo. Each must keep its identity: a tracker
    that reads the meeting as a crossing swaps them. The first disc is hidden where the
    second covers its centre (the centres within two radii less 4 px, as in
    :func:`object_clip`). ``lookalike`` is (0, 1).
    """
    background = _photo("coffee", width, height).astype(np.float32)
    textures = _lookalike_textures(_photo("astronaut", 256, 256).astype(np.float32))
    r = _disc_radius(width, height)
    y = 0.45 * height
    start = np.array([[0.25 * width, y], [0.75 * width, y]])
    meet = np.array([[0.5 * width - 0.5 * gap * r, y], [0.5 * width + 0.5 * gap * r, y]])
    ys, xs = np.mgrid[0:height, 0:width].astype(np.float32)
    half = (n_frames - 1) / 2.0
    frames, tracks, visible = [], [], []
    for t in range(n_frames):
        centres = start + (meet - start) * (1.0 - abs(t - half) / half)
        img = background
        for k in range(2):
            img = _draw_disc(img, xs, ys, centres[k], r, textures[k])
        frames.append(np.clip(img, 0, 255).astype(np.uint8))
        tracks.append(centres)
        visible.append([np.linalg.norm(centres[0] - centres[1]) > 2 * r - 4, True])
    return Scene(np.array(frames), np.array(tracks), np.array(visible, dtype=bool), (0, 1))


def translation_clip(width: int = 160, height: int = 120, n_frames: int = 20,
                     velocity=(1.5, 0.75)) -> tuple[np.ndarray, np.ndarray]:
    """A photo translated by ``velocity`` px per frame (bilinear resampling).

    Returns frames (T, H, W, 3) uint8 and the displacement per frame (T, 2).
    """
    photo = _photo("astronaut", 2 * width, 2 * height)
    shift = np.arange(n_frames)[:, None] * np.asarray(velocity, dtype=np.float64)[None, :]
    frames = []
    for dx, dy in shift:
        m = np.float32([[1, 0, dx - width / 2], [0, 1, dy - height / 2]])
        frames.append(cv2.warpAffine(photo, m, (width, height), flags=cv2.INTER_LINEAR))
    return np.array(frames), shift


def limb_clip(width: int = 320, height: int = 240, n_frames: int = 48, speed: float = 1.0,
              n_body_points: int = 6, seed: int = 0) -> Scene:
    """A textured body walking on two look-alike legs that swing and cross, with an
    occluder sweeping over the body: rotation, speed and look-alikes in one clip.

    The body, an ellipse of photo texture, moves right (0.16 of the frame's width over
    the clip at ``speed`` 1, so that at 3 it still ends inside the frame) and bobs. Its
    two legs hang from hips under it and carry the same texture (look-alikes); they swing
    35 degrees either way in opposite phase, two full swings per clip at ``speed`` 1, so
    their patches rotate by up to 70 degrees and the tips cross, the front leg hiding
    the back one's points. ``speed`` multiplies the motion and the swing rate. A flat
    bar sweeps over the body's upper half as in :func:`object_clip`.

    Points: ``n_body_points`` on the body, then two per leg (middle and tip): front leg
    first. ``lookalike`` is the pair of tips.
    """
    rng = np.random.default_rng(seed)
    background = _photo("coffee", width, height).astype(np.float32)
    texture = _photo("astronaut", 256, 256).astype(np.float32)
    axes = np.array([0.2 * width, 0.12 * height])
    center0 = np.array([0.24 * width, 0.4 * height])
    velocity = np.array([0.16 * width / n_frames, 0.0]) * speed
    bob = 0.02 * height
    omega = 2.0 * np.pi * 2.0 * speed / n_frames
    amp = np.deg2rad(35.0)
    hip_offsets = np.array([[-0.08 * width, 0.08 * height], [0.08 * width, 0.08 * height]])
    length, half_w = 0.32 * height, max(5.0, 0.03 * width)
    leg_tex = _busiest_patch(texture, 2 * int(half_w) + 1, 2 * (int(length) // 2) + 1)
    # Body points in body coordinates, inside 60% of the ellipse.
    ang = rng.uniform(0, 2 * np.pi, n_body_points)
    rad = 0.6 * np.sqrt(rng.uniform(0.05, 1.0, n_body_points))
    body_pts = np.column_stack([rad * np.cos(ang) * axes[0], rad * np.sin(ang) * axes[1]])
    leg_s = np.array([0.55, 0.9]) * length
    ys, xs = np.mgrid[0:height, 0:width].astype(np.float32)
    bar_w = 0.1 * width
    bar_speed = (bar_w + 8.0) / 7.0 * max(speed, 1.0)
    bar_x0 = center0[0] - axes[0] - bar_w
    frames, tracks, visible = [], [], []
    for t in range(n_frames):
        center = center0 + velocity * t + [0.0, bob * np.sin(omega * t)]
        img = background.copy()
        leg_pts, leg_masks = [], []
        # Back leg (index 1) first, then the front one over it.
        for k in (1, 0):
            theta = amp * np.sin(omega * t + (0.0 if k == 0 else np.pi))
            hip = center + hip_offsets[k]
            along = np.array([np.sin(theta), np.cos(theta)])  # down the leg
            across = np.array([np.cos(theta), -np.sin(theta)])
            s = (xs - hip[0]) * along[0] + (ys - hip[1]) * along[1]
            r = (xs - hip[0]) * across[0] + (ys - hip[1]) * across[1]
            inside = (s >= 0) & (s <= length) & (np.abs(r) <= half_w)
            patch = cv2.remap(leg_tex, (r + half_w).astype(np.float32), s.astype(np.float32),
                              cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
            img = np.where(inside[..., None], patch, img)
            leg_pts.append(hip[None] + leg_s[:, None] * along[None])
            leg_masks.append(inside)
        u, v = xs - center[0], ys - center[1]
        body = (u / axes[0]) ** 2 + (v / axes[1]) ** 2 < 1.0
        obj = cv2.remap(texture, (u + 128).astype(np.float32), (v + 128).astype(np.float32),
                        cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
        img = np.where(body[..., None], obj, img)
        bx = bar_x0 + bar_speed * t
        top, bottom = center0[1] - axes[1] - 4, center0[1]
        cover = (xs > bx) & (xs < bx + bar_w) & (ys > top) & (ys < bottom)
        img = np.where(cover[..., None], 90.0, img)
        pts = [center + body_pts]
        vis = [~((pts[0][:, 0] > bx - 4) & (pts[0][:, 0] < bx + bar_w + 4)
                 & (pts[0][:, 1] > top - 4) & (pts[0][:, 1] < bottom + 4))]
        front_pts, back_pts = leg_pts[1], leg_pts[0]  # drawn back first
        front_mask = cv2.dilate(leg_masks[1].astype(np.uint8), np.ones((5, 5), np.uint8))
        pts.append(front_pts)
        vis.append(np.ones(2, bool))
        pix = np.clip(np.rint(back_pts).astype(int), 0, [width - 1, height - 1])
        pts.append(back_pts)
        vis.append(front_mask[pix[:, 1], pix[:, 0]] == 0)
        frames.append(np.clip(img, 0, 255).astype(np.uint8))
        pts, vis = np.concatenate(pts), np.concatenate(vis)
        # A point that leaves the frame is not visible (up to speed 3, none does).
        vis &= (pts[:, 0] >= 0) & (pts[:, 0] <= width - 1) & (pts[:, 1] >= 0) \
            & (pts[:, 1] <= height - 1)
        tracks.append(pts)
        visible.append(vis)
    tips = (n_body_points + 1, n_body_points + 3)
    return Scene(np.array(frames), np.array(tracks), np.array(visible), tips)
