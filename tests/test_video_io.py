"""Video input: frame counts from decoding, exact random access, bounded cache, bad files."""

from __future__ import annotations

import hashlib
import json
import random
import shutil
import subprocess
import threading

import cv2
import imageio.v3 as iio
import imageio_ffmpeg
import numpy as np
import pytest
from conftest import shared_data_or_skip
from PIL import Image

from livesketch.core.errors import Cancelled, VideoError
from livesketch.io import video as video_mod
from livesketch.io.video import ArrayVideo, open_video


def _digest(frame: np.ndarray) -> str:
    return hashlib.blake2b(frame.tobytes(), digest_size=16).hexdigest()


def _synthetic_frames(n: int = 40, h: int = 48, w: int = 64) -> np.ndarray:
    """Frames whose content depends on their index (a moving bar and a grey level)."""
    frames = np.zeros((n, h, w, 3), np.uint8)
    for k in range(n):
        frames[k, :, :, 0] = (6 * k) % 240
        frames[k, :, (k * 3) % w : (k * 3) % w + 6, 1] = 255
    return frames


def _write_mp4(path, frames: np.ndarray, fps: float = 24.0) -> None:
    h, w = frames.shape[1:3]
    writer = imageio_ffmpeg.write_frames(
        str(path), (w, h), fps=fps, codec="libx264", pix_fmt_out="yuv420p",
        output_params=["-g", "8"], macro_block_size=1,  # short GOP: seeks hit keyframes
    )
    writer.send(None)
    for f in frames:
        writer.send(np.ascontiguousarray(f))
    writer.close()


@pytest.fixture(scope="module")
def small_mp4(tmp_path_factory):
    path = tmp_path_factory.mktemp("video") / "clip.mp4"
    _write_mp4(path, _synthetic_frames())
    return path


# -- the shared real videos ----------------------------------------------------------------

def _shared_videos():
    folder = shared_data_or_skip("videos")
    return sorted(p for p in folder.iterdir() if p.suffix.lower() in (".mp4", ".gif"))


def test_frame_count_is_the_decoded_count_on_every_shared_video():
    for path in _shared_videos():
        cap = cv2.VideoCapture(str(path))
        decoded = 0
        while cap.read()[0]:
            decoded += 1
        cap.release()
        with open_video(path) as src:
            assert src.n_frames == len(src) == decoded, path.name
            assert src.frame(0).shape == (src.height, src.width, 3)


def test_container_metadata_is_wrong_for_teddy_and_pillow_but_we_are_not():
    folder = shared_data_or_skip("videos")
    for name, true_count in (("teddy.mp4", 141), ("pillow.mp4", 147)):
        cap = cv2.VideoCapture(str(folder / name))
        listed = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
        cap.release()
        with open_video(folder / name) as src:
            assert src.n_frames == true_count
            assert listed > true_count  # the reason the count must come from decoding


def test_random_access_equals_sequential_on_every_shared_video():
    rng = random.Random(7)
    for path in _shared_videos():
        with open_video(path, cache_bytes=0) as src:  # no cache: every read decodes
            sequential = [_digest(f) for f in src]
            assert len(sequential) == src.n_frames
            picks = rng.sample(range(src.n_frames), min(8, src.n_frames))
            # also the checkpoint frames themselves and the last frame, the awkward cases
            picks += [video_mod.CHECKPOINT_STRIDE, src.n_frames - 1, 0]
            for k in picks:
                if k < src.n_frames:
                    assert _digest(src.frame(k)) == sequential[k], (path.name, k)


def test_newtonscradle_gif_frames_are_exact():
    path = shared_data_or_skip("videos", "newtonscradle.gif")
    reference = iio.imread(path, index=None)[..., :3]  # imageio/Pillow composited frames
    with open_video(path) as src:
        assert (src.n_frames, src.width, src.height) == (36, 200, 150)
        assert np.array_equal(np.stack(list(src)), reference)
        assert np.array_equal(src.frame(20), reference[20])
        # 36 frames over 0.82 s of per-frame durations
        assert src.fps == pytest.approx(36 / 0.82)


