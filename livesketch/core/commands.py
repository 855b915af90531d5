"""Every user edit as a tiny command object with ``do`` and ``undo``.

Commands refer to things by id, never by list position, and keep just enough to undo
themselves. ``do`` must be callable again after ``undo`` (redo). Each command emits the
change event of what it touched. The app wraps them in QUndoCommands whose ``redo``
calls ``do``; one drag makes one command (the UI previews during the drag and pushes
the command on release).
"""

from __future__ import annotations

import abc
import copy
from dataclasses import dataclass, field, replace

import numpy as np

from livesketch.core.document import Document
from livesketch.core.model import (
    STROKE_ROLES,
    Binding,
    ControlPoint,
    Joint,
    Keyframe,
    Layer,
    MotionAdjust,
    Pin,
    Stroke,
    Track,
)


class Command(abc.ABC):
    """Base class: ``text`` names the edit for the Edit menu ("Undo Move point 3")."""

    text = "Edit"

    @abc.abstractmethod
    def do(self, doc: Document) -> None:
        """Apply the edit (also used for redo)."""

    @abc.abstractmethod
    def undo(self, doc: Document) -> None:
        """Take the edit back, leaving the document as before ``do``."""


def _index_of(items: list, item_id: int, what: str) -> int:
    for i, item in enumerate(items):
        if item.id == item_id:
            return i
    raise KeyError(f"no {what} {item_id}")


# --------------------------------------------------------------------- control points


@dataclass
class AddPoint(Command):
    """Add a control point with one keyframe at ``frame``."""

    frame: int
    x: float
    y: float
    motion_id: int = 0
    point_id: int | None = None  # chosen on first do when None
    name: str = ""
    text = "Add point"

    def do(self, doc: Document) -> None:
        motion = doc.project.motion(self.motion_id)
        if self.point_id is None:
            self.point_id = motion.next_point_id()
        if any(p.id == self.point_id for p in motion.points):
            raise ValueError(f"control point {self.point_id} already exists")
        point = ControlPoint(self.point_id, name=self.name)
        point.keyframes[self.frame] = Keyframe(self.frame, float(self.x), float(self.y))
        motion.points.append(point)
        doc.events.emit("points", (self.point_id,), motion_id=self.motion_id)

    def undo(self, doc: Document) -> None:
        motion = doc.project.motion(self.motion_id)
        del motion.points[_index_of(motion.points, self.point_id, "control point")]
        doc.events.emit("points", (self.point_id,), motion_id=self.motion_id)


@dataclass
class DeletePoint(Command):
    """Delete a control point, with its keyframes, track and binding."""

    point_id: int
    motion_id: int = 0
    _saved: tuple | None = field(default=None, repr=False)
    text = "Delete point"

    def do(self, doc: Document) -> None:
        motion = doc.project.motion(self.motion_id)
        index = _index_of(motion.points, self.point_id, "control point")
        binding = doc.project.binding(self.motion_id, self.point_id)
        b_index = doc.project.bindings.index(binding) if binding is not None else -1
        self._saved = (index, motion.points[index], b_index, binding)
        del motion.points[index]
        if binding is not None:
            del doc.project.bindings[b_index]
        doc.events.emit("points", (self.point_id,), motion_id=self.motion_id)
        if binding is not None:
            doc.events.emit("bindings", (self.point_id,), motion_id=self.motion_id)

    def undo(self, doc: Document) -> None:
        index, point, b_index, binding = self._saved
        doc.project.motion(self.motion_id).points.insert(index, point)
        if binding is not None:
            doc.project.bindings.insert(b_index, binding)
            doc.events.emit("bindings", (self.point_id,), motion_id=self.motion_id)
        doc.events.emit("points", (self.point_id,), motion_id=self.motion_id)


@dataclass
class RenamePoint(Command):
    point_id: int
    name: str
    motion_id: int = 0
    _old: str = ""
    text = "Rename point"

    def do(self, doc: Document) -> None:
        point = doc.project.motion(self.motion_id).point(self.point_id)
        self._old, point.name = point.name, self.name
        doc.events.emit("points", (self.point_id,), motion_id=self.motion_id)

    def undo(self, doc: Document) -> None:
        doc.project.motion(self.motion_id).point(self.point_id).name = self._old
        doc.events.emit("points", (self.point_id,), motion_id=self.motion_id)


