"""The document model: plain dataclasses with numpy arrays, no Qt.

Everything the user makes lives here: the video reference, control points with their
keyframes and tracks, the sketch with its strokes and layers, the bindings of control
points onto the sketch, pins, joints and the motion adjustment. Edits go through the
commands in :mod:`livesketch.core.commands`, which call the small mutators below and
emit change events (:mod:`livesketch.core.events`) that the UI subscribes to.

Ids, not list positions, identify points, strokes and layers, so commands stay valid
while other edits reorder or delete things.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

#: Distinct colours for control points, cycled by id (the video and sketch panes show a
#: point with the same number and colour).
POINT_COLORS = (
    "#e6194b", "#3cb44b", "#4363d8", "#f58231", "#911eb4", "#42d4f4", "#f032e6",
    "#bfef45", "#fabed4", "#469990", "#dcbeff", "#9a6324", "#800000", "#aaffc3",
    "#808000", "#000075",
)
#: Colours that mark layers in the sketch pane.
LAYER_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2")

ROLE_NORMAL = "normal"
ROLE_DECORATION = "decoration"
STROKE_ROLES = (ROLE_NORMAL, ROLE_DECORATION)


def _arrays_equal(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return a.shape == b.shape and bool(np.array_equal(a, b))


@dataclass
class VideoRef:
    """A video the project uses; ``path`` is stored relative to the project file."""

    path: str
    fps: float = 0.0
    width: int = 0
    height: int = 0
    frames: int = 0


@dataclass
class Keyframe:
    """A user-given position of a control point on one frame (a hard constraint)."""

    frame: int
    x: float
    y: float


@dataclass
class Track:
    """A tracked trajectory.

    Attributes
    ----------
    positions : ndarray, shape (T, 2)
        Position per frame (interpolated through occlusions).
    visible : ndarray of bool, shape (T,)
        False where the point is occluded.
    cost : float
        The trajectory's energy E_tr (paper Eq. 1).
    """

    positions: np.ndarray
    visible: np.ndarray
    cost: float = 0.0
    #: The keyframes ``{frame: (x, y)}`` it was made for: those the tracker solved it
    #: for, or a project file's keyframes of its point; None where unknown (taken as its
    #: point's keyframes now), ``{}`` for none (a track patched at a drag until its
    #: re-solve comes; saved so, it reads back so). Not compared: a track restored by an
    #: undo keeps the keyframes it was made for, so the app can tell it from one made
    #: for the keyframes its point has now.
    solved_for: dict | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        self.positions = np.asarray(self.positions, dtype=np.float64).reshape(-1, 2)
        self.visible = np.asarray(self.visible, dtype=bool).reshape(-1)
        if len(self.visible) != len(self.positions):
            raise ValueError("a track needs one visibility flag per position")

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Track):
            return NotImplemented
        return (
            _arrays_equal(self.positions, other.positions)
            and _arrays_equal(self.visible, other.visible)
            and self.cost == other.cost
        )


#: Serial numbers of the control points made in this run of the program.
_POINT_SERIALS = itertools.count()


@dataclass
class ControlPoint:
    """A point the user clicked on the moving object, with its keyframes and track.

    ``serial`` tells this point from another made later with the same ``id`` (the last
    point deleted, a new one added): a tracker session that knew the first must not take
    the second for it. Not saved, not compared; a copy keeps it (it is the same point).
    """

    id: int
    name: str = ""
    color: str = ""
    keyframes: dict[int, Keyframe] = field(default_factory=dict)
    track: Track | None = None
    serial: int = field(default_factory=lambda: next(_POINT_SERIALS), compare=False,
                        repr=False)

    def __post_init__(self) -> None:
        if not self.color:
            self.color = POINT_COLORS[self.id % len(POINT_COLORS)]
        if not self.name:
            self.name = f"Point {self.id + 1}"

    @property
    def label(self) -> str:
        """The number shown beside the point in both panes."""
        return str(self.id + 1)

    def keyframe_xy(self) -> dict[int, tuple[float, float]]:
        """``{frame: (x, y)}`` of its keyframes: what the tracker is given, and what a
        track says it was made for (``Track.solved_for``)."""
        return {k.frame: (k.x, k.y) for k in self.keyframes.values()}

    def track_is_stale(self) -> bool:
        """Whether its track was made for other keyframes than it has now
        (``Track.solved_for``): patched at a drag until the re-solve comes, or made
        before a keyframe was removed. A track made for unknown keyframes (None) counts
        as made for these."""
        return self.track is not None and self.track.solved_for not in (None,
                                                                        self.keyframe_xy())


@dataclass
class Motion:
    """One video and the control points tracked in it.

    ``outline`` is the object's outline on the reference frame drawn by the user,
    (n, 2) in video pixels, used instead of GrabCut when set (cluttered backgrounds).
    """

    id: int
    video: VideoRef
    points: list[ControlPoint] = field(default_factory=list)
    outline: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.outline is not None:
            self.outline = np.asarray(self.outline, dtype=np.float64).reshape(-1, 2)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Motion):
            return NotImplemented
        return (
            (self.id, self.video, self.points) == (other.id, other.video, other.points)
            and _arrays_equal(self.outline, other.outline)
        )

    def point(self, point_id: int) -> ControlPoint:
        for p in self.points:
            if p.id == point_id:
                return p
        raise KeyError(f"no control point {point_id} in motion {self.id}")

    def next_point_id(self) -> int:
        return max((p.id for p in self.points), default=-1) + 1


@dataclass
class Stroke:
    """One polyline of the drawing.

    Attributes
    ----------
    points : ndarray, shape (n, 2)
        The polyline in sketch coordinates.
    color : str
        ``"#rrggbb"`` or ``"#rrggbbaa"``.
    width : float
        Line width in sketch units.
    role : str
        ``"normal"`` (deformed) or ``"decoration"`` (stays still).
    rigidity : float
        Rigidity multiplier (>= 1) of the stroke-preserving term.
    layer_id : int
        The layer the stroke belongs to.
    closed : bool
        Whether the last point joins the first.
    continues : int or None
        The stroke whose last point this one's first point continues: a brush that
        painted part of a stroke split it there (:mod:`livesketch.core.stroke_chains`),
        and the pieces still draw and export as one line. Strokes linked round in a
        cycle make one closed line.
    """

    id: int
    points: np.ndarray
    color: str = "#000000"
    width: float = 2.0
    role: str = ROLE_NORMAL
    rigidity: float = 1.0
    layer_id: int = 0
    closed: bool = False
    continues: int | None = None

    def __post_init__(self) -> None:
        self.points = np.asarray(self.points, dtype=np.float64).reshape(-1, 2)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Stroke):
            return NotImplemented
        return (
            self.id == other.id
            and _arrays_equal(self.points, other.points)
            and (self.color, self.width, self.role, self.rigidity, self.layer_id, self.closed,
                 self.continues)
            == (other.color, other.width, other.role, other.rigidity, other.layer_id,
                other.closed, other.continues)
        )


@dataclass
class Layer:
    """A group of strokes with its own mesh; ``z`` orders layers (higher is drawn later)."""

    id: int
    name: str = ""
    color: str = ""
    z: int = 0
    motion_id: int = 0  # which motion (video) drives this layer

    def __post_init__(self) -> None:
        if not self.color:
            self.color = LAYER_COLORS[self.id % len(LAYER_COLORS)]
        if not self.name:
            self.name = f"Layer {self.id + 1}"


@dataclass
class Sketch:
    """The drawing: strokes and layers on a canvas of ``width`` x ``height`` sketch units."""

    width: float = 512.0
    height: float = 512.0
    strokes: list[Stroke] = field(default_factory=list)
    layers: list[Layer] = field(default_factory=lambda: [Layer(0)])
    source: str = ""  # where it was imported from, for the user's information

    def stroke(self, stroke_id: int) -> Stroke:
        for s in self.strokes:
            if s.id == stroke_id:
                return s
        raise KeyError(f"no stroke {stroke_id}")

    def layer(self, layer_id: int) -> Layer:
        for layer in self.layers:
            if layer.id == layer_id:
                return layer
        raise KeyError(f"no layer {layer_id}")

    def next_stroke_id(self) -> int:
        return max((s.id for s in self.strokes), default=-1) + 1

    def next_layer_id(self) -> int:
        return max((layer.id for layer in self.layers), default=-1) + 1


@dataclass
class Binding:
    """Where a control point sits on the sketch.

    ``user_set`` is True when the user dragged it; automatic re-mapping then leaves it alone.
    """

    motion_id: int
    point_id: int
    x: float
    y: float
    user_set: bool = False


@dataclass
class Pin:
    """A stationary control point on the sketch (paper: "Pin Point" tool)."""

    id: int
    x: float
    y: float


@dataclass
class Joint:
    """A shared constraint that keeps two layers attached at one point."""

    id: int
    layer_a: int
    layer_b: int
    x: float
    y: float
    auto: bool = True


@dataclass
class MotionAdjust:
    """The user's adjustment of a motion before it drives the drawing.

    Attributes
    ----------
    scale : float
        Scales the displacements (1 = as in the video).
    rotation : float
        Rotation of the displacements, degrees, counter-clockwise on screen.
    offset : tuple of float
        Constant offset added to every target, sketch units.
    start, end : int
        Frame range of the video used; ``end`` = -1 means the last frame.
    speed : float
        Playback speed (2 = twice as fast).
    loop : bool
        Blend the end smoothly into the start so the animation loops.
    loop_blend : int
        Frames over which the loop blend happens.
    smoothing : float
        Temporal smoothing strength, 0 (off) to 1.
    """

    scale: float = 1.0
    rotation: float = 0.0
    offset: tuple[float, float] = (0.0, 0.0)
    start: int = 0
    end: int = -1
    speed: float = 1.0
    loop: bool = False
    loop_blend: int = 8
    smoothing: float = 0.0


@dataclass
class ExportSettings:
    """The last export choices, kept so the export dialog reopens as the user left it."""

    path: str = ""
    scale: float = 1.0
    width: int = 0
    fps: float = 0.0
    background: str = "#ffffff"
    loop_count: int = 0
    svg_precision: float = 0.1


@dataclass
class Project:
    """A whole Live Sketch document."""

    motions: list[Motion] = field(default_factory=list)
    sketch: Sketch = field(default_factory=Sketch)
    bindings: list[Binding] = field(default_factory=list)
    pins: list[Pin] = field(default_factory=list)
    joints: list[Joint] = field(default_factory=list)
    auto_joints: bool = True
    adjust: dict[int, MotionAdjust] = field(default_factory=dict)  # by motion id
    reference_frame: int = 0
    export: ExportSettings = field(default_factory=ExportSettings)

    def motion(self, motion_id: int = 0) -> Motion:
        for m in self.motions:
            if m.id == motion_id:
                return m
        raise KeyError(f"no motion {motion_id}")

    def adjustment(self, motion_id: int = 0) -> MotionAdjust:
        """The motion's adjustment, or the identity adjustment; reading never adds one
        (edits go through :class:`~livesketch.core.commands.SetAdjustment`)."""
        return self.adjust.get(motion_id) or MotionAdjust()

    def binding(self, motion_id: int, point_id: int) -> Binding | None:
        for b in self.bindings:
            if b.motion_id == motion_id and b.point_id == point_id:
                return b
        return None

    def next_pin_id(self) -> int:
        return max((p.id for p in self.pins), default=-1) + 1

    def next_joint_id(self) -> int:
        return max((j.id for j in self.joints), default=-1) + 1
