"""The generated mannequin as a posable obstacle: a Simbody multibody of rigid segments.

``posable(body, pose_deg=..., motion=...)`` turns a generated Body (``mannequins.generate``
or ``mannequins.get``) into a ``PosableMannequin``, which a ``DrapeScene`` takes among its
obstacles. The kinematics, the prescribed motion and the contact all live in C++
(cpp/fabricdrape/sim/articulated_body.hpp, joint_motion.hpp); this module only builds the
segment meshes and converts degrees to radians.

Segments (name: parent, joint centre from ``body.joints_m``):

    root         (welded; the torso, head and legs; frame origin = body frame origin)
    upper_arm_l: root,        shoulder_l        upper_arm_r: root,        shoulder_r
    forearm_l:   upper_arm_l, elbow_l (+hand)   forearm_r:   upper_arm_r, elbow_r (+hand)

Joints are named by their joint centre: ``shoulder_l``, ``elbow_l``, ``shoulder_r``,
``elbow_r``. Angles are three degrees (rx, ry, rz), a body-fixed X-Y-Z Euler sequence
(Simbody's Gimbal): the segment turns about the parent segment's x axis (the body's left),
then the new y, then the new z (forward). All zero is the generated A-pose. A positive rz
turns counter-clockwise seen from the front: it RAISES the left arm sideways and LOWERS the
right one (so ``{"shoulder_l": (0, 0, 40), "shoulder_r": (0, 0, -40)}`` raises both).

Segment meshes. Each segment's contact shape is a closed, oriented triangle mesh (signed
distance, ``_core.MeshShape`` solid mode), re-meshed from the generator's own implicit
components of that segment (marching cubes + projection, meshing.mesh_field), rather than cut
out of the body mesh by ``parts`` and capped: the components are closed surfaces already, so
every segment is watertight by construction (no cap triangulation of irregular label
boundaries), and an arm segment's round-cone ends are spheres about the joint centre, so
turning a joint slides one rounded end inside the other instead of opening a hole at a cut.
The root is the body's field without the arms. Costs: the generator's girth calibration
(about 5 s) and one meshing per segment; the rest pose's union of segments differs from the
blended body only in the 6 mm blends at the shoulders and elbows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .. import _core
from ..body import Body
from ..errors import InvalidInputError
from . import meshing, sdf
from .generator import BODY_PARTS, GRID_STEP_M, _Builder, _calibrate
from .measurements import resolve

#: Segment names, parents first.
SEGMENTS = ("root", "upper_arm_l", "forearm_l", "upper_arm_r", "forearm_r")
#: Segment -> (parent segment, joint name = key of Body.joints_m); the root has no joint.
SEGMENT_JOINTS = {"upper_arm_l": ("root", "shoulder_l"), "forearm_l": ("upper_arm_l", "elbow_l"),
                  "upper_arm_r": ("root", "shoulder_r"), "forearm_r": ("upper_arm_r", "elbow_r")}
#: The joints a script can set, in SEGMENTS order.
JOINTS = tuple(j for _, j in SEGMENT_JOINTS.values())
_ARM_PARTS = tuple(p for p in BODY_PARTS if p.startswith(("upper_arm", "forearm")))


@dataclass(frozen=True)
class PosableMannequin:
    """A posable mannequin obstacle (immutable). Attributes:

    body: the Body it was built from; center_m: where the body frame's origin is placed in the
    world (m); segments: SEGMENTS; joints_m: (5, 3) segment frame origins in the body frame
    (m, root = 0); meshes: per segment (V, F), V in the segment frame (m), F int32 outward;
    shapes: per segment ``_core.MeshShape`` (solid); keyframes_deg: joint -> ((t_s, (rx, ry,
    rz) deg), ...), the table each joint follows; build_s: wall time of the build, s.
    """

    body: Body
    center_m: Tuple[float, float, float]
    segments: Tuple[str, ...]
    joints_m: np.ndarray
    meshes: Tuple[Tuple[np.ndarray, np.ndarray], ...]
    shapes: tuple
    keyframes_deg: Dict[str, tuple]
    build_s: float = 0.0
    kind: str = "posable"
    velocity_m_s: Tuple[float, float, float] = (0.0, 0.0, 0.0)  #: no constant translation
    params: dict = field(default_factory=dict)

    @property
    def moving(self) -> bool:
        """True if any joint's angles change over time."""
        return any(len({a for _, a in keys}) > 1 for keys in self.keyframes_deg.values())

    @property
    def mesh(self):
        """None: a posable body has no fixed mesh; the drape draws its segments at their pose
        read from the C++ state (drape.Run.obstacle_meshes), see also meshes_at()."""
        return None

    def posed(self, pose_deg: Optional[Mapping] = None, motion: Optional[Sequence] = None,
              *, center_m=None) -> "PosableMannequin":
        """The same segments (meshes shared, nothing re-meshed) with a new pose / motion (as
        ``posable``) and optionally a new placement. Raises InvalidInputError as ``posable``."""
        problems: List[str] = []
        keys = _keyframes(pose_deg, motion, problems)
        c = self.center_m if center_m is None else _center(center_m, problems)
        if problems:
            raise InvalidInputError("posable: " + "; ".join(problems))
        pm = replace(self, keyframes_deg=keys, center_m=c)
        _check_native(pm)
        return pm

    def spec(self) -> "_core.ArticulatedBodySpec":
        """The C++ description: segments, parents, joint centres, mesh shapes, motions (rad)."""
        segs = []
        for k, name in enumerate(self.segments):
            parent, joint = SEGMENT_JOINTS.get(name, ("", None))
            motion = [_core.JointKeyframe(t, np.radians(np.asarray(a, float)))
                      for t, a in self.keyframes_deg.get(joint, ())]
            segs.append(_core.ArticulatedSegment(name, parent, self.joints_m[k], self.shapes[k],
                                                 motion=motion))
        return _core.ArticulatedBodySpec(f"posable {self.body.name}",
                                         _core.Pose(np.eye(3), np.asarray(self.center_m, float)), segs)

    def add_to_scene(self, sim: "_core.Scene") -> "_core.ArticulatedBody":
        """Adds the segments to a ``_core.Scene``; returns the handle (obstacle indices)."""
        return _core.add_articulated_body(sim, self.spec())

    def posed_meshes(self, posed: Sequence, handle) -> List[Tuple[np.ndarray, np.ndarray]]:
        """The segment meshes in the world at the poses of ``posed`` (``Drape.obstacles()``,
        posed from the C++ state), ``handle`` from ``add_to_scene``."""
        return self._placed([posed[i].pose for i in handle.obstacle_indices])

    def meshes_at(self, t_s: float) -> List[Tuple[np.ndarray, np.ndarray]]:
        """The segment meshes in the world at time ``t_s`` (s), posed by Simbody (a scene of
        its own with a 2 x 2 node cloth far away; nothing is integrated)."""
        mesh = _core.make_rectangle(0.01, 0.01, 2, 2)
        x0 = np.asarray(_core.horizontal_sheet(mesh.pattern_uv_m, 100.0), float)
        from .. import fabrics
        model = _core.ClothModel(mesh, [fabrics.get("cotton-rayon").native], _core.ClothModelOptions())
        sim = _core.Scene(model, x0.reshape(-1))
        handle = self.add_to_scene(sim)
        return self._placed(_core.articulated_shape_poses(sim, handle, float(t_s)))

    def _placed(self, poses) -> List[Tuple[np.ndarray, np.ndarray]]:
        out = []
        for (V, F), X in zip(self.meshes, poses):
            R, p = np.asarray(X.R_WS), np.asarray(X.p_WS)
            out.append((V @ R.T + p, F))
        return out

    def config(self) -> dict:
        """JSON-ready description (for config.json)."""
        return {"kind": self.kind, "body": self.body.name, "center_m": list(self.center_m),
                "segments": list(self.segments),
                "keyframes_deg": {j: [[t, list(a)] for t, a in k] for j, k in self.keyframes_deg.items()}
                } | self.params