# -- synthetic inputs --------------------------------------------------------------------------

def test_small_mp4_random_equals_sequential_and_content_matches(small_mp4):
    expected = _synthetic_frames()
    with open_video(small_mp4, cache_bytes=0) as src:
        assert (src.n_frames, src.width, src.height, src.fps) == (40, 64, 48, 24.0)
        assert src.path == small_mp4
        seq = [f.copy() for f in src]
        for k in [39, 0, 17, 16, 3, 38, 8, 8, 25]:
            assert np.array_equal(src.frame(k), seq[k])
        # lossy, but each decoded frame is closest to its own original
        got = np.stack(seq).reshape(40, 1, -1).astype(np.float32)
        want = expected.reshape(1, 40, -1).astype(np.float32)
        nearest = np.abs(got - want).mean(axis=2).argmin(axis=1)
        assert np.array_equal(nearest, np.arange(40))


@pytest.mark.parametrize("suffix, codec", [
    (".mkv", ["-c", "copy"]), (".mov", ["-c", "copy"]), (".avi", ["-c:v", "mjpeg", "-q:v", "3"]),
    (".webm", ["-c:v", "libvpx", "-b:v", "1M", "-g", "8"]),
])
def test_other_containers(tmp_path, small_mp4, suffix, codec):
    path = tmp_path / f"clip{suffix}"
    subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-y", "-i", str(small_mp4),
                    *codec, str(path)], check=True)
    with open_video(path, cache_bytes=0) as src:
        assert (src.n_frames, src.width, src.height) == (40, 64, 48)
        seq = [f.copy() for f in src]
        for k in [33, 5, 16, 39, 0, 20]:
            assert np.array_equal(src.frame(k), seq[k]), k


def test_unreliable_seeking_falls_back_to_decoding_from_the_start(small_mp4):
    with open_video(small_mp4, cache_bytes=0) as src:
        seq = [f.copy() for f in src]
        # as if seeking landed on a wrong frame: no checkpoint fingerprint matches
        src._checkpoints = [b"x" * 16 for _ in src._checkpoints]
        for k in [35, 20, 2, 33, 17]:
            assert np.array_equal(src.frame(k), seq[k])
        assert src._seek_reliable is False


def test_cache_stays_within_its_byte_budget(small_mp4):
    frame_bytes = 64 * 48 * 3
    with open_video(small_mp4, cache_bytes=5 * frame_bytes) as src:
        for k in range(src.n_frames):
            src.frame(k)
            assert src.cache.nbytes <= 5 * frame_bytes
        assert len(src.cache) == 5
        assert 39 in src.cache and 30 not in src.cache  # least recently used went first


def test_frames_are_read_only_so_the_cache_cannot_be_corrupted(small_mp4):
    with open_video(small_mp4) as src:
        with pytest.raises(ValueError):
            src.frame(3)[0, 0, 0] = 1


def test_two_threads_reading_at_random_get_the_right_frames(small_mp4):
    with open_video(small_mp4, cache_bytes=0) as src:
        seq = [_digest(f) for f in src]
        errors = []

        def reader(seed):
            # An exception in a thread would not fail the test by itself: record it.
            try:
                rng = random.Random(seed)
                for _ in range(60):
                    k = rng.randrange(src.n_frames)
                    if _digest(src.frame(k)) != seq[k]:
                        errors.append(k)
            except Exception as exc:
                errors.append(repr(exc))

        threads = [threading.Thread(target=reader, args=(s,)) for s in range(2)]
        for t in threads:
            t.start()
        # a third reader iterates meanwhile, as a tracker worker would
        assert [_digest(f) for f in src] == seq
        for t in threads:
            t.join()
        assert errors == []


def test_progress_is_reported_and_can_cancel(small_mp4):
    seen = []
    with open_video(small_mp4, progress=lambda d, t: seen.append((d, t))):
        pass
    assert seen[-1] == (40, 40)

    def cancel(done, total):
        raise Cancelled("stopped by the user")

    with pytest.raises(Cancelled):
        open_video(small_mp4, progress=cancel)


