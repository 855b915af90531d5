"""Motion transfer: mesh the drawing, deform it with stroke-preserving ARAP, layers and joints.

Entry points, all functions over numpy arrays:

- :func:`build_mesh` (strokes -> ``V, F``), :func:`precompute` / :func:`solve` (libigl
  style, one mesh), :class:`LayeredRig` (several layers, joints, pins);
- :func:`deform_animation`: stroke and handle arrays -> :class:`AnimationGeometry` for
  every frame;
- :func:`auto_joints`, and the distortion measures :func:`procrustes_residual`, :func:`mips`.
"""

from livesketch.deform.animate import build_rig, deform_animation
from livesketch.deform.joints import auto_joints
from livesketch.deform.layers import LayeredRig, LayerMesh
from livesketch.deform.mesh import build_mesh
from livesketch.deform.metrics import mips, procrustes_residual
from livesketch.deform.rig import precompute, solve

__all__ = [
    "LayerMesh", "LayeredRig", "auto_joints", "build_mesh", "build_rig", "deform_animation",
    "mips", "precompute", "procrustes_residual", "solve",
]
