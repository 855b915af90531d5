"""Make the bundled example: a textured fish swimming in a pond, its sketch and its points.

Run ``python examples/make_example.py`` to (re)write ``examples/fish/``:

- ``video.mp4``: 72 frames, 480x320, 24 fps, H.264 (yuv420p). A procedurally painted,
  textured fish (scales, spots, striped fins, an eye) swims slowly to the right over a
  textured pond floor; its body bends in a travelling wave whose amplitude grows toward the
  tail, so the tail beats while the head barely moves (carangiform swimming).
- ``sketch.svg``: a hand-written line drawing of the same fish (body, tail, fins, eye,
  gill, mouth and a few decorations), in a viewBox the size of the fish.
- ``points.json``: control points on frame 0 at textured places of the fish (DESIGN.md
  format).

``--ground-truth gt.json`` also writes the exact position of every control point on every
frame, in the ``motion.json`` format of DESIGN.md (all visible, cost 0), for tests of the
tracker. Everything is seeded: the frames are the same on every run (the encoded bytes may
differ between ffmpeg builds). Nothing here comes from third-party media.

The fish is painted once, at rest, into an RGBA "atlas" in body coordinates ``(u, v)``
(u along the body toward the snout, v down, origin at the body's centre). Frame ``t``
shows the atlas through the bending map

    F_t(u, v) = T_t + R(phi_t) [C_t(u) + v N_t(u)],   C_t(u) = (u, w(u, t)),

with ``N_t`` the unit normal of the backbone ``C_t`` (so the tail turns as it bends rather
than shearing); each output pixel finds its ``(u, v)`` by a few Newton-like steps.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import cv2
import imageio_ffmpeg
import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from livesketch.core.atomic import atomic_path, atomic_write_text  # noqa: E402

WIDTH, HEIGHT, FPS, FRAMES = 480, 320, 24.0, 72
SEED = 2018

# Atlas: body coordinates u in [-U0, ATLAS_W - U0), v in [-V0, ATLAS_H - V0).
U0, V0 = 160, 92
ATLAS_W, ATLAS_H = 290, 170
SNOUT_U, TAIL_TIP_U = 106.0, -150.0
SUPERSAMPLE = 3

#: Control points (body coordinates) at textured, cornery places of the fish.
CONTROL_POINTS = [
    ("mouth", (99.0, 6.0)),
    ("eye", (72.0, -12.0)),
    ("dorsal fin tip", (2.0, -77.0)),
    ("pectoral fin", (14.0, 24.0)),
    ("body spot", (-12.0, -14.0)),
    ("tail base", (-90.0, 0.0)),
    ("upper tail lobe", (-132.0, -36.0)),
    ("lower tail lobe", (-133.0, 35.0)),
]


# -- motion ----------------------------------------------------------------------------------

def wave(u: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """Backbone displacement ``w(u, t)`` and its slope ``dw/du`` (t in seconds).

    Amplitude grows from ~2 px at the head to ~27 px at the tail tip; the wave travels
    from head to tail at 1.25 beats per second.
    """
    s = np.clip((SNOUT_U - u) / (SNOUT_U - TAIL_TIP_U), 0.0, 1.2)  # 0 snout .. 1 tail tip
    ds_du = -1.0 / (SNOUT_U - TAIL_TIP_U)
    amp = 2.0 + 25.0 * s**2.2
    damp = 25.0 * 2.2 * s**1.2
    k, omega = 2 * np.pi * 0.65, 2 * np.pi * 1.25
    phase = omega * t - k * s
    w = amp * np.sin(phase)
    dw_ds = damp * np.sin(phase) - amp * k * np.cos(phase)
    return w, dw_ds * ds_du


def pose(t: float) -> tuple[np.ndarray, np.ndarray]:
    """Rotation (2, 2) and translation (2,) of the body frame at time ``t`` (seconds)."""
    duration = FRAMES / FPS
    phi = np.radians(-4.0 + 3.0 * np.sin(2 * np.pi * 0.35 * t))
    rot = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    trans = np.array([205.0 + 75.0 * t / duration, 158.0 + 7.0 * np.sin(2 * np.pi * 0.45 * t)])
    return rot, trans


def body_to_frame(uv: np.ndarray, t: float) -> np.ndarray:
    """The bending map F_t: body coordinates (n, 2) to frame pixels (n, 2)."""
    u, v = uv[:, 0], uv[:, 1]
    w, slope = wave(u, t)
    norm = np.sqrt(1 + slope**2)
    nx, ny = -slope / norm, 1 / norm  # unit normal of the backbone (u, w(u))
    local = np.column_stack([u + v * nx, w + v * ny])
    rot, trans = pose(t)
    return local @ rot.T + trans


def frame_to_body(xy: np.ndarray, t: float, iterations: int = 20) -> np.ndarray:
    """Invert F_t: frame pixels (n, 2) to body coordinates (n, 2)."""
    rot, trans = pose(t)
    q = (xy - trans) @ rot  # into the unrotated body frame
    u = q[:, 0].copy()
    for _ in range(iterations):
        w, slope = wave(u, t)
        norm = np.sqrt(1 + slope**2)
        tx, ty = 1 / norm, slope / norm
        # move u along the backbone tangent by the residual's tangential part
        u += ((q[:, 0] - u) * tx + (q[:, 1] - w) * ty) / norm
    w, slope = wave(u, t)
    norm = np.sqrt(1 + slope**2)
    v = (-(q[:, 0] - u) * slope + (q[:, 1] - w)) / norm
    return np.column_stack([u, v])


# -- painting ----------------------------------------------------------------------------------

def body_profile(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Upper and lower edge (v) of the body at u; the body spans u in [-95, SNOUT_U]."""
    knots = [-95, -80, -60, -30, 0, 30, 60, 85, 100, SNOUT_U]
    top = [-12, -16, -28, -42, -48, -46, -38, -26, -13, -2]
    bottom = [12, 15, 26, 38, 44, 42, 34, 23, 12, 4]
    return np.interp(u, knots, top), np.interp(u, knots, bottom)