def test_array_video_interface():
    frames = _synthetic_frames(5, 8, 10)
    with ArrayVideo(frames, fps=12.5) as src:
        assert (len(src), src.n_frames, src.width, src.height, src.fps) == (5, 5, 10, 8, 12.5)
        assert src.path is None
        assert np.array_equal(src.frame(np.int64(3)), frames[3])
        assert np.array_equal(np.stack(list(src)), frames)
        with pytest.raises(IndexError, match="outside the video"):
            src.frame(5)
        with pytest.raises(IndexError):
            src.frame(-1)
    with pytest.raises(VideoError, match="closed"):
        src.frame(0)
    with pytest.raises(VideoError, match=r"\(T, H, W, 3\) uint8"):
        ArrayVideo(frames.astype(np.float32))
    with pytest.raises(VideoError, match="at least one frame"):
        ArrayVideo(frames[:0])


def test_image_folder_in_natural_order(tmp_path):
    frames = _synthetic_frames(12, 6, 9)
    for k, f in enumerate(frames):
        Image.fromarray(f).save(tmp_path / f"frame{k}.png")  # frame2 must precede frame10
    (tmp_path / "notes.txt").write_text("not a frame")
    with open_video(tmp_path, fps=10) as src:
        assert (src.n_frames, src.width, src.height, src.fps) == (12, 9, 6, 10.0)
        assert np.array_equal(np.stack(list(src)), frames)
        assert np.array_equal(src.frame(10), frames[10])


def test_synthetic_gif_frames_are_exact(tmp_path):
    frames = np.zeros((6, 10, 12, 3), np.uint8)
    for k in range(6):
        frames[k, :, 2 * k : 2 * k + 2] = (255, 0, 0)
    path = tmp_path / "a.gif"
    images = [Image.fromarray(f) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=50, loop=0,
                   disposal=2)
    with open_video(path) as src:
        assert src.n_frames == 6 and src.fps == pytest.approx(20.0)
        assert np.array_equal(np.stack(list(src)), frames)
        assert np.array_equal(src.frame(4), frames[4])


# -- bad inputs ----------------------------------------------------------------------------------

def _assert_clear_video_error(path, *needles):
    with pytest.raises(VideoError) as info:
        open_video(path)
    message = str(info.value)
    assert "could not be read as a video" in message and str(path) in message
    for needle in needles:
        assert needle in message
    assert "cv2" not in message and "Traceback" not in message


def test_missing_file(tmp_path):
    _assert_clear_video_error(tmp_path / "nope.mp4", "no such file")


def test_text_file_named_mp4(tmp_path):
    path = tmp_path / "fake.mp4"
    path.write_text("this is not a video\n" * 50)
    _assert_clear_video_error(path, "not a video")


def test_empty_file(tmp_path):
    path = tmp_path / "empty.mp4"
    path.touch()
    _assert_clear_video_error(path, "empty")


def test_truncated_mp4_index_at_the_end(tmp_path, small_mp4):
    data = small_mp4.read_bytes()
    path = tmp_path / "cut.mp4"
    path.write_bytes(data[: len(data) // 2])
    _assert_clear_video_error(path, "truncated")


def test_truncated_mp4_index_at_the_start(tmp_path, small_mp4):
    fast = tmp_path / "fast.mp4"
    _write_mp4(fast, _synthetic_frames(80))
    # move the index to the front so a cut leaves a file that opens but stops early
    front = tmp_path / "front.mp4"
    ffmpeg = imageio_ffmpeg.get_ffmpeg_exe()
    subprocess.run([ffmpeg, "-v", "error", "-y", "-i", str(fast), "-c", "copy",
                    "-movflags", "+faststart", str(front)], check=True)
    data = front.read_bytes()
    path = tmp_path / "cut.mp4"
    path.write_bytes(data[: int(len(data) * 0.6)])
    _assert_clear_video_error(path, "truncated", "80 frames")


def test_zero_frame_video(tmp_path, small_mp4):
    # the container and its index are intact, but the frame data is all zeros
    data = bytearray(small_mp4.read_bytes())
    start = data.index(b"mdat") + 4
    size = int.from_bytes(data[start - 8 : start - 4], "big")
    data[start : start - 8 + size] = bytes(size - 8)
    path = tmp_path / "noframes.mp4"
    path.write_bytes(bytes(data))
    _assert_clear_video_error(path, "no frames")


def test_audio_only_file(tmp_path):
    path = tmp_path / "sound.mp4"
    subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-y", "-f", "lavfi", "-i",
                    "anullsrc=r=8000:cl=mono", "-t", "0.5", "-c:a", "aac", str(path)],
                   check=True)
    _assert_clear_video_error(path, "not a video")