@dataclass
class SetKeyframe(Command):
    """Add or move the keyframe of a point on one frame (a drag on any frame).

    The point's track is patched at that frame at once, so the trail shows the drag
    before the tracker's re-solve arrives (that arrives as :class:`SetTrack`).
    """

    point_id: int
    frame: int
    x: float
    y: float
    motion_id: int = 0
    _old_key: Keyframe | None = field(default=None, repr=False)
    _old_track: Track | None = field(default=None, repr=False)
    text = "Move point"

    def do(self, doc: Document) -> None:
        point = doc.project.motion(self.motion_id).point(self.point_id)
        self._old_key = point.keyframes.get(self.frame)
        self._old_track = point.track
        point.keyframes[self.frame] = Keyframe(self.frame, float(self.x), float(self.y))
        if point.track is not None and 0 <= self.frame < len(point.track.positions):
            patched = copy.deepcopy(point.track)
            patched.positions[self.frame] = (self.x, self.y)
            patched.visible[self.frame] = True
            patched.solved_for = {}  # made for no keyframes: neither the old nor the new
            point.track = patched
        doc.events.emit("keyframes", (self.point_id,), motion_id=self.motion_id, frame=self.frame)

    def undo(self, doc: Document) -> None:
        point = doc.project.motion(self.motion_id).point(self.point_id)
        if self._old_key is None:
            point.keyframes.pop(self.frame, None)
        else:
            point.keyframes[self.frame] = self._old_key
        point.track = self._old_track
        doc.events.emit("keyframes", (self.point_id,), motion_id=self.motion_id, frame=self.frame)


@dataclass
class RemoveKeyframe(Command):
    """Remove a point's keyframe; its last keyframe cannot go (delete the point instead)."""

    point_id: int
    frame: int
    motion_id: int = 0
    _old: Keyframe | None = field(default=None, repr=False)
    text = "Remove keyframe"

    def do(self, doc: Document) -> None:
        point = doc.project.motion(self.motion_id).point(self.point_id)
        if self.frame not in point.keyframes:
            raise KeyError(f"point {point.label} has no keyframe on frame {self.frame}")
        if len(point.keyframes) == 1:
            raise ValueError(
                f"point {point.label} needs at least one keyframe; delete the point instead"
            )
        self._old = point.keyframes.pop(self.frame)
        doc.events.emit("keyframes", (self.point_id,), motion_id=self.motion_id, frame=self.frame)

    def undo(self, doc: Document) -> None:
        point = doc.project.motion(self.motion_id).point(self.point_id)
        point.keyframes[self.frame] = self._old
        doc.events.emit("keyframes", (self.point_id,), motion_id=self.motion_id, frame=self.frame)


@dataclass
class SetTrack(Command):
    """Store a tracker result (None clears it) so undo brings back the previous trajectory."""

    point_id: int
    track: Track | None
    motion_id: int = 0
    _old: Track | None = field(default=None, repr=False)
    text = "Track point"

    def do(self, doc: Document) -> None:
        point = doc.project.motion(self.motion_id).point(self.point_id)
        self._old, point.track = point.track, self.track
        doc.events.emit("tracks", (self.point_id,), motion_id=self.motion_id)

    def undo(self, doc: Document) -> None:
        doc.project.motion(self.motion_id).point(self.point_id).track = self._old
        doc.events.emit("tracks", (self.point_id,), motion_id=self.motion_id)


@dataclass
class SetVideoOutline(Command):
    """Use an outline the user drew around the object (None goes back to GrabCut)."""

    outline: np.ndarray | None
    motion_id: int = 0
    _old: np.ndarray | None = field(default=None, repr=False)
    text = "Draw object outline"

    def do(self, doc: Document) -> None:
        motion = doc.project.motion(self.motion_id)
        outline = None
        if self.outline is not None:
            outline = np.array(self.outline, dtype=np.float64).reshape(-1, 2)
            if len(outline) < 3 or not np.isfinite(outline).all():
                raise ValueError("an outline needs at least three points with finite coordinates")
        self._old, motion.outline = motion.outline, outline
        doc.events.emit("motions", (self.motion_id,), attribute="outline")

    def undo(self, doc: Document) -> None:
        doc.project.motion(self.motion_id).outline = self._old
        doc.events.emit("motions", (self.motion_id,), attribute="outline")


