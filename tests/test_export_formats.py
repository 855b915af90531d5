"""Each export format read back: structure, timing, size, and frame k equal to render k."""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from browser.synthetic import two_strokes
from PIL import Image

from livesketch.io.writers import ExportOptions, plan_frames, write_animation
from livesketch.io.writers.gif import gif_durations_ms, gif_schedule
from livesketch.render import render_frame_array


@pytest.fixture(autouse=True)
def _full_qt_app(qapp):
    """Render inside pytest-qt's QApplication: a bare QGuiApplication made by the renderer
    would stay for the whole session and break the widget tests that run later."""
    return qapp


SVG_NS = "{http://www.w3.org/2000/svg}"


def _mean_abs(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a[..., :3].astype(float) - b[..., :3].astype(float)).mean())


def _decode_relative_path(d: str, step: float) -> np.ndarray:
    """Absolute points of our ``M x y l dx dy ...`` path data, in sketch units."""
    nums = np.array([int(v) for v in re.findall(r"-?\d+", d)], dtype=np.int64).reshape(-1, 2)
    return np.cumsum(nums, axis=0) * step


def _assert_faithful(decoded: np.ndarray, original: np.ndarray, step: float) -> None:
    """Decoded points are rounded original points (ends kept), every original point is
    within half a step (simplification) plus the rounding of the decoded line."""
    rounded = np.round(original / step) * step
    np.testing.assert_allclose(decoded[[0, -1]], rounded[[0, -1]], atol=1e-9)
    matches = np.abs(decoded[:, None, :] - rounded[None, :, :]).max(axis=2) < 1e-9
    assert matches.any(axis=1).all()
    a, b = decoded[:-1], decoded[1:]
    ab = b - a
    t = np.clip(((original[:, None] - a) * ab).sum(-1) / np.maximum((ab**2).sum(-1), 1e-12), 0, 1)
    gap = np.linalg.norm(a + t[..., None] * ab - original[:, None], axis=-1).min(axis=1)
    assert gap.max() <= 0.5 * step + step * np.sqrt(0.5) + 1e-9


# -- frame plan ---------------------------------------------------------------------------

def test_plan_fps_override_keeps_duration_and_speed_scales_playback():
    g = two_strokes(n_frames=8, fps=4.0)
    assert plan_frames(g, ExportOptions()).indices.tolist() == list(range(8))
    half = plan_frames(g, ExportOptions(fps=2.0))
    assert half.indices.tolist() == [0, 2, 4, 6] and half.duration == 2.0
    double = plan_frames(g, ExportOptions(fps=8.0))
    assert double.indices.tolist() == [0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7]
    fast = plan_frames(g, ExportOptions(speed=2.0, start=2, stop=6))
    assert fast.indices.tolist() == [2, 3, 4, 5] and fast.playback_fps == 8.0
    assert fast.duration == 0.5


def test_plan_with_fps_and_speed_writes_the_fps_asked_for():
    g = two_strokes(n_frames=8, fps=4.0)  # 2 s
    slow = plan_frames(g, ExportOptions(fps=4.0, speed=0.5))  # 4 s at 4 fps
    assert slow.playback_fps == 4.0 and slow.duration == 4.0
    assert slow.indices.tolist() == [0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7]
    quick = plan_frames(g, ExportOptions(fps=4.0, speed=2.0))  # 1 s at 4 fps
    assert quick.playback_fps == 4.0 and quick.indices.tolist() == [0, 2, 4, 6]


# -- SVG ----------------------------------------------------------------------------------

def test_svg_paths_animate_every_frame_with_rounded_coordinates(tmp_path):
    g = two_strokes(n_frames=8, fps=4.0)
    out = write_animation(g, tmp_path / "a.svg", options=ExportOptions(speed=2.0))
    root = ET.parse(out).getroot()
    assert root.get("viewBox") == "0 0 240 180" and root.get("width") == "240"
    group = root.find(f"{SVG_NS}g")
    assert group.get("transform") == "scale(0.1)"
    assert group.get("stroke-linecap") == "round" and group.get("stroke-linejoin") == "round"
    paths = group.findall(f"{SVG_NS}path")
    assert len(paths) == 2
    assert paths[0].get("stroke") == "#d62728" and paths[0].get("stroke-width") == "40"
    assert paths[1].get("d").endswith("z")  # the ring is closed
    for s, path in enumerate(paths):
        anim = path.find(f"{SVG_NS}animate")
        assert anim.get("attributeName") == "d" and anim.get("repeatCount") == "indefinite"
        assert anim.get("calcMode") == "discrete"
        assert anim.get("dur") == "1s"  # 8 frames at 4 fps, twice as fast
        values = anim.get("values").split(";")
        assert len(values) == 8
        assert path.get("d") == values[0]  # the still picture without SMIL is frame 0
        for k, d in enumerate(values):
            _assert_faithful(_decode_relative_path(d.rstrip("z"), 0.1), g.stroke(s, k), 0.1)


