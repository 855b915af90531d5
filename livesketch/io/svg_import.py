"""SVG import: the drawable elements of an SVG file as polyline strokes.

The XML is walked with :mod:`xml.etree` (groups, ``<use>`` copies, transforms, inherited
styles, a simple ``<style>`` sheet); path data is parsed by svgpathtools. Curves become
polylines whose distance from the true curve stays within ``tolerance`` sketch units; a
straight segment costs two points, a gentle curve a few.

Sketch coordinates are the root's user units shifted so the viewBox's top-left corner is
the origin; ``Sketch.width/height`` is the viewBox size (or the ``width``/``height``
attributes when there is no viewBox). Stroke widths are scaled with the transforms.

A filled shape without a stroke becomes its outline (closed strokes of width
``OUTLINE_WIDTH`` in the fill colour), so a solid silhouette still gives a drawing.
"""

from __future__ import annotations

import math
import os
import re
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import svgpathtools

from livesketch.core.errors import SketchError
from livesketch.core.model import Sketch, Stroke

MAX_FILE_BYTES = 50 * 2**20
MAX_ELEMENTS = 100_000
MAX_SEGMENTS = 250_000
MAX_POINTS = 2_000_000
#: Elements that <use> copies may add (a nested <use> can multiply exponentially).
MAX_USE_COPIES = 20_000
MAX_STROKES = 50_000
#: Deeper nesting than this is not a drawing (and would exhaust Python's stack).
MAX_DEPTH = 200
#: Width, in sketch units, of the outline strokes made from fill-only shapes.
OUTLINE_WIDTH = 1.0

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_NUMBER_RE = re.compile(_NUMBER)
_SKIPPED = {
    "defs", "symbol", "clipPath", "mask", "marker", "pattern", "title", "desc", "metadata",
    "style", "script", "text", "image", "linearGradient", "radialGradient", "filter",
    "foreignObject",
}
_GROUPS = {"svg", "g", "a", "switch"}  # and <symbol> when a <use> instances it
_SHAPES = {"path", "line", "polyline", "polygon", "rect", "circle", "ellipse"}
_INHERITED = ("stroke", "fill", "stroke-width", "stroke-opacity", "fill-opacity", "color",
              "visibility")
_LENGTH_UNITS = {"": 1.0, "px": 1.0, "pt": 4 / 3, "pc": 16.0, "mm": 96 / 25.4,
                 "cm": 96 / 2.54, "in": 96.0, "em": 16.0, "ex": 8.0}


def _local(tag: object) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def _fail(path: Path, why: str) -> SketchError:
    return SketchError(f"{path} could not be imported as a drawing: {why}")


# -- values ---------------------------------------------------------------------------------

def _length(text: str | None, default: float = 0.0, reference: float = 0.0) -> float:
    """An SVG length in user units; ``%`` is relative to ``reference``."""
    if text is None:
        return default
    m = re.fullmatch(rf"\s*({_NUMBER})\s*([a-zA-Z%]*)\s*", text)
    if not m:
        return default
    value, unit = float(m.group(1)), m.group(2).lower()
    if unit == "%":
        return value / 100.0 * reference
    return value * _LENGTH_UNITS.get(unit, 1.0)


def _parse_color(text: str, current: str) -> tuple[tuple[int, int, int], float] | None:
    """``(rgb, alpha)`` of a paint, or None for ``none`` / fully transparent."""
    from PIL import ImageColor

    text = text.strip()
    low = text.lower()
    if low in ("none", "transparent", ""):
        return None
    if low == "currentcolor":
        return _parse_color(current, "black") if current.lower() != "currentcolor" else None
    if low.startswith("url("):  # gradient or pattern: its fallback colour, else black
        rest = text[text.find(")") + 1 :].strip()
        return _parse_color(rest, current) if rest else ((0, 0, 0), 1.0)
    m = re.fullmatch(r"rgba\(([^)]*)\)", low)
    if m:
        parts = [p.strip() for p in m.group(1).split(",")]
        if len(parts) == 4:
            try:
                rgb = ImageColor.getrgb(f"rgb({','.join(parts[:3])})")[:3]
                alpha = float(parts[3][:-1]) / 100 if parts[3].endswith("%") else float(parts[3])
                return rgb, min(max(alpha, 0.0), 1.0)
            except ValueError:
                return ((0, 0, 0), 1.0)
    try:
        rgba = ImageColor.getrgb(text)
    except ValueError:
        return ((0, 0, 0), 1.0)  # an unknown colour still draws, as browsers draw black
    return tuple(rgba[:3]), (rgba[3] / 255.0 if len(rgba) == 4 else 1.0)


