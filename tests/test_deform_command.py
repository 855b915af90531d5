"""``livesketch deform``: targets and roles validation, npz and writer outputs, errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from livesketch.cli import main
from livesketch.commands.deform import load_roles, load_targets
from livesketch.core.errors import PointsError

SVG = """<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 60" width="100" height="60">
  <path d="M 5 30 C 25 10 45 50 65 30 S 90 20 95 30" stroke="#202020" stroke-width="2"
        fill="none"/>
  <path d="M 50 10 L 52 12" stroke="#ff0000" stroke-width="1" fill="none"/>
</svg>"""


def write(path, obj):
    path.write_text(obj if isinstance(obj, str) else json.dumps(obj))
    return str(path)


def targets(frames=4):
    rest = [[5.0, 30.0], [95.0, 30.0]]
    tr1 = [[95.0, 30.0 + 4 * t] for t in range(frames)]
    return {"fps": 12, "points": [{"id": 3, "rest": rest[0], "track": [rest[0]] * frames},
                                  {"id": 7, "rest": rest[1], "track": tr1}]}


@pytest.fixture
def files(tmp_path):
    return tmp_path, write(tmp_path / "s.svg", SVG), write(tmp_path / "t.json", targets())


def test_deform_to_npz(files, capsys):
    tmp, svg, tgt = files
    roles = write(tmp / "r.json", {"strokes": [{"index": 1, "role": "decoration"},
                                               {"index": 0, "rigidity": 4}]})
    out = tmp / "a.npz"
    assert main(["deform", svg, "--targets", tgt, "--out", str(out), "--roles", roles]) == 0
    with np.load(out) as d:
        assert d["frames"].shape[0] == 4 and float(d["fps"]) == 12.0
        off = d["stroke_offsets"]
        deco = d["frames"][:, off[1] : off[2]]
        assert np.array_equal(deco, np.repeat(d["rest_points"][None, off[1] : off[2]], 4, 0))
        end = d["frames"][3, off[1] - 1]
        assert np.abs(end - [95.0, 42.0]).max() < 2.0


def test_deform_to_a_writer_format(files):
    tmp, svg, tgt = files
    out = tmp / "a.svg"
    assert main(["deform", svg, "--targets", tgt, "--out", str(out)]) == 0
    assert out.read_text().lstrip().startswith(("<?xml", "<svg"))


@pytest.mark.parametrize("doc, message", [
    ("{not json", "not valid JSON"),
    ({"fps": 0, "points": []}, "fps must be a positive number"),
    ({"fps": 24, "points": []}, "non-empty list"),
    ({"points": [{"id": 1, "rest": [0, 0], "track": [[0, 0], [1, 1]]},
                 {"id": 2, "rest": [1, 1], "track": [[1, 1]]}]}, "point 2 has a track of 1"),
    ('{"points": [{"id": 5, "rest": [0, 0], "track": [[0, NaN]]}]}', r"point 5 track\[0\]"),
    ({"points": [{"id": 5, "rest": [0], "track": [[0, 0]]}]}, "point 5 rest"),
    ({"points": [{"id": 1, "rest": [0, 0], "track": [[0, 0]]},
                 {"id": 1, "rest": [0, 0], "track": [[0, 0]]}]}, "id 1 appears twice"),
])
def test_bad_targets_are_named(tmp_path, doc, message):
    with pytest.raises(PointsError, match=message):
        load_targets(write(tmp_path / "t.json", doc))


def test_bad_roles_are_named(tmp_path):
    with pytest.raises(PointsError, match="out of range"):
        load_roles(write(tmp_path / "r.json", {"strokes": [{"index": 9}]}), 2)
    with pytest.raises(PointsError, match="rigidity must be a number >= 1"):
        load_roles(write(tmp_path / "r.json", {"strokes": [{"index": 0, "rigidity": 0.5}]}), 2)
    with pytest.raises(PointsError, match="role must be"):
        load_roles(write(tmp_path / "r.json", {"strokes": [{"index": 0, "role": "x"}]}), 2)
    r = load_roles(write(tmp_path / "r.json", {"strokes": [{"index": 1, "layer": 2}],
                                               "pins": [[1, 2]], "joints": "none"}), 2)
    assert r["layer"] == {1: 2} and r["pins"].tolist() == [[1.0, 2.0]] and r["joints"] is None


def test_errors_exit_2_and_write_nothing(files, capsys):
    tmp, svg, tgt = files
    bad = targets()
    bad["points"][1]["rest"] = [500.0, 500.0]
    bad_t = write(tmp / "bad.json", bad)
    out = tmp / "o.npz"
    assert main(["deform", svg, "--targets", bad_t, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "control point 7 at (500.0, 500.0) lies outside every mesh" in err
    assert main(["deform", svg, "--targets", tgt, "--out", str(tmp / "o.xyz")]) == 2
    assert ".npz" in capsys.readouterr().err
    assert main(["deform", svg, "--targets", tgt, "--out", str(tmp / "nope" / "o.npz")]) == 2
    assert "does not exist" in capsys.readouterr().err
    empty = write(tmp / "e.svg", '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 9 9"/>')
    assert main(["deform", empty, "--targets", tgt, "--out", str(out)]) == 2
    assert sorted(p.name for p in tmp.iterdir()) == ["bad.json", "e.svg", "s.svg", "t.json"]


def test_one_handle_translates_the_drawing(tmp_path):
    svg = write(tmp_path / "s.svg", SVG)
    one = {"fps": 24, "points": [{"id": 0, "rest": [5.0, 30.0],
                                  "track": [[5.0, 30.0], [15.0, 25.0]]}]}
    out = tmp_path / "a.npz"
    assert main(["deform", svg, "--targets", write(tmp_path / "t.json", one),
                 "--out", str(out)]) == 0
    with np.load(out) as d:
        off = d["stroke_offsets"]
        moved = d["frames"][1, : off[1]] - d["rest_points"][: off[1]]
        assert np.allclose(moved, [10.0, -5.0], atol=1e-9)


def test_export_options_reach_the_writer(files):
    from PIL import Image

    tmp, svg, tgt = files
    out = tmp / "a.gif"
    args = ["deform", svg, "--targets", tgt, "--out", str(out), "--width", "200",
            "--frames", "1:4", "--speed", "2"]
    assert main(args) == 0
    with Image.open(out) as gif:
        assert gif.size == (200, 120) and gif.n_frames == 3
        # 12 fps played at speed 2; GIF stores delays in 10 ms steps
        assert gif.info["duration"] == pytest.approx(1000 / 24, abs=10)


def test_a_drawing_moving_off_its_canvas_gets_a_larger_canvas_with_a_note(tmp_path, capsys):
    import re

    svg = write(tmp_path / "s.svg", SVG)  # 100 x 60
    rest = [[5.0, 30.0], [95.0, 30.0]]
    moving = {"fps": 12, "points": [
        {"id": k, "rest": r, "track": [[r[0] + 30 * t, r[1]] for t in range(4)]}
        for k, r in enumerate(rest)]}  # slides 90 units right, past the right edge
    out = tmp_path / "a.svg"
    assert main(["deform", svg, "--targets", write(tmp_path / "t.json", moving),
                 "--out", str(out)]) == 0
    width = float(re.search(r'<svg[^>]* width="([\d.]+)"', out.read_text()).group(1))
    assert width > 95 + 90  # the whole last frame is on the canvas (it was cut at 100)
    assert (f"note: the drawing moves beyond its canvas; the canvas was enlarged from "
            f"100 x 60 to {width:.4g} x 60 to keep it in view") in capsys.readouterr().err


def test_deform_refuses_a_bad_export_option_before_deforming(files, capsys, monkeypatch):
    import livesketch.deform.animate as deform_module

    tmp, svg, tgt = files
    monkeypatch.setattr(deform_module, "deform_animation",
                        lambda *a, **k: pytest.fail("deformed before checking the options"))
    assert main(["deform", svg, "--targets", tgt, "--out", str(tmp / "a.mp4"),
                 "--background", "transparent"]) == 2
    assert "an MP4 video cannot be transparent" in capsys.readouterr().err
    assert main(["deform", svg, "--targets", tgt, "--out", str(tmp / "a.gif"),
                 "--frames", "0:999"]) == 2
    assert "the frame range 0:999 is not inside the animation's frames 0:4" in \
        capsys.readouterr().err
    assert main(["deform", svg, "--targets", tgt, "--out", str(tmp / "a.gif"),
                 "--scale", "500"]) == 2
    assert "the output would be at least 50000 x 30000 pixels, too large" in \
        capsys.readouterr().err
    assert not (tmp / "a.mp4").exists() and not (tmp / "a.gif").exists()