def _center(center_m, problems: List[str]) -> Tuple[float, float, float]:
    c = np.asarray(center_m, float).reshape(-1)
    if c.shape != (3,) or not np.all(np.isfinite(c)):
        problems.append(f"center_m = {center_m!r}: must be 3 finite numbers (m)")
        return (0.0, 0.0, 0.0)
    return (float(c[0]), float(c[1]), float(c[2]))


def _check_native(pm: PosableMannequin) -> None:
    """The C++ rules on the spec (check_articulated_body), e.g. anything the Python checks
    let through."""
    bad = _core.check_articulated_body(pm.spec())
    if bad:
        raise InvalidInputError("posable: " + "; ".join(v.message() for v in bad))


def _angles(where: str, joint, value, problems: List[str]) -> Optional[Tuple[float, float, float]]:
    if joint not in JOINTS:
        problems.append(f"{where}: joint {joint!r} is unknown (rule: one of {', '.join(JOINTS)})")
        return None
    a = np.asarray(value, float).reshape(-1) if np.ndim(value) <= 1 else np.full(4, np.nan)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        problems.append(f"{where}[{joint!r}] = {value!r}: must be 3 finite angles in degrees "
                        "(rx, ry, rz; body-fixed X-Y-Z)")
        return None
    return (float(a[0]), float(a[1]), float(a[2]))