def test_folder_without_images(tmp_path):
    (tmp_path / "readme.txt").write_text("hello")
    _assert_clear_video_error(tmp_path, "no images")


def test_folder_with_images_of_different_sizes(tmp_path):
    Image.new("RGB", (4, 4)).save(tmp_path / "0.png")
    Image.new("RGB", (5, 4)).save(tmp_path / "1.png")
    _assert_clear_video_error(tmp_path, "differ in size")


def test_unsupported_ending(tmp_path):
    path = tmp_path / "clip.xyz"
    path.write_bytes(b"\0" * 100)
    _assert_clear_video_error(path, "not supported", ".mp4")


def test_broken_gif(tmp_path):
    path = tmp_path / "broken.gif"
    path.write_bytes(b"GIF89a" + b"\x01" * 20)
    _assert_clear_video_error(path, "GIF")


def test_truncated_gif(tmp_path):
    data = shared_data_or_skip("videos", "newtonscradle.gif").read_bytes()
    path = tmp_path / "cut.gif"
    path.write_bytes(data[: int(len(data) * 0.5)])
    _assert_clear_video_error(path, "truncated", "does not decode")


def test_real_video_copied_under_another_supported_name(tmp_path):
    path = shared_data_or_skip("videos", "cat.mp4")
    copy = tmp_path / "cat.mov"
    shutil.copy(path, copy)
    with open_video(copy) as src:
        assert src.n_frames == 87


# -- the bundled example -------------------------------------------------------------------------

def _example_script():
    import importlib.util

    from conftest import EXAMPLES

    spec = importlib.util.spec_from_file_location("make_example", EXAMPLES / "make_example.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_example_video_follows_its_ground_truth(tmp_path):
    from conftest import EXAMPLES

    make_example = _example_script()
    gt_path = tmp_path / "gt.json"
    assert make_example.main(["--out", str(tmp_path), "--no-video",
                              "--ground-truth", str(gt_path)]) == 0
    # the committed points are what the script makes
    committed = (EXAMPLES / "fish" / "points.json").read_text()
    assert (tmp_path / "points.json").read_text() == committed
    assert (tmp_path / "sketch.svg").read_text() == (EXAMPLES / "fish" / "sketch.svg").read_text()
    gt = json.loads(gt_path.read_text())
    points = json.loads(committed)["points"]
    tracks = np.array([p["track"] for p in gt["points"]])  # (P, T, 2)
    assert tracks.shape == (8, 72, 2)
    assert np.allclose(tracks[:, 0], [[p["x"], p["y"]] for p in points], atol=0.01)
    with open_video(EXAMPLES / "fish" / "video.mp4") as src:
        assert (src.n_frames, src.width, src.height, src.fps) == (72, 480, 320, 24.0)
        eye = [p["name"] for p in gt["points"]].index("eye")
        for k, frame in enumerate(src):
            x, y = np.round(tracks[eye, k]).astype(int)
            assert frame[y, x].max() < 90, k  # the black pupil sits at the true eye position
        # the fish moves non-rigidly: the tail tip swings relative to the head
        rel = tracks[6] - tracks[1]
        assert np.ptp(rel[:, 1]) > 20