def test_svg_precision_loop_and_background_options(tmp_path):
    g = two_strokes(n_frames=4)
    opts = ExportOptions(precision=0.5, loop=3, background="transparent", width=480)
    root = ET.parse(write_animation(g, tmp_path / "b.svg", options=opts)).getroot()
    assert root.get("width") == "480" and root.get("height") == "360"
    assert root.find(f"{SVG_NS}rect") is None
    path = root.find(f"{SVG_NS}g").find(f"{SVG_NS}path")
    anim = path.find(f"{SVG_NS}animate")
    assert anim.get("repeatCount") == "3" and anim.get("fill") == "freeze"
    _assert_faithful(_decode_relative_path(path.get("d"), 0.5), g.stroke(0, 0), 0.5)


def test_svg_leaves_out_only_points_on_the_line():
    from livesketch.io.writers.svg import redundant_points

    # Five points on a straight line and a corner: 1 and 3 are candidates (odd), 1 lies on
    # the chord 0-2 and goes; 3 sticks out of the chord 2-4 by 1.0 and stays.
    pts = np.array([[0, 0], [1, 0], [2, 0], [3, 1], [4, 0], [5, 0.0]])
    assert redundant_points(pts, np.array([0, 6]), 0.05).tolist() == [
        False, True, False, False, False, False]
    # Two strokes: local indices restart, and the last point of a stroke is never dropped.
    line = np.stack([np.arange(4.0), np.zeros(4)], 1)
    both = redundant_points(np.concatenate([line, line]), np.array([0, 4, 8]), 0.05)
    assert both.tolist() == [False, True, False, False, False, True, False, False]


def test_svg_still_strokes_are_not_animated(tmp_path):
    g = two_strokes(n_frames=3)
    g.frames[:, :20] = g.frames[0, :20]  # the curve stands still
    root = ET.parse(write_animation(g, tmp_path / "c.svg")).getroot()
    paths = root.find(f"{SVG_NS}g").findall(f"{SVG_NS}path")
    assert paths[0].find(f"{SVG_NS}animate") is None
    assert paths[1].find(f"{SVG_NS}animate") is not None


# -- Lottie -------------------------------------------------------------------------------

def test_lottie_has_one_shape_layer_per_stroke_with_hold_keyframes(tmp_path):
    g = two_strokes(n_frames=8, fps=4.0)
    doc = json.loads((write_animation(g, tmp_path / "a.json")).read_text())
    assert (doc["fr"], doc["w"], doc["h"], doc["ip"], doc["op"]) == (4.0, 240, 180, 0, 8)
    shape_layers = [layer for layer in doc["layers"] if layer["ty"] == 4]
    assert len(shape_layers) == 2
    assert doc["layers"][-1]["ty"] == 1 and doc["layers"][-1]["sc"] == "#ffffff"
    # Lottie draws its first layer on top: the last stroke comes first.
    ring, curve = shape_layers
    items = {item["ty"]: item for item in curve["shapes"][0]["it"]}
    stroke = items["st"]
    assert stroke["c"]["k"] == [round(0xD6 / 255, 4), round(0x27 / 255, 4), round(0x28 / 255, 4), 1]
    assert stroke["w"]["k"] == 4.0 and stroke["lc"] == 2 and stroke["lj"] == 2
    keys = items["sh"]["ks"]
    assert keys["a"] == 1 and len(keys["k"]) == 8
    for k, key in enumerate(keys["k"]):
        assert key["t"] == k and key["h"] == 1
        shape = key["s"][0]
        np.testing.assert_allclose(shape["v"], np.round(g.stroke(0, k), 1), atol=1e-9)
        assert shape["c"] is False and len(shape["i"]) == len(shape["v"])
    ring_shape = {i["ty"]: i for i in ring["shapes"][0]["it"]}["sh"]["ks"]["k"][0]["s"][0]
    assert ring_shape["c"] is True


def test_lottie_scale_speed_and_transparency(tmp_path):
    g = two_strokes(n_frames=4, fps=4.0)
    opts = ExportOptions(scale=2.0, speed=0.5, background="transparent")
    doc = json.loads(write_animation(g, tmp_path / "b.json", options=opts).read_text())
    assert (doc["w"], doc["h"], doc["fr"]) == (480, 360, 2.0)
    assert all(layer["ty"] == 4 for layer in doc["layers"])
    curve = doc["layers"][-1]
    items = {i["ty"]: i for i in curve["shapes"][0]["it"]}
    assert items["st"]["w"]["k"] == 8.0
    np.testing.assert_allclose(items["sh"]["ks"]["k"][2]["s"][0]["v"],
                               np.round(g.stroke(0, 2) * 2 / 0.2) * 0.2, atol=1e-9)