# --------------------------------------------------------------------- strokes and layers


@dataclass
class AddStroke(Command):
    """Add a drawn or imported stroke on top of the others (its id is chosen on first do)."""

    points: np.ndarray
    color: str = "#000000"
    width: float = 2.0
    layer_id: int = 0
    closed: bool = False
    stroke_id: int | None = None
    text = "Draw stroke"

    def do(self, doc: Document) -> None:
        sketch = doc.project.sketch
        sketch.layer(self.layer_id)  # fails clearly for a layer that does not exist
        if self.stroke_id is None:
            self.stroke_id = sketch.next_stroke_id()
        stroke = Stroke(self.stroke_id, np.array(self.points, dtype=np.float64), self.color,
                        float(self.width), layer_id=self.layer_id, closed=self.closed)
        if len(stroke.points) == 0 or not np.isfinite(stroke.points).all():
            raise ValueError("a stroke needs at least one point with finite coordinates")
        sketch.strokes.append(stroke)
        doc.events.emit("strokes", (self.stroke_id,))

    def undo(self, doc: Document) -> None:
        strokes = doc.project.sketch.strokes
        del strokes[_index_of(strokes, self.stroke_id, "stroke")]
        doc.events.emit("strokes", (self.stroke_id,))


@dataclass
class EraseStrokes(Command):
    """Erase strokes; undo puts each back at its place in the drawing order."""

    stroke_ids: tuple[int, ...]
    _saved: list = field(default_factory=list, repr=False)
    _unlinked: list = field(default_factory=list, repr=False)
    text = "Erase stroke"

    def do(self, doc: Document) -> None:
        strokes = doc.project.sketch.strokes
        wanted = set(self.stroke_ids)
        missing = wanted - {s.id for s in strokes}
        if missing:
            raise KeyError(f"no stroke {sorted(missing)[0]}")
        self._saved = [(i, s) for i, s in enumerate(strokes) if s.id in wanted]
        strokes[:] = [s for s in strokes if s.id not in wanted]
        # a piece whose predecessor is erased starts a line of its own
        self._unlinked = [(s, s.continues) for s in strokes if s.continues in wanted]
        for s, _ in self._unlinked:
            s.continues = None
        doc.events.emit("strokes", tuple(self.stroke_ids))

    def undo(self, doc: Document) -> None:
        strokes = doc.project.sketch.strokes
        for stroke, prev in self._unlinked:
            stroke.continues = prev
        for index, stroke in self._saved:
            strokes.insert(index, stroke)
        doc.events.emit("strokes", tuple(self.stroke_ids))


@dataclass
class SplitStroke(Command):
    """Cut a stroke at arc-length positions into pieces that still make one line.

    The first piece keeps the stroke's id, the others get ``new_ids`` (chosen on the
    first ``do`` when not given, and kept for redo); each piece continues the one before
    (:mod:`livesketch.core.stroke_chains`), a closed stroke's pieces round a cycle. The
    pieces take the stroke's place in the drawing order and its style and role; a
    stroke that continued it now continues its last piece. Undo puts the stroke back.
    """

    stroke_id: int
    at: tuple[float, ...]
    new_ids: tuple[int, ...] | None = None
    _saved: tuple | None = field(default=None, repr=False)
    text = "Split stroke"

    def do(self, doc: Document) -> None:
        from livesketch.core.stroke_chains import cut_polyline

        strokes = doc.project.sketch.strokes
        index = _index_of(strokes, self.stroke_id, "stroke")
        old = strokes[index]
        pieces = cut_polyline(old.points, old.closed, self.at)
        if self.new_ids is None:
            first = doc.project.sketch.next_stroke_id()
            self.new_ids = tuple(range(first, first + len(pieces) - 1))
        if len(self.new_ids) != len(pieces) - 1:
            raise ValueError(f"a split into {len(pieces)} pieces needs {len(pieces) - 1} new ids")
        taken = {s.id for s in strokes} & set(self.new_ids)
        if taken:
            raise ValueError(f"stroke id {sorted(taken)[0]} is already used")
        ids = (old.id, *self.new_ids)
        made = [replace(old, id=ids[k], points=pts, closed=False,
                        continues=ids[k - 1] if k else (ids[-1] if old.closed else old.continues))
                for k, pts in enumerate(pieces)]
        followers = [st for st in strokes if st.continues == old.id and st.id != old.id]
        self._saved = (index, old, [(st.id, st.continues) for st in followers])
        for st in followers:
            st.continues = ids[-1]
        strokes[index:index + 1] = made
        doc.events.emit("strokes", ids)

    def undo(self, doc: Document) -> None:
        index, old, followers = self._saved
        strokes = doc.project.sketch.strokes
        ids = {old.id, *self.new_ids}
        strokes[:] = [st for st in strokes if st.id not in ids]
        strokes.insert(index, old)
        for sid, prev in followers:
            doc.project.sketch.stroke(sid).continues = prev
        doc.events.emit("strokes", (old.id, *self.new_ids))