def _keyframes(pose_deg, motion, problems: List[str]) -> Dict[str, tuple]:
    pose: Dict[str, tuple] = {}
    if pose_deg is not None:
        if not isinstance(pose_deg, Mapping):
            problems.append(f"pose_deg = {pose_deg!r}: must be a dict joint -> (rx, ry, rz) deg")
        else:
            for j, v in pose_deg.items():
                a = _angles("pose_deg", j, v, problems)
                if a is not None:
                    pose[j] = a
    tables: Dict[str, list] = {}
    for k, item in enumerate(motion or ()):
        try:
            t, angles = item
            t = float(t)
        except (TypeError, ValueError):
            problems.append(f"motion[{k}] = {item!r}: must be (t_s, {{joint: (rx, ry, rz) deg}})")
            continue
        if not math.isfinite(t):
            problems.append(f"motion[{k}] time = {t!r}: must be a finite number (s)")
            continue
        if not isinstance(angles, Mapping):
            problems.append(f"motion[{k}] angles = {angles!r}: must be a dict joint -> (rx, ry, rz) deg")
            continue
        for j, v in angles.items():
            a = _angles(f"motion[{k}]", j, v, problems)
            if a is not None:
                tables.setdefault(j, []).append((t, a))
    out: Dict[str, tuple] = {}
    for j in JOINTS:
        keys = tables.get(j, [])
        for (t0, _), (t1, _) in zip(keys, keys[1:]):
            if not t1 > t0:
                problems.append(f"motion: joint {j!r} has keyframes at t = {t0:g} s then {t1:g} s "
                                "(rule: each joint's times must increase strictly)")
        if j in pose and keys:
            if keys[0][0] <= 0.0:
                problems.append(f"pose_deg[{j!r}] and motion at t = {keys[0][0]:g} s both set the "
                                "start (rule: a joint in both needs its first keyframe at t > 0; "
                                "pose_deg is then its pose at t = 0)")
            keys = [(0.0, pose[j])] + keys
        elif j in pose:
            keys = [(0.0, pose[j])]
        if keys:
            out[j] = tuple(keys)
    return out


def _segment_fields(body: Body):
    """The generator's implicit model of ``body`` rebuilt from its measurements, and the
    shift from the model's frame to the body's (the generator centres the mesh)."""
    m = {k: v for k, v in body.measurements_cm.items() if k != "armpit_height"}
    builder = _Builder(resolve(m), "body")
    model, _, _ = _calibrate(builder, _ARM_PARTS)
    shift = np.asarray(body.joints_m["neck"], float) - builder.joints["neck"]
    off = max(float(np.abs(np.asarray(body.joints_m[j]) - builder.joints[j] - shift).max())
              for j in JOINTS)
    if off > 1e-3:
        raise InvalidInputError(f"posable: body {body.name!r}: its joints are {1000 * off:.2f} mm from "
                                "those its measurements generate (rule: a generated body, unchanged)")
    return model, shift