def _hex(rgb: tuple[int, int, int], alpha: float) -> str:
    code = "#{:02x}{:02x}{:02x}".format(*rgb)
    return code if alpha >= 0.999 else code + f"{round(alpha * 255):02x}"


def _opacity(text: str | None) -> float:
    """An opacity, ``0.5`` or ``50%``, clamped to [0, 1]; 1 when absent or unreadable."""
    value = _length(text, 1.0, reference=1.0)  # "%" is relative to 1
    return min(max(value, 0.0), 1.0)


def _parse_transform(text: str) -> np.ndarray:
    """A ``transform`` attribute as a 3x3 affine matrix (raises ValueError when malformed).

    svgpathtools parses it, but skips a malformed part with a warning; a drawing placed
    wrongly without a word is worse than a clear refusal, so the warning becomes an error.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("error", svgpathtools.parser.SVGSyntaxWarning)
        try:
            return svgpathtools.parser.parse_transform(text)
        except svgpathtools.parser.SVGSyntaxWarning:
            raise ValueError(f"cannot read {text.strip()[:40]!r}") from None


# -- styles ------------------------------------------------------------------------------------

def _declarations(text: str) -> dict[str, str]:
    out = {}
    for item in text.split(";"):
        if ":" in item:
            key, value = item.split(":", 1)
            out[key.strip().lower()] = value.replace("!important", "").strip()
    return out


def _style_sheet(root: ET.Element) -> list[tuple[str, str, dict[str, str]]]:
    """Rules of ``<style>`` elements with simple selectors: ``tag``, ``.class``, ``#id``.

    The sheet is tokenised by tinycss2 in one linear pass: regular expressions over an
    unclosed rule or comment backtracked quadratically (100 KB took 85 s).
    """
    import tinycss2

    rules = []
    for el in root.iter():
        if _local(el.tag) != "style" or not el.text:
            continue
        for rule in tinycss2.parse_stylesheet(el.text, skip_comments=True,
                                              skip_whitespace=True):
            if rule.type != "qualified-rule":
                continue  # at-rules (@media, @import ...) and parse errors are skipped
            decls = {}
            for decl in tinycss2.parse_declaration_list(rule.content, skip_comments=True,
                                                        skip_whitespace=True):
                if decl.type == "declaration":
                    decls[decl.lower_name] = tinycss2.serialize(decl.value).strip()
            for sel in tinycss2.serialize(rule.prelude).split(","):
                sel = sel.strip()
                m = re.fullmatch(r"([a-zA-Z][\w-]*)?(?:([.#])([\w-]+))?", sel)
                if sel and m:
                    rules.append((m.group(1) or "", (m.group(2) or "") + (m.group(3) or ""),
                                  decls))
    return rules


def _own_style(el: ET.Element, rules) -> dict[str, str]:
    """Presentation attributes < style sheet < ``style=``, as CSS orders them."""
    style = {k: v.strip() for k, v in el.attrib.items() if not k.startswith("{")}
    classes = set(el.get("class", "").split())
    tag, ident = _local(el.tag), el.get("id")
    for rule_tag, selector, decls in rules:
        if rule_tag and rule_tag != tag:
            continue
        if selector.startswith(".") and selector[1:] not in classes:
            continue
        if selector.startswith("#") and selector[1:] != ident:
            continue
        style.update(decls)
    style.update(_declarations(el.get("style", "")))
    return style


@dataclass
class _Context:
    matrix: np.ndarray
    style: dict[str, str]
    opacity: float


def _child_context(
    ctx: _Context, el: ET.Element, rules, path: Path, nested: bool
) -> _Context | None:
    """The context of ``el`` inside ``ctx``, or None when ``el`` is not displayed."""
    own = _own_style(el, rules)
    if own.get("display", "").lower() == "none":
        return None
    style = dict(ctx.style)
    for key in _INHERITED:
        if key in own and own[key].lower() != "inherit":
            style[key] = own[key]
    matrix = ctx.matrix
    if "transform" in el.attrib:
        try:
            matrix = matrix @ _parse_transform(el.get("transform"))
        except ValueError as exc:
            raise _fail(path, f"a <{_local(el.tag)}> has a bad transform ({exc})") from None
    if nested and _local(el.tag) == "svg":  # an inner <svg> is placed at its x, y
        shift = np.eye(3)
        shift[0, 2], shift[1, 2] = _length(el.get("x")), _length(el.get("y"))
        matrix = matrix @ shift
    opacity = ctx.opacity * _opacity(own.get("opacity"))
    return _Context(matrix, style, opacity)


# -- geometry ------------------------------------------------------------------------------------

def _shape_path_data(el: ET.Element, tag: str) -> str | None:
    """Path data of a basic shape (closed ones end in ``Z``); None when it has no area."""
    g = el.get
    if tag == "path":
        return g("d", "")
    if tag == "line":
        x1, y1, x2, y2 = (_length(g(k)) for k in ("x1", "y1", "x2", "y2"))
        return f"M{x1},{y1} L{x2},{y2}"
    if tag in ("polyline", "polygon"):
        nums = _NUMBER_RE.findall(g("points", ""))
        if len(nums) < 4:
            return None
        pairs = [f"{nums[i]},{nums[i + 1]}" for i in range(0, len(nums) - 1, 2)]
        return "M" + " L".join(pairs) + (" Z" if tag == "polygon" else "")
    if tag == "rect":
        x, y, w, h = (_length(g(k)) for k in ("x", "y", "width", "height"))
        if w <= 0 or h <= 0:
            return None
        rx, ry = g("rx"), g("ry")
        rx_v = _length(rx if rx not in (None, "auto") else ry)
        ry_v = _length(ry if ry not in (None, "auto") else rx)
        rx_v, ry_v = min(max(rx_v, 0.0), w / 2), min(max(ry_v, 0.0), h / 2)
        if rx_v == 0 or ry_v == 0:
            return f"M{x},{y} H{x + w} V{y + h} H{x} Z"
        a = f"A{rx_v},{ry_v} 0 0 1"
        return (f"M{x + rx_v},{y} H{x + w - rx_v} {a} {x + w},{y + ry_v} V{y + h - ry_v} "
                f"{a} {x + w - rx_v},{y + h} H{x + rx_v} {a} {x},{y + h - ry_v} V{y + ry_v} "
                f"{a} {x + rx_v},{y} Z")
    if tag in ("circle", "ellipse"):
        cx, cy = _length(g("cx")), _length(g("cy"))
        if tag == "circle":
            rx = ry = _length(g("r"))
        else:
            rx, ry = _length(g("rx")), _length(g("ry"))
        if rx <= 0 or ry <= 0:
            return None
        a = f"A{rx},{ry} 0 1 1"
        return f"M{cx + rx},{cy} {a} {cx - rx},{cy} {a} {cx + rx},{cy} Z"
    return None


def _subpath_chunks(d: str) -> list[tuple[str, bool]]:
    """Split path data at every moveto and closepath: ``(data, ends_with_z)`` pieces."""
    pieces = []
    for chunk in re.split(r"(?=[Mm])", d):
        for piece in re.split(r"(?<=[Zz])", chunk):
            if piece.strip():
                pieces.append((piece.strip(), piece.rstrip()[-1] in "Zz"))
    return pieces


def _parse_subpaths(d: str) -> list[tuple[svgpathtools.Path, bool]]:
    """svgpathtools paths, one per subpath, with their closed flags (raises ValueError)."""
    out = []
    current = start = 0j
    for piece, closed in _subpath_chunks(d):
        if piece[0] not in "Mm":
            current = start  # drawing on after a closepath starts at the subpath's start
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # degenerate arcs become lines: fine
            sub = svgpathtools.parse_path(piece, current_pos=current)
        if len(sub):
            start, current = sub[0].start, sub[-1].end
            out.append((sub, closed))
            continue
        # a lone moveto draws nothing but moves the current point
        nums = [float(v) for v in _NUMBER_RE.findall(piece[1:])[:2]]
        if piece[0] in "Mm" and len(nums) == 2:
            current = complex(*nums) + (current if piece[0] == "m" else 0)
            start = current
    return out


def _cubic_controls(seg) -> np.ndarray:
    """Control points (4,) complex of a Line or Bezier as an exact cubic."""
    if isinstance(seg, svgpathtools.Line):
        p0, p1 = seg.start, seg.end
        return np.array([p0, p0 + (p1 - p0) / 3, p0 + 2 * (p1 - p0) / 3, p1])
    if isinstance(seg, svgpathtools.QuadraticBezier):
        p0, c, p1 = seg.start, seg.control, seg.end
        return np.array([p0, p0 + 2 / 3 * (c - p0), p1 + 2 / 3 * (c - p1), p1])
    return np.array([seg.start, seg.control1, seg.control2, seg.end])


def _to_complex(matrix: np.ndarray, z: np.ndarray) -> np.ndarray:
    x = matrix[0, 0] * z.real + matrix[0, 1] * z.imag + matrix[0, 2]
    y = matrix[1, 0] * z.real + matrix[1, 1] * z.imag + matrix[1, 2]
    return x + 1j * y


def sample_subpath(
    segments: list, matrix: np.ndarray, tolerance: float, budget: int
) -> np.ndarray:
    """Sample one continuous subpath to a polyline within ``tolerance`` of the curve.

    Each segment gets ``n`` uniform parameter steps from the bound
    ``deviation <= max|B''| / (8 n^2)`` on its transformed curve, so lines cost one step
    and flat curves few.

    Parameters
    ----------
    segments : list of svgpathtools segments
        A continuous subpath in the element's own coordinates.
    matrix : ndarray, shape (3, 3)
        Affine transform to sketch coordinates.
    tolerance : float
        Maximal distance between the polyline and the curve, sketch units.
    budget : int
        The most points this subpath may produce (raises ValueError beyond).

    Returns
    -------
    ndarray, shape (n, 2)
        The polyline in sketch coordinates, including both end points.
    """
    sigma = float(np.linalg.svd(matrix[:2, :2], compute_uv=False)[0])
    cubic_rows, arc_rows, order = [], [], []
    for seg in segments:
        if isinstance(seg, svgpathtools.Arc):
            order.append((1, len(arc_rows)))
            arc_rows.append(seg)
        else:
            order.append((0, len(cubic_rows)))
            cubic_rows.append(_cubic_controls(seg))
    steps = np.ones(len(segments))
    kinds = np.array([k for k, _ in order])
    if cubic_rows:
        c = _to_complex(matrix, np.array(cubic_rows))  # affine maps of Beziers stay exact
        second = np.maximum(np.abs(c[:, 0] - 2 * c[:, 1] + c[:, 2]),
                            np.abs(c[:, 1] - 2 * c[:, 2] + c[:, 3]))
        n = np.sqrt(0.75 * second / tolerance)
        steps[kinds == 0] = np.maximum(1, np.ceil(n))
    if arc_rows:
        radius = np.array([max(abs(a.radius.real), abs(a.radius.imag)) for a in arc_rows])
        sweep = np.radians(np.abs([a.delta for a in arc_rows]))
        n = sweep * np.sqrt(sigma * radius / (8 * tolerance))
        steps[kinds == 1] = np.maximum(1, np.ceil(n))
    if not np.all(np.isfinite(steps)) or steps.sum() + 1 > budget:
        raise ValueError("too many points")
    steps = steps.astype(np.int64)
    pieces = []
    for (kind, row), n in zip(order, steps, strict=True):
        t = np.arange(n) / n
        if kind == 0:
            c = cubic_rows[row]
            mt = 1 - t
            z = (mt**3 * c[0] + 3 * mt**2 * t * c[1] + 3 * mt * t**2 * c[2] + t**3 * c[3])
        else:
            z = np.asarray(arc_rows[row].point(t), dtype=complex)
        pieces.append(z)
    pieces.append(np.array([segments[-1].end]))
    z = _to_complex(matrix, np.concatenate(pieces))
    return np.column_stack([z.real, z.imag])


def _clean(points: np.ndarray, closed: bool, scale: float) -> tuple[np.ndarray, bool]:
    """Drop repeated points; a path back at its start is closed without the duplicate."""
    eps = 1e-9 * max(scale, 1.0)
    keep = np.ones(len(points), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(points, axis=0), axis=1) > eps
    points = points[keep]
    if len(points) > 2 and np.linalg.norm(points[-1] - points[0]) <= eps:
        points, closed = points[:-1], True
    return points, closed and len(points) > 2


# -- the walk -------------------------------------------------------------------------------------

def _viewbox(root: ET.Element, path: Path) -> tuple[np.ndarray, float, float]:
    nums = [float(v) for v in _NUMBER_RE.findall(root.get("viewBox", ""))]
    width = _length(root.get("width"), 0.0)
    height = _length(root.get("height"), 0.0)
    matrix = np.eye(3)
    if len(nums) == 4:
        if nums[2] <= 0 or nums[3] <= 0:
            raise _fail(path, f"its viewBox {root.get('viewBox')!r} has no area")
        matrix[0, 2], matrix[1, 2] = -nums[0], -nums[1]
        return matrix, nums[2], nums[3]
    return matrix, width, height


def load_svg(path: str | os.PathLike[str], tolerance: float = 0.25) -> Sketch:
    """Import an SVG file as a :class:`~livesketch.core.model.Sketch`.

    Parameters
    ----------
    path : path-like
        The ``.svg`` file.
    tolerance : float
        Maximal distance between a sampled polyline and its curve, sketch units.

    Returns
    -------
    Sketch
        One stroke per subpath of every drawn element, all on layer 0.

    Raises
    ------
    SketchError
        Missing, too large, invalid XML, not an SVG, nothing drawable, or too detailed.
    """
    p = Path(path)
    if not (tolerance > 0 and math.isfinite(tolerance)):
        raise SketchError(f"the curve tolerance must be a positive number, got {tolerance}")
    if not p.is_file():
        raise _fail(p, "there is no such file")
    size = p.stat().st_size
    if size > MAX_FILE_BYTES:
        raise _fail(p, f"it is {size / 2**20:.0f} MB; drawings up to "
                       f"{MAX_FILE_BYTES // 2**20} MB are accepted")
    data = p.read_bytes()
    # Entity declarations can expand without bound ("billion laughs"); drawings never
    # need them, so refuse them before the parser sees them.
    if re.search(rb"<!ENTITY", data, flags=re.I):
        raise _fail(p, "it declares XML entities, which are not accepted")
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        raise _fail(p, f"it is not valid XML ({exc})") from None
    if _local(root.tag) != "svg":
        raise _fail(p, f"its root element is <{_local(root.tag)}>, not <svg>")
    n_elements = sum(1 for _ in root.iter())
    if n_elements > MAX_ELEMENTS:
        raise _fail(p, f"it has {n_elements} elements; at most {MAX_ELEMENTS} are accepted")
    n_numbers = sum(
        len(_NUMBER_RE.findall(el.get("d", "") + " " + el.get("points", "")))
        for el in root.iter() if _local(el.tag) in ("path", "polyline", "polygon")
    )
    if n_numbers // 2 > MAX_SEGMENTS:
        raise _fail(p, f"it has about {n_numbers // 2} path segments; at most "
                       f"{MAX_SEGMENTS} are accepted")

    matrix, width, height = _viewbox(root, p)
    rules = _style_sheet(root)
    base = _Context(matrix, {"fill": "black", "stroke": "none", "stroke-width": "1",
                             "color": "black"}, 1.0)
    strokes: list[Stroke] = []
    budget = [MAX_POINTS]

    by_id = {el.get("id"): el for el in root.iter() if el.get("id")}
    instanced = [0]
    active: list[str] = []  # ids being instanced by <use>, to catch a reference cycle
    parsed: dict[str, list] = {}

    def visit(el: ET.Element, ctx: _Context, depth: int = 0, via_use: bool = False) -> None:
        tag = _local(el.tag)
        if depth > MAX_DEPTH:
            raise _fail(p, f"its elements are nested more than {MAX_DEPTH} levels deep")
        if tag == "use":
            visit_use(el, ctx, depth)
            return
        is_group = tag in _GROUPS or (tag == "symbol" and via_use)
        if not is_group and (tag in _SKIPPED or tag not in _SHAPES):
            return
        sub = _child_context(ctx, el, rules, p, nested=el is not root)
        if sub is None:
            return
        if is_group:
            for child in el:
                visit(child, sub, depth + 1)
            return
        if sub.style.get("visibility", "visible").lower() in ("hidden", "collapse"):
            return
        _add_shape(el, tag, sub)

    def visit_use(el: ET.Element, ctx: _Context, depth: int) -> None:
        """A ``<use>``: the referenced element, moved by x, y, styled from the use."""
        href = el.get("href") or el.get("{http://www.w3.org/1999/xlink}href") or ""
        target = by_id.get(href[1:]) if href.startswith("#") else None
        if target is None:
            return  # a reference to another file or to nothing draws nothing
        if href in active:
            raise _fail(p, f"a <use> refers to {href} from inside itself")
        instanced[0] += sum(1 for _ in target.iter())
        if instanced[0] > MAX_USE_COPIES:
            raise _fail(p, f"its <use> copies make more than {MAX_USE_COPIES} elements")
        sub = _child_context(ctx, el, rules, p, nested=False)
        if sub is None:
            return
        shift = np.eye(3)
        shift[0, 2], shift[1, 2] = _length(el.get("x")), _length(el.get("y"))
        sub.matrix = sub.matrix @ shift
        active.append(href)
        try:
            visit(target, sub, depth + 1, via_use=True)
        finally:
            active.pop()

    def _add_shape(el: ET.Element, tag: str, ctx: _Context) -> None:
        d = _shape_path_data(el, tag)
        if d is None:
            return
        style = ctx.style
        stroke_paint = _parse_color(style.get("stroke", "none"), style.get("color", "black"))
        fill_paint = _parse_color(style.get("fill", "black"), style.get("color", "black"))
        sigma = math.sqrt(abs(np.linalg.det(ctx.matrix[:2, :2])))
        if stroke_paint is not None:
            rgb, alpha = stroke_paint
            alpha *= _opacity(style.get("stroke-opacity")) * ctx.opacity
            width = _length(style.get("stroke-width"), 1.0) * sigma
            outline = False
            if width <= 0:
                return
        elif fill_paint is not None and tag != "line":  # a line has no inside to fill
            rgb, alpha = fill_paint
            alpha *= _opacity(style.get("fill-opacity")) * ctx.opacity
            width, outline = OUTLINE_WIDTH, True
        else:
            return
        if alpha <= 0:
            return
        try:
            subpaths = parsed.get(d)
            if subpaths is None:  # <use> copies share their element's parse
                subpaths = parsed[d] = _parse_subpaths(d)
        except (ValueError, IndexError) as exc:
            ident = f" id={el.get('id')!r}" if el.get("id") else ""
            raise _fail(p, f"a <{tag}>{ident} has unreadable path data ({exc})") from None
        scale = max(width, height, 1.0)
        for segments, closed in subpaths:
            try:
                pts = sample_subpath(list(segments), ctx.matrix, tolerance, budget[0])
            except ValueError:
                raise _fail(p, f"its curves need more than {MAX_POINTS} points at a tolerance "
                               f"of {tolerance}; coordinates may be absurdly large") from None
            if not np.all(np.isfinite(pts)):
                raise _fail(p, "it has coordinates too large to represent")
            pts, closed = _clean(pts, closed or outline, scale)
            if len(strokes) >= MAX_STROKES:
                raise _fail(p, f"it has more than {MAX_STROKES} strokes; not a sketch")
            budget[0] -= len(pts)
            strokes.append(Stroke(len(strokes), pts, color=_hex(rgb, alpha), width=width,
                                  closed=closed))

    visit(root, base)
    if not strokes:
        raise _fail(p, "it contains nothing drawable (no visible path, line, polyline, "
                       "polygon, rect, circle or ellipse)")
    if width <= 0 or height <= 0:
        allpts = np.concatenate([s.points for s in strokes])
        width, height = (float(v) for v in np.maximum(allpts.max(axis=0), 1.0))
    return Sketch(width=float(width), height=float(height), strokes=strokes, source=str(p))
