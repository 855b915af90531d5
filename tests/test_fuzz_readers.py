"""Fuzzing the readers with hypothesis: any input ends in the format's own error class or a
result, within 2 s and without more than 1 GB of Python allocations, never another
exception (a traceback)."""

from __future__ import annotations

import json
import tempfile
import tracemalloc
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from livesketch.core.errors import PointsError, ProjectError, SketchError

FUZZ = settings(max_examples=120, deadline=2000,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
GB = 2**30

json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-2**70, 2**70)
    | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=20),
    lambda inner: st.lists(inner, max_size=6) | st.dictionaries(st.text(max_size=10), inner,
                                                                   max_size=6),
    max_leaves=40,
)


def _readers():
    from livesketch.commands.deform import load_targets
    from livesketch.core.project_file import load_project
    from livesketch.io.motion_file import read_motion
    from livesketch.io.points_file import read_points
    from livesketch.io.svg_import import load_svg

    return {"points": (read_points, PointsError, ".json"),
            "motion": (read_motion, PointsError, ".json"),
            "targets": (load_targets, PointsError, ".json"),
            "project": (load_project, ProjectError, ".livesketch"),
            "svg": (load_svg, SketchError, ".svg")}


def _check(kind: str, data: bytes) -> None:
    read, error, ending = _readers()[kind]
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"input{ending}"
        path.write_bytes(data)
        tracemalloc.start()
        try:
            read(str(path))
        except error:
            pass
        finally:
            peak = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
        assert peak < GB


def _template(kind: str) -> dict:
    if kind == "points":
        return {"points": [{"id": 0, "frame": 0, "x": 1.0, "y": 2.0, "name": "a"}]}
    if kind == "motion":
        return {"format": "livesketch.motion", "version": 1,
                "video": {"path": "v.mp4", "fps": 24, "width": 64, "height": 48, "frames": 2},
                "points": [{"id": 0, "keyframes": {"0": [1, 2]}, "track": [[1, 2], [3, 4]],
                            "visible": [True, False], "cost": 1.0}]}
    if kind == "targets":
        return {"fps": 24, "points": [{"id": 0, "rest": [1, 2], "track": [[1, 2], [3, 4]]}]}
    from livesketch.core.project_file import project_to_dict
    from livesketch.project_builder import example_project

    return project_to_dict(example_project(), None)


def _paths(doc, prefix=()):
    """Every (path, value) inside a JSON document."""
    yield prefix, doc
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc[:4]):
            yield from _paths(v, (*prefix, i))


def _replace(doc, path, value):
    if not path:
        return value
    doc = json.loads(json.dumps(doc))
    node = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return doc


KINDS = ["points", "motion", "targets", "project"]


@pytest.mark.parametrize("kind", [*KINDS, "svg"])
@FUZZ
@given(data=st.binary(max_size=2000))
def test_random_bytes(kind, data):
    _check(kind, data)


@pytest.mark.parametrize("kind", KINDS)
@FUZZ
@given(doc=json_values)
def test_random_json(kind, doc):
    _check(kind, json.dumps(doc).encode())


@pytest.mark.parametrize("kind", KINDS)
@FUZZ
@given(data=st.data())
def test_a_valid_document_with_one_field_replaced(kind, data):
    template = _template(kind)
    paths = [p for p, _ in _paths(template)]
    path = data.draw(st.sampled_from(paths))
    value = data.draw(json_values)
    _check(kind, json.dumps(_replace(template, path, value)).encode())


svg_attr = st.sampled_from(["d", "points", "x", "y", "width", "height", "r", "cx", "rx",
                            "transform", "style", "stroke", "fill", "stroke-width", "class",
                            "viewBox", "href", "id"])
svg_tag = st.sampled_from(["path", "g", "rect", "circle", "ellipse", "line", "polyline",
                           "polygon", "use", "style", "defs", "symbol", "svg"])
svg_value = st.text(alphabet="0123456789.-eE ,MmLlCcQqAaZzHhVvSsTt#()%:;{}abcdrgpx",
                    max_size=40)


@st.composite
def svg_documents(draw, depth=0):
    def element(d):
        tag = draw(svg_tag)
        attrs = " ".join(f'{a}="{draw(svg_value)}"' for a in draw(st.lists(svg_attr,
                                                                           max_size=4,
                                                                           unique=True)))
        kids = "".join(element(d + 1) for _ in range(draw(st.integers(0, 2 if d < 3 else 0))))
        text = draw(svg_value) if tag == "style" else ""
        return f"<{tag} {attrs}>{text}{kids}</{tag}>"

    body = "".join(element(0) for _ in range(draw(st.integers(0, 4))))
    return (f'<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/'
            f'xlink" viewBox="{draw(svg_value)}">{body}</svg>')


@FUZZ
@given(doc=svg_documents())
def test_random_svg_structure(doc):
    _check("svg", doc.encode())