def _component_field(comps):
    def f(P):
        out = np.full(len(P), 1.0)
        for c in comps:
            out = sdf.smooth_min(out, c.field(P), c.blend_m)
        return out
    return f


def posable(body: Body, pose_deg: Optional[Mapping] = None, motion: Optional[Sequence] = None, *,
            center_m=(0.0, 0.0, 0.0), grid_step_m: float = GRID_STEP_M) -> PosableMannequin:
    """A posable mannequin from a generated ``body`` (``kind="body"``).

    pose_deg: joint -> (rx, ry, rz) degrees, held from t = 0 (joints not named stay in the
    A-pose). motion: keyframes ``[(t_s, {joint: (rx, ry, rz)}), ...]``; each joint follows the
    keyframes that name it, smoothstep-blended (C1, stops at each keyframe), held before the
    first and after the last; a joint also in ``pose_deg`` starts there at t = 0 (its first
    keyframe must then be at t > 0). Joints: JOINTS; angle convention: the module docstring.
    center_m: the body frame's origin in the world (m). Raises InvalidInputError naming every
    bad joint, angle or time at once, or for a body that is not a generated whole body.
    """
    import time

    t0 = time.perf_counter()
    problems: List[str] = []
    if not isinstance(body, Body):
        raise InvalidInputError(f"posable: body = {type(body).__name__}: must be a fabricdrape Body")
    if body.parts is None or tuple(body.part_names) != BODY_PARTS or not body.measurements_cm:
        raise InvalidInputError(f"posable: body {body.name!r}: must be a generated whole body "
                                "(mannequins.generate() or mannequins.get(size), kind 'body') with "
                                "its parts, joints and measurements")
    c = _center(center_m, problems)
    keys = _keyframes(pose_deg, motion, problems)
    if problems:
        raise InvalidInputError("posable: " + "; ".join(problems))
    model, shift = _segment_fields(body)
    joints = np.zeros((len(SEGMENTS), 3))
    meshes, shapes, tris = [], [], {}
    for k, name in enumerate(SEGMENTS):
        if name == "root":
            field_fn = lambda P: model.field(P, _ARM_PARTS)  # noqa: E731
            lo, hi = model.bounds()
            lo[1] = -0.005
        else:
            joints[k] = body.joints_m[SEGMENT_JOINTS[name][1]]
            comps = [cc for cc in model.components if cc.part == name]
            field_fn = _component_field(comps)
            lo = np.min([cc.lo for cc in comps], axis=0) - 0.01
            hi = np.max([cc.hi for cc in comps], axis=0) + 0.01
        V, F = meshing.mesh_field(field_fn, lo, hi, grid_step_m)
        V = V + shift - joints[k]  # model frame -> body frame -> segment frame
        shape = _core.MeshShape(np.ascontiguousarray(V), np.ascontiguousarray(F, np.int32))
        if not shape.solid:
            raise InvalidInputError(f"posable: segment {name!r}: mesh is not closed and oriented "
                                    f"({'; '.join(shape.warnings)}) (rule: every segment must be solid)")
        for a in (V, F):
            a.setflags(write=False)
        meshes.append((V, F))
        shapes.append(shape)
        tris[name] = int(len(F))
    pm = PosableMannequin(body=body, center_m=c,
                          segments=SEGMENTS, joints_m=joints, meshes=tuple(meshes),
                          shapes=tuple(shapes), keyframes_deg=keys,
                          params={"triangles": tris, "grid_step_m": grid_step_m})
    _check_native(pm)
    object.__setattr__(pm, "build_s", time.perf_counter() - t0)
    return pm