# -- GIF ----------------------------------------------------------------------------------

def test_gif_durations_keep_the_loop_exact():
    assert gif_durations_ms(6, 24.0) == [40, 40, 40, 50, 40, 40]
    assert sum(gif_durations_ms(24, 24.0)) == 1000
    assert gif_durations_ms(3, 10.0) == [100, 100, 100]


@pytest.mark.parametrize("fps, speed", [(60.0, 1.0), (100.0, 1.0), (1000.0, 1.0),
                                        (None, 100.0)])
def test_a_gif_above_50_fps_keeps_its_duration_by_dropping_frames(tmp_path, fps, speed):
    g = two_strokes(n_frames=10, fps=24.0)  # 0.417 s
    options = ExportOptions(scale=0.25, fps=fps, speed=speed)
    plan = plan_frames(g, options)
    out = write_animation(g, tmp_path / "fast.gif", options=options)
    with Image.open(out) as im:
        delays = []
        for k in range(im.n_frames):
            im.seek(k)
            delays.append(im.info["duration"])
    # Browsers play delays under 20 ms as 100 ms: none may be that short.
    assert min(delays) >= 20
    assert abs(sum(delays) - 1000 * plan.duration) <= max(delays)


def test_gif_schedule_drops_frames_evenly():
    shown, delays = gif_schedule(125, 60.0)  # 2.083 s at 60 fps
    assert sum(delays) == 2080 and set(delays) == {20}
    assert len(shown) == 104 and shown[0] == 0 and np.all(np.diff(shown) >= 1)
    assert set(np.diff(shown).tolist()) == {1, 2}  # one in six dropped, spread out
    shown, delays = gif_schedule(2084, 1000.0)
    assert sum(delays) == 2080 and len(shown) == 104 and set(np.diff(shown).tolist()) == {20, 21}
    shown, delays = gif_schedule(48, 2400.0)  # 20 ms: one frame is all a GIF can show
    assert shown.tolist() == [0] and delays == [20]
    shown, delays = gif_schedule(6, 24.0)  # 50 fps and below: every frame
    assert shown.tolist() == list(range(6)) and delays == gif_durations_ms(6, 24.0)


def test_gif_frames_durations_size_and_loop(tmp_path):
    g = two_strokes(n_frames=8, fps=4.0)
    out = write_animation(g, tmp_path / "a.gif", options=ExportOptions(scale=0.5, speed=2.0))
    with Image.open(out) as im:
        assert im.size == (120, 90) and im.n_frames == 8
        assert im.info["loop"] == 0  # forever
        durations, frames = [], []
        for k in range(im.n_frames):
            im.seek(k)
            durations.append(im.info["duration"])
            frames.append(np.asarray(im.convert("RGB")))
    # 8 fps is 125 ms a frame; GIF counts 10 ms, so 120s and 130s that end on time.
    assert set(durations) == {120, 130}
    ends = np.cumsum(durations)
    assert np.abs(ends - 125 * np.arange(1, 9)).max() <= 5 and ends[-1] == 1000
    for k, frame in enumerate(frames):
        want = render_frame_array(g, k, scale=0.5)
        assert _mean_abs(frame, want) < 1.0, k
        assert _mean_abs(frame, render_frame_array(g, (k + 4) % 8, scale=0.5)) > 5.0


def test_gif_palette_does_not_band_antialiased_edges(tmp_path):
    g = two_strokes(n_frames=2)
    g.colors = ["#d62728", "#1f3fb480"]  # a translucent stroke adds blended colours
    out = write_animation(g, tmp_path / "p.gif", options=ExportOptions(scale=2.0))
    with Image.open(out) as im:
        got = np.asarray(im.convert("RGB")).astype(int)
    want = render_frame_array(g, 0, scale=2.0)[..., :3].astype(int)
    err = np.abs(got - want).max(axis=2)
    edge = (want != 255).any(axis=2)
    # Every antialiased edge shade survives within a few levels (banding jumps ~30+).
    assert np.percentile(err[edge], 99) <= 8 and err.max() <= 24


def test_gif_transparent_background_and_finite_loop(tmp_path):
    g = two_strokes(n_frames=3)
    opts = ExportOptions(background="transparent", loop=2)
    with Image.open(write_animation(g, tmp_path / "t.gif", options=opts)) as im:
        assert im.info["loop"] == 1  # GIF counts the extra plays
        for k in range(3):
            im.seek(k)
            rgba = np.asarray(im.convert("RGBA"))
            want = render_frame_array(g, k, background="transparent")
            assert rgba[0, 0, 3] == 0
            np.testing.assert_array_equal(rgba[..., 3] > 0, want[..., 3] >= 128)
    with Image.open(write_animation(g, tmp_path / "once.gif",
                                    options=ExportOptions(loop=1))) as im:
        assert "loop" not in im.info  # no loop extension: plays once