def _body_polygon() -> np.ndarray:
    u = np.linspace(-95, SNOUT_U, 80)
    top, bottom = body_profile(u)
    return np.concatenate([np.column_stack([u, top]), np.column_stack([u, bottom])[::-1]])


def _px(points, scale: int = SUPERSAMPLE) -> np.ndarray:
    """Body coordinates to supersampled atlas pixel coordinates (fixed point, 4 bits)."""
    p = (np.asarray(points, dtype=np.float64).reshape(-1, 2) + [U0, V0]) * scale
    p += (scale - 1) / 2  # pixel-centre convention under supersampling
    return np.round(p * 16).astype(np.int32)


def paint_atlas(rng: np.random.Generator) -> np.ndarray:
    """The fish at rest: (ATLAS_H, ATLAS_W, 4) float32 RGBA in [0, 1]."""
    s = SUPERSAMPLE
    h, w = ATLAS_H * s, ATLAS_W * s
    rgb = np.zeros((h, w, 3), np.float32)
    alpha = np.zeros((h, w), np.float32)
    aa, sh = cv2.LINE_AA, 4

    def fill(poly, colour, a=1.0):
        mask = np.zeros((h, w), np.float32)
        cv2.fillPoly(mask, [_px(poly)], 1.0, aa, sh)
        m = mask[..., None] * a
        rgb[:] = rgb * (1 - m) + np.asarray(colour, np.float32) * m
        alpha[:] = np.maximum(alpha, mask * a)
        return mask

    def line(points, colour, thickness, closed=False):
        cv2.polylines(rgb, [_px(points)], closed, colour, max(1, int(thickness * s)), aa, sh)

    # fins first, so the body covers their roots
    tail = [(-86, -9), (-122, -33), (-141, -51), (-132, -22), (-121, 0), (-133, 22),
            (-143, 49), (-123, 33), (-86, 9)]
    dorsal = [(-38, -40), (-20, -62), (2, -77), (22, -62), (42, -43)]
    anal = [(-62, 24), (-74, 47), (-52, 44), (-30, 36)]
    fin_colour = (0.93, 0.40, 0.16)
    for fin in (tail, dorsal, anal):
        fill(fin, fin_colour, 0.95)
    # dark rays fanning out from each fin's root
    for root, fin in (((-84, 0), tail), ((2, -40), dorsal), ((-48, 30), anal)):
        pts = np.asarray(fin, float)
        for a in np.linspace(0.08, 0.92, 9):
            i = a * (len(pts) - 1)
            tip = pts[int(i)] * (1 - i % 1) + pts[min(int(i) + 1, len(pts) - 1)] * (i % 1)
            line([root, tip], (0.55, 0.16, 0.05), 1.3)
    line(tail, (0.45, 0.12, 0.04), 1.6)
    line(dorsal, (0.45, 0.12, 0.04), 1.6)
    line(anal, (0.45, 0.12, 0.04), 1.6)
    # an eyespot on each tail lobe: a distinct feature where the ray pattern repeats
    for u, v in ((-132.0, -36.0), (-133.0, 35.0)):
        c = _px([(u, v)])[0]
        for r, colour in ((4.5, (0.98, 0.85, 0.55)), (3.0, (0.2, 0.05, 0.02))):
            cv2.circle(rgb, (int(c[0]), int(c[1])), int(r * s * 16), colour, -1, aa, sh)

    body = fill(_body_polygon(), (1, 1, 1))
    # gradient: deep orange back to a pale yellow belly
    yy = (np.arange(h, dtype=np.float32)[:, None] / s - V0 + 48) / 92
    shade = np.clip(yy, 0, 1)[..., None]
    base = (1 - shade) * np.array([0.86, 0.33, 0.07]) + shade * np.array([0.99, 0.83, 0.45])
    rgb[:] = rgb * (1 - body[..., None]) + base * body[..., None]
    texture = rgb.copy()
    # scales: rows of arcs opening toward the tail
    for row, v in enumerate(np.arange(-44, 46, 9.0)):
        for u in np.arange(-84 + 4.5 * (row % 2), 50, 9.0):
            c = _px([(u, v)])[0]
            cv2.ellipse(texture, (int(c[0]), int(c[1])), (int(6 * s * 16), int(6 * s * 16)), 0,
                        -70, 70, (0.62, 0.22, 0.05), max(1, int(1.1 * s)), aa, sh)
    # spots of assorted sizes on the back, one big distinctive spot mid-body
    spots = [(-12.0, -14.0, 7.5)]
    while len(spots) < 18:
        u, v, r = rng.uniform(-75, 55), rng.uniform(-40, 10), rng.uniform(2.0, 5.0)
        top, _ = body_profile(np.array([u]))
        if v - r > top[0] + 4 and all(np.hypot(u - a, v - b) > r + q + 3 for a, b, q in spots):
            spots.append((u, v, r))
    for u, v, r in spots:
        c = _px([(u, v)])[0]
        cv2.circle(texture, (int(c[0]), int(c[1])), int(r * s * 16), (0.25, 0.07, 0.03), -1, aa, sh)
    c = _px([(-12.0, -14.0)])[0]
    cv2.circle(texture, (int(c[0]), int(c[1])), int(3.0 * s * 16), (0.98, 0.9, 0.6), -1, aa, sh)
    rgb[:] = rgb * (1 - body[..., None]) + texture * body[..., None]
    # gill arc, pectoral fin, mouth, eye
    a = np.radians(np.linspace(-55, 55, 30))
    line(np.column_stack([15 + 40 * np.cos(a), 40 * np.sin(a) - 3]), (0.42, 0.1, 0.03), 2.2)
    pectoral = [(38, 10), (22, 16), (8, 26), (14, 30), (30, 24), (40, 16)]
    fill(pectoral, (0.96, 0.52, 0.2), 0.95)
    for tip in ((8, 26), (13, 29), (20, 28), (27, 25)):
        line([(38, 12), tip], (0.5, 0.14, 0.04), 1.1)
    line(pectoral, (0.45, 0.12, 0.04), 1.3, closed=True)
    line([(SNOUT_U - 1, 3), (92, 8), (86, 7)], (0.3, 0.05, 0.02), 2.0)
    for r, colour in ((9.5, (0.15, 0.05, 0.02)), (8.0, (1, 1, 1)), (5.0, (0.02, 0.02, 0.05))):
        c = _px([(72.0, -12.0)])[0]
        cv2.circle(rgb, (int(c[0]), int(c[1])), int(r * s * 16), colour, -1, aa, sh)
    c = _px([(74.0, -14.5)])[0]
    cv2.circle(rgb, (int(c[0]), int(c[1])), int(1.8 * s * 16), (1, 1, 1), -1, aa, sh)
    line(_body_polygon(), (0.4, 0.1, 0.03), 1.8, closed=True)
    atlas = np.dstack([rgb * alpha[..., None], alpha])  # premultiplied for clean resampling
    return cv2.resize(atlas, (ATLAS_W, ATLAS_H), interpolation=cv2.INTER_AREA)