@dataclass
class _SetStrokeAttribute(Command):
    """Set one attribute on several strokes; keeps each stroke's old value for undo."""

    stroke_ids: tuple[int, ...]
    value: object
    _old: dict = field(default_factory=dict, repr=False)
    attribute = ""

    def check(self, doc: Document) -> None:
        """Raise ValueError when ``value`` is not allowed."""

    def do(self, doc: Document) -> None:
        self.check(doc)
        sketch = doc.project.sketch
        strokes = [sketch.stroke(i) for i in self.stroke_ids]
        self._old = {s.id: getattr(s, self.attribute) for s in strokes}
        for s in strokes:
            setattr(s, self.attribute, self.value)
        doc.events.emit("strokes", tuple(self.stroke_ids), attribute=self.attribute)

    def undo(self, doc: Document) -> None:
        sketch = doc.project.sketch
        for stroke_id, old in self._old.items():
            setattr(sketch.stroke(stroke_id), self.attribute, old)
        doc.events.emit("strokes", tuple(self.stroke_ids), attribute=self.attribute)


@dataclass
class SetStrokeRole(_SetStrokeAttribute):
    """Mark strokes as normal or decoration (decoration strokes stay still)."""

    attribute = "role"
    text = "Set stroke role"

    def check(self, doc: Document) -> None:
        if self.value not in STROKE_ROLES:
            roles = ", ".join(STROKE_ROLES)
            raise ValueError(f"a stroke role is one of {roles}, not {self.value!r}")


@dataclass
class SetStrokeRigidity(_SetStrokeAttribute):
    """Set the rigidity multiplier (>= 1) of strokes (the rigidity brush)."""

    attribute = "rigidity"
    text = "Set rigidity"

    def check(self, doc: Document) -> None:
        number = isinstance(self.value, int | float) and not isinstance(self.value, bool)
        if not (number and np.isfinite(self.value) and self.value >= 1):
            raise ValueError(f"rigidity must be a number of at least 1, not {self.value!r}")
        self.value = float(self.value)


@dataclass
class SetStrokeLayer(_SetStrokeAttribute):
    """Move strokes into a layer (the layer brush)."""

    attribute = "layer_id"
    text = "Move to layer"

    def check(self, doc: Document) -> None:
        doc.project.sketch.layer(self.value)


@dataclass
class AddLayer(Command):
    """Add an empty layer on top."""

    name: str = ""
    layer_id: int | None = None
    text = "Add layer"

    def do(self, doc: Document) -> None:
        sketch = doc.project.sketch
        if self.layer_id is None:
            self.layer_id = sketch.next_layer_id()
        z = max((layer.z for layer in sketch.layers), default=-1) + 1
        sketch.layers.append(Layer(self.layer_id, name=self.name, z=z))
        doc.events.emit("layers", (self.layer_id,))

    def undo(self, doc: Document) -> None:
        layers = doc.project.sketch.layers
        del layers[_index_of(layers, self.layer_id, "layer")]
        doc.events.emit("layers", (self.layer_id,))