# -- MP4 ----------------------------------------------------------------------------------

def test_mp4_is_h264_yuv420p_with_even_size_and_the_right_frames(tmp_path):
    import imageio_ffmpeg

    g = two_strokes(n_frames=8, fps=4.0)
    g.width = 239.0  # odd: padded to 240
    out = write_animation(g, tmp_path / "a.mp4", options=ExportOptions(speed=1.5))
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    frames = [np.frombuffer(f, np.uint8).reshape(180, 240, 3) for f in reader]
    assert meta["size"] == (240, 180) and meta["fps"] == 6.0
    assert meta["codec"] == "h264" and "yuv420p" in meta["pix_fmt"]
    assert len(frames) == 8
    for k, frame in enumerate(frames):
        want = render_frame_array(g, k, size=(240, 180), scale=1.0)
        assert _mean_abs(frame, want) < 3.0, k
        assert _mean_abs(frame, render_frame_array(g, (k + 4) % 8, size=(240, 180),
                                                   scale=1.0)) > 6.0


def test_mp4_loop_count_repeats_the_frames(tmp_path):
    import imageio_ffmpeg

    g = two_strokes(n_frames=3)
    out = write_animation(g, tmp_path / "l.mp4", options=ExportOptions(loop=2, scale=0.5))
    assert imageio_ffmpeg.count_frames_and_secs(str(out))[0] == 6


# -- PNG frames and npz -------------------------------------------------------------------

def test_png_frames_into_a_folder_are_exact_renders(tmp_path):
    g = two_strokes(n_frames=4)
    folder = write_animation(g, str(tmp_path / "shots") + "/",
                             options=ExportOptions(background="transparent", start=1))
    names = sorted(p.name for p in folder.iterdir())
    assert names == ["frame_0000.png", "frame_0001.png", "frame_0002.png"]
    for k, name in enumerate(names):
        got = np.asarray(Image.open(folder / name))
        np.testing.assert_array_equal(got, render_frame_array(g, k + 1, background=None))


def test_png_frames_pattern_and_single_still(tmp_path):
    g = two_strokes(n_frames=3)
    write_animation(g, tmp_path / "walk_%03d.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["walk_000.png", "walk_001.png",
                                                         "walk_002.png"]
    still = write_animation(g, tmp_path / "still.png", options=ExportOptions(start=2, stop=3))
    np.testing.assert_array_equal(np.asarray(Image.open(still))[..., :3],
                                  render_frame_array(g, 2)[..., :3])


def test_npz_goes_to_the_geometry_file_with_the_chosen_frames(tmp_path):
    from livesketch.io.geometry_npz import load_npz

    g = two_strokes(n_frames=6, fps=4.0)
    out = write_animation(g, tmp_path / "g.npz", options=ExportOptions(start=2, stop=5))
    back = load_npz(out)
    np.testing.assert_array_equal(back.frames, g.frames[2:5])
    np.testing.assert_array_equal(back.stroke_offsets, g.stroke_offsets)
    assert back.fps == 4.0


@pytest.mark.parametrize("ending", [".svg", ".json", ".gif", ".mp4", ".png"])
def test_progress_reaches_the_end_once_per_frame(tmp_path, ending):
    g = two_strokes(n_frames=5)
    calls = []
    write_animation(g, tmp_path / f"p_%d{ending}" if ending == ".png" else tmp_path / f"p{ending}",
                    options=ExportOptions(scale=0.5), progress=lambda d, t: calls.append((d, t)))
    assert calls[-1][0] == calls[-1][1] == 6
    assert [d for d, _ in calls] == [1, 2, 3, 4, 5, 6]


def test_png_frames_into_an_existing_folder_named_without_a_slash(tmp_path):
    g = two_strokes(n_frames=2)
    (tmp_path / "out").mkdir()
    assert write_animation(g, tmp_path / "out") == tmp_path / "out"
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["frame_0000.png",
                                                                   "frame_0001.png"]


def test_gif_fps_override_picks_frames_and_keeps_the_duration(tmp_path):
    g = two_strokes(n_frames=8, fps=4.0)
    out = write_animation(g, tmp_path / "half.gif", options=ExportOptions(fps=2.0))
    with Image.open(out) as im:
        assert im.n_frames == 4
        total = 0
        for k in range(4):
            im.seek(k)
            total += im.info["duration"]
            assert _mean_abs(np.asarray(im.convert("RGB")), render_frame_array(g, 2 * k)) < 1.0
    assert total == 2000