def paint_background(rng: np.random.Generator) -> np.ndarray:
    """The pond: (HEIGHT, WIDTH, 3) float32 RGB in [0, 1], static."""
    y = np.linspace(0, 1, HEIGHT, dtype=np.float32)[:, None, None]
    bg = (1 - y) * np.array([0.36, 0.66, 0.74]) + y * np.array([0.10, 0.30, 0.42])
    bg = np.broadcast_to(bg, (HEIGHT, WIDTH, 3)).astype(np.float32).copy()
    # soft caustic light: a few crossing sine ripples, blurred noise for unevenness
    yy, xx = np.mgrid[0:HEIGHT, 0:WIDTH].astype(np.float32)
    ripple = np.zeros((HEIGHT, WIDTH), np.float32)
    for _ in range(5):
        a, f, p = rng.uniform(0, np.pi), rng.uniform(0.02, 0.05), rng.uniform(0, 2 * np.pi)
        ripple += np.sin(f * (xx * np.cos(a) + yy * np.sin(a)) + p)
    ripple = np.maximum(ripple, 0) ** 2 / 12
    noise = cv2.GaussianBlur(rng.standard_normal((HEIGHT, WIDTH)).astype(np.float32), (0, 0), 6)
    light = np.clip(ripple + 2.5 * noise, -0.3, 0.6) * (1.2 - y[..., 0]) * 0.18
    bg += light[..., None] * np.array([0.9, 1.0, 0.9], np.float32)
    # pebbles on the floor, back to front
    floor = HEIGHT - 58
    for _ in range(140):
        cx, cy = rng.uniform(-10, WIDTH + 10), rng.uniform(floor, HEIGHT + 8)
        rx, ry = rng.uniform(4, 13), rng.uniform(3, 8)
        tone = rng.uniform(0.3, 0.75)
        colour = np.array([tone, tone * rng.uniform(0.85, 1.0), tone * rng.uniform(0.7, 0.9)])
        mask = np.zeros((HEIGHT, WIDTH), np.float32)
        cv2.ellipse(mask, (int(cx * 16), int(cy * 16)), (int(rx * 16), int(ry * 16)),
                    rng.uniform(0, 180), 0, 360, 1.0, -1, cv2.LINE_AA, 4)
        lit = np.clip(1.15 - (yy - (cy - ry)) / (2.2 * ry), 0.55, 1.15)  # lit from above
        m = mask[..., None]
        bg = bg * (1 - m) + (colour * lit[..., None]) * m
    # a few still weeds for texture on the left and right
    for x0 in (30, 58, 420, 452):
        pts = [(x0 + 6 * np.sin(k / 2.0 + x0), floor + 20 - 9 * k) for k in range(14)]
        cv2.polylines(bg, [np.round(np.asarray(pts) * 16).astype(np.int32)], False,
                      (0.18, 0.45, 0.2), 3, cv2.LINE_AA, 4)
    return np.clip(bg, 0, 1)