@dataclass
class RemoveLayer(Command):
    """Remove an empty layer (move its strokes elsewhere first); the last layer stays."""

    layer_id: int
    _saved: tuple | None = field(default=None, repr=False)
    text = "Remove layer"

    def do(self, doc: Document) -> None:
        sketch = doc.project.sketch
        if len(sketch.layers) == 1:
            raise ValueError("a drawing keeps at least one layer")
        if any(s.layer_id == self.layer_id for s in sketch.strokes):
            raise ValueError(f"layer {self.layer_id} still holds strokes; move them first")
        index = _index_of(sketch.layers, self.layer_id, "layer")
        self._saved = (index, sketch.layers.pop(index))
        doc.events.emit("layers", (self.layer_id,))

    def undo(self, doc: Document) -> None:
        index, layer = self._saved
        doc.project.sketch.layers.insert(index, layer)
        doc.events.emit("layers", (self.layer_id,))


# --------------------------------------------------------------------- sketch-side points


@dataclass
class SetBinding(Command):
    """Place (or drag) a control point on the sketch; ``user_set`` keeps it from re-mapping."""

    point_id: int
    x: float
    y: float
    motion_id: int = 0
    user_set: bool = True
    _old: Binding | None = field(default=None, repr=False)
    _index: int = -1
    text = "Move mapped point"

    def do(self, doc: Document) -> None:
        bindings = doc.project.bindings
        old = doc.project.binding(self.motion_id, self.point_id)
        self._old = copy.copy(old)
        new = Binding(self.motion_id, self.point_id, float(self.x), float(self.y), self.user_set)
        if old is None:
            self._index = -1
            bindings.append(new)
        else:
            self._index = bindings.index(old)
            bindings[self._index] = new
        doc.events.emit("bindings", (self.point_id,), motion_id=self.motion_id)

    def undo(self, doc: Document) -> None:
        bindings = doc.project.bindings
        current = doc.project.binding(self.motion_id, self.point_id)
        index = bindings.index(current)
        if self._old is None:
            del bindings[index]
        else:
            bindings[index] = self._old
        doc.events.emit("bindings", (self.point_id,), motion_id=self.motion_id)


@dataclass
class SetBindings(Command):
    """Replace all automatic bindings at once (the result of "Map points").

    Bindings the user has dragged (``user_set``) are kept unless ``keep_user_set`` is False.
    """

    bindings: list[Binding]
    keep_user_set: bool = True
    _old: list = field(default_factory=list, repr=False)
    text = "Map points"

    def do(self, doc: Document) -> None:
        self._old = list(doc.project.bindings)
        kept = [b for b in self._old if b.user_set] if self.keep_user_set else []
        taken = {(b.motion_id, b.point_id) for b in kept}
        fresh = [copy.copy(b) for b in self.bindings if (b.motion_id, b.point_id) not in taken]
        doc.project.bindings = kept + fresh
        doc.events.emit("bindings")

    def undo(self, doc: Document) -> None:
        doc.project.bindings = list(self._old)
        doc.events.emit("bindings")


@dataclass
class AddPin(Command):
    x: float
    y: float
    pin_id: int | None = None
    text = "Add pin"

    def do(self, doc: Document) -> None:
        if self.pin_id is None:
            self.pin_id = doc.project.next_pin_id()
        doc.project.pins.append(Pin(self.pin_id, float(self.x), float(self.y)))
        doc.events.emit("pins", (self.pin_id,))

    def undo(self, doc: Document) -> None:
        pins = doc.project.pins
        del pins[_index_of(pins, self.pin_id, "pin")]
        doc.events.emit("pins", (self.pin_id,))


class _RemoveFromProject(Command):
    """Remove one pin or joint by id; undo puts it back at its place in the list.

    Subclasses name the project list (``collection``, also the event kind) and the id.
    """

    collection = ""

    @property
    @abc.abstractmethod
    def item_id(self) -> int:
        """The id of the pin or joint removed."""

    def do(self, doc: Document) -> None:
        items = getattr(doc.project, self.collection)
        index = _index_of(items, self.item_id, self.collection[:-1])
        self._saved = (index, items.pop(index))
        doc.events.emit(self.collection, (self.item_id,))

    def undo(self, doc: Document) -> None:
        index, item = self._saved
        getattr(doc.project, self.collection).insert(index, item)
        doc.events.emit(self.collection, (self.item_id,))


@dataclass
class RemovePin(_RemoveFromProject):
    pin_id: int
    _saved: tuple | None = field(default=None, repr=False)
    collection = "pins"
    text = "Remove pin"

    @property
    def item_id(self) -> int:
        return self.pin_id


