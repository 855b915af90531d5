"""Quick, Draw! ndjson import: records, strokes, bad lines, out-of-range records."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import shared_data_or_skip

from livesketch.core.errors import SketchError
from livesketch.io.quickdraw import QUICKDRAW_BOX, count_records, load_ndjson
from livesketch.io.sketch_file import load_sketch


def _ndjson(tmp_path, lines, name="d.ndjson"):
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


def _record(drawing, word="cat"):
    return json.dumps({"word": word, "key_id": "1", "drawing": drawing})


def test_strokes_of_a_record(tmp_path):
    path = _ndjson(tmp_path, [
        _record([[[0, 10, 10], [0, 0, 5]]], "first"),
        "",
        _record([[[1, 2, 2, 2, 3], [4, 5, 5, 5, 6]], [[0, 9, 9, 0], [0, 0, 9, 0]]], "second"),
    ])
    assert count_records(path) == 2  # blank lines are not records
    sk = load_ndjson(path, record=1)
    assert (sk.width, sk.height) == (QUICKDRAW_BOX, QUICKDRAW_BOX)
    a, b = sk.strokes
    assert np.array_equal(a.points, [[1, 4], [2, 5], [3, 6]]) and not a.closed  # repeats gone
    assert np.array_equal(b.points, [[0, 0], [9, 0], [9, 9]]) and b.closed
    assert "record 1 (second)" in sk.source
    assert load_sketch(path, record=0).strokes[0].points.tolist() == [[0, 0], [10, 0], [10, 5]]


def test_raw_format_with_times_and_a_drawing_beyond_the_box(tmp_path):
    path = _ndjson(tmp_path, [_record([[[0, 300.5], [0, 20], [0, 16]]])])
    sk = load_ndjson(path)
    assert sk.width == 301 and sk.height == QUICKDRAW_BOX
    assert np.array_equal(sk.strokes[0].points, [[0, 0], [300.5, 20]])


@pytest.mark.parametrize("line, needle", [
    ("{not json", "not valid JSON"),
    ('{"word": "cat"}', "no 'drawing' list"),
    (_record([[[0, 1], [0]]]), "2 x and 1 y values"),
    (_record([[[0, "a"], [0, 1]]]), "not numbers"),
    (_record([[0, 1]]), "pair of coordinate lists"),
    (_record([]), "no strokes"),
])
def test_bad_lines(tmp_path, line, needle):
    path = _ndjson(tmp_path, [_record([[[0, 1], [0, 1]]]), line])
    load_ndjson(path, 0)  # the good record before it still loads
    with pytest.raises(SketchError) as info:
        load_ndjson(path, 1)
    message = str(info.value)
    assert needle in message and "line 2" in message and str(path) in message


def test_record_out_of_range_and_missing_file(tmp_path):
    path = _ndjson(tmp_path, [_record([[[0, 1], [0, 1]]])] * 3)
    with pytest.raises(SketchError, match="it has 3 records, so there is no record 3"):
        load_ndjson(path, 3)
    with pytest.raises(SketchError, match="whole number"):
        load_ndjson(path, -1)
    with pytest.raises(SketchError, match="no such file"):
        load_ndjson(tmp_path / "gone.ndjson")
    with pytest.raises(SketchError, match="no such file"):
        count_records(tmp_path / "gone.ndjson")


def test_every_shared_record_imports():
    folder = shared_data_or_skip("sketches", "quickdraw", "ndjson")
    files = sorted(folder.glob("*.ndjson"))
    assert files
    for path in files:
        n = count_records(path)
        assert n == 25, path.name  # the README: 25 per category
        for r in range(n):
            sk = load_ndjson(path, r)
            assert sk.strokes and all(np.all(np.isfinite(s.points)) for s in sk.strokes)