def render_frame(atlas: np.ndarray, background: np.ndarray, t: float) -> np.ndarray:
    """Frame at time ``t``: (HEIGHT, WIDTH, 3) uint8 RGB."""
    yy, xx = np.mgrid[0:HEIGHT, 0:WIDTH].astype(np.float64)
    uv = frame_to_body(np.column_stack([xx.ravel(), yy.ravel()]), t)
    map_x = (uv[:, 0] + U0).reshape(HEIGHT, WIDTH).astype(np.float32)
    map_y = (uv[:, 1] + V0).reshape(HEIGHT, WIDTH).astype(np.float32)
    fish = cv2.remap(atlas, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                     borderValue=(0, 0, 0, 0))
    out = background * (1 - fish[..., 3:]) + fish[..., :3]
    return np.round(np.clip(out, 0, 1) * 255).astype(np.uint8)


# -- outputs -------------------------------------------------------------------------------------

#: The hand-written sketch, in a viewBox the size of the fish (body coordinates + (155, 85)).
SKETCH_SVG = """<svg xmlns="http://www.w3.org/2000/svg"
     viewBox="0 0 270 150" width="540" height="300">
  <title>Fish, drawn for the Live Sketch example</title>
  <g fill="none" stroke="#1d2b3a" stroke-width="2.5" stroke-linecap="round"
     stroke-linejoin="round">
    <path id="body" d="M 60 74 C 78 52, 108 38, 150 37 C 200 37, 238 55, 260 83
             C 246 106, 206 128, 158 128 C 116 128, 84 106, 60 96"/>
    <path id="tail" d="M 62 76 L 16 34 C 22 52, 28 64, 36 85 C 28 104, 22 118, 13 134 L 62 95"/>
    <path id="dorsal-fin" d="M 118 44 C 128 26, 142 12, 157 8 C 168 20, 184 32, 196 42"/>
    <path id="anal-fin" d="M 94 108 C 88 122, 84 130, 82 133 C 96 130, 112 126, 124 120"/>
    <path id="pectoral-fin" d="M 192 95 C 180 100, 168 106, 162 112 C 170 116, 184 110, 195 101"/>
    <path id="gill" d="M 198 50 C 214 70, 214 96, 198 116"/>
    <circle id="eye" cx="227" cy="73" r="8"/>
    <circle id="pupil" cx="228" cy="73" r="3" fill="#1d2b3a"/>
    <path id="mouth" d="M 259 88 L 247 93"/>
  </g>
  <g fill="none" stroke="#3a6e9a" stroke-width="1.5" stroke-linecap="round">
    <path id="scale-1" d="M 120 70 q 6 8 0 16"/>
    <path id="scale-2" d="M 134 62 q 6 8 0 16"/>
    <path id="scale-3" d="M 134 84 q 6 8 0 16"/>
    <circle id="bubble-1" cx="266" cy="50" r="3"/>
    <circle id="bubble-2" cx="258" cy="34" r="2"/>
  </g>
</svg>
"""