@dataclass
class MovePin(Command):
    pin_id: int
    x: float
    y: float
    _old: tuple | None = field(default=None, repr=False)
    text = "Move pin"

    def do(self, doc: Document) -> None:
        pins = doc.project.pins
        pin = pins[_index_of(pins, self.pin_id, "pin")]
        self._old = (pin.x, pin.y)
        pin.x, pin.y = float(self.x), float(self.y)
        doc.events.emit("pins", (self.pin_id,))

    def undo(self, doc: Document) -> None:
        pins = doc.project.pins
        pin = pins[_index_of(pins, self.pin_id, "pin")]
        pin.x, pin.y = self._old
        doc.events.emit("pins", (self.pin_id,))


@dataclass
class AddJoint(Command):
    layer_a: int
    layer_b: int
    x: float
    y: float
    auto: bool = False
    joint_id: int | None = None
    text = "Add joint"

    def do(self, doc: Document) -> None:
        if self.layer_a == self.layer_b:
            raise ValueError("a joint connects two different layers")
        doc.project.sketch.layer(self.layer_a)
        doc.project.sketch.layer(self.layer_b)
        if self.joint_id is None:
            self.joint_id = doc.project.next_joint_id()
        joint = Joint(self.joint_id, self.layer_a, self.layer_b, float(self.x), float(self.y),
                      self.auto)
        doc.project.joints.append(joint)
        doc.events.emit("joints", (self.joint_id,))

    def undo(self, doc: Document) -> None:
        joints = doc.project.joints
        del joints[_index_of(joints, self.joint_id, "joint")]
        doc.events.emit("joints", (self.joint_id,))


@dataclass
class RemoveJoint(_RemoveFromProject):
    joint_id: int
    _saved: tuple | None = field(default=None, repr=False)
    collection = "joints"
    text = "Remove joint"

    @property
    def item_id(self) -> int:
        return self.joint_id


@dataclass
class MoveJoint(Command):
    """Move a joint; a moved automatic joint becomes the user's (re-meshing keeps it)."""

    joint_id: int
    x: float
    y: float
    _old: Joint | None = field(default=None, repr=False)
    text = "Move joint"

    def do(self, doc: Document) -> None:
        joints = doc.project.joints
        index = _index_of(joints, self.joint_id, "joint")
        self._old = joints[index]
        joints[index] = replace(self._old, x=float(self.x), y=float(self.y), auto=False)
        doc.events.emit("joints", (self.joint_id,))

    def undo(self, doc: Document) -> None:
        joints = doc.project.joints
        joints[_index_of(joints, self.joint_id, "joint")] = self._old
        doc.events.emit("joints", (self.joint_id,))


@dataclass
class SetAdjustment(Command):
    """Replace a motion's adjustment (scale, rotation, offset, time range, speed, ...)."""

    adjust: MotionAdjust
    motion_id: int = 0
    _old: MotionAdjust | None = field(default=None, repr=False)
    text = "Adjust motion"

    def do(self, doc: Document) -> None:
        a = self.adjust
        if not (a.scale > 0 and a.speed > 0 and 0 <= a.smoothing <= 1 and a.loop_blend >= 0):
            raise ValueError("scale and speed must be positive, smoothing between 0 and 1")
        if a.start < 0 or (a.end != -1 and a.end < a.start):
            raise ValueError(f"the frame range {a.start}..{a.end} is empty or negative")
        self._old = doc.project.adjust.get(self.motion_id)
        doc.project.adjust[self.motion_id] = replace(a)
        doc.events.emit("adjust", (self.motion_id,))

    def undo(self, doc: Document) -> None:
        if self._old is None:
            doc.project.adjust.pop(self.motion_id, None)
        else:
            doc.project.adjust[self.motion_id] = self._old
        doc.events.emit("adjust", (self.motion_id,))


@dataclass
class Macro(Command):
    """Several commands as one undo step (e.g. one brush stroke over many strokes)."""

    commands: list[Command]
    text: str = "Edit"

    def do(self, doc: Document) -> None:
        done: list[Command] = []
        try:
            for command in self.commands:
                command.do(doc)
                done.append(command)
        except Exception:
            for command in reversed(done):
                command.undo(doc)
            raise

    def undo(self, doc: Document) -> None:
        for command in reversed(self.commands):
            command.undo(doc)