def points_document() -> dict:
    start = body_to_frame(np.array([uv for _, uv in CONTROL_POINTS]), 0.0)
    return {"points": [
        {"id": i, "frame": 0, "x": round(float(x), 2), "y": round(float(y), 2), "name": name}
        for i, ((name, _), (x, y)) in enumerate(zip(CONTROL_POINTS, start, strict=True))
    ]}


def ground_truth_document(frames: int, video_name: str) -> dict:
    uv = np.array([p for _, p in CONTROL_POINTS])
    tracks = np.stack([body_to_frame(uv, k / FPS) for k in range(frames)], axis=1)  # (P, T, 2)
    return {
        "format": "livesketch.motion", "version": 1,
        "video": {"path": video_name, "fps": FPS, "width": WIDTH, "height": HEIGHT,
                  "frames": frames},
        "points": [
            {"id": i, "name": name,
             "keyframes": {"0": [round(float(v), 4) for v in tracks[i, 0]]},
             "track": np.round(tracks[i], 4).tolist(), "visible": [True] * frames,
             "cost": 0.0}
            for i, (name, _) in enumerate(CONTROL_POINTS)
        ],
    }


def write_video(path: Path, frames) -> None:
    with atomic_path(path) as tmp:
        writer = imageio_ffmpeg.write_frames(
            str(tmp), (WIDTH, HEIGHT), fps=FPS, codec="libx264", pix_fmt_out="yuv420p",
            quality=None, output_params=["-crf", "20", "-preset", "slow", "-f", "mp4",
                                         "-movflags", "+faststart"],
        )
        writer.send(None)
        for frame in frames:
            writer.send(np.ascontiguousarray(frame))
        writer.close()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=REPO / "examples" / "fish",
                        help="folder to write video.mp4, sketch.svg and points.json into")
    parser.add_argument("--frames", type=int, default=FRAMES, help="number of frames (>= 2)")
    parser.add_argument("--ground-truth", type=Path, metavar="JSON",
                        help="also write every control point's exact track (motion.json)")
    parser.add_argument("--preview", type=Path, metavar="DIR",
                        help="also save a few frames as PNG into DIR, to look at")
    parser.add_argument("--no-video", action="store_true",
                        help="skip the video (only the sketch, points and ground truth)")
    args = parser.parse_args(argv)
    if args.frames < 2:
        parser.error("--frames must be at least 2")
    args.out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(SEED)
    atlas = paint_atlas(rng)
    background = paint_background(rng)
    frames = (render_frame(atlas, background, k / FPS) for k in range(args.frames))
    if args.preview:
        args.preview.mkdir(parents=True, exist_ok=True)
        for k in sorted({0, args.frames // 4, args.frames // 2, args.frames - 1}):
            img = render_frame(atlas, background, k / FPS)
            cv2.imwrite(str(args.preview / f"frame{k:03d}.png"), img[..., ::-1])
    if not args.no_video:
        write_video(args.out / "video.mp4", frames)
    atomic_write_text(args.out / "sketch.svg", SKETCH_SVG)
    rows = ",\n  ".join(json.dumps(p) for p in points_document()["points"])
    atomic_write_text(args.out / "points.json", '{"points": [\n  ' + rows + "\n]}\n")
    if args.ground_truth:
        doc = ground_truth_document(args.frames, "video.mp4")
        atomic_write_text(args.ground_truth, json.dumps(doc) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
