"""Loading a body surface (mannequin, dress form, scan) from a mesh file.

``load_body(path, units=None, up=None, mesh_names=None)`` reads any format assimp 5.2 reads
(OBJ, STL, PLY, glTF/GLB, FBX, Collada, ...) through ``fabricdrape._core.read_mesh`` (all
meshes of the file merged, scene-graph transforms applied, bit-identical positions welded),
and returns a ``fabricdrape.body.Body`` in the engine's frame: metres, +Y up, lowest point
at y = 0, the centre of the horizontal bounding box at x = z = 0.

What is decided, in this order (each decision is stated in the ``BodyReport``):

1. Up axis. ``up="Y"`` or ``"Z"``; if not given, the axis with the larger extent of Y and Z
   (a standing body is taller than it is deep; a tie means Y). A Z-up file is turned to
   Y-up by the proper rotation (x, y, z) -> (x, z, -y) (a Blender-style file facing -Y then
   faces +Z, the Body convention).
2. Units. ``units`` in {"m", "dm", "cm", "mm"}; if not given, from the height h along the
   up axis in file units, assuming a human-sized body: 1.0 <= h <= 2.5 -> m,
   10 <= h <= 25 -> dm, 100 <= h <= 250 -> cm, 1000 <= h <= 2500 -> mm; any other h -> m
   with a warning. ``report.units_reason`` gives the height and the rule used.
3. Placement: translated so that min y = 0 and x, z are centred.
4. Checks (``fabricdrape._core.check_mesh``): warnings for boundary edges (not watertight),
   non-manifold edges, inconsistently oriented edges, degenerate faces, unreferenced
   vertices, a body smaller than 0.05 m or larger than 5 m (largest extent, after
   normalisation). Inside-out bodies (signed volume < 0) are flipped (every face re-wound)
   with a warning when the orientation is consistent (no inconsistent or non-manifold
   edge); for an open mesh the signed volume, and so this decision, is approximate.

Warnings go into ``report.warnings`` (strings); Python's ``warnings`` module is not used, so
a caller decides what to do with them.

Refused with ``InvalidInputError`` naming the file: a file that is missing or that assimp
cannot read, no triangle (empty mesh), NaN or infinite coordinates, a ``mesh_names`` that
matches nothing, and bad ``units`` / ``up`` / ``mesh_names`` arguments.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Iterable, Optional, Sequence

import numpy as np

from . import _core
from .body import Body, BodyReport
from .errors import InvalidInputError

#: Length of one file unit in metres.
UNIT_SCALE_M = {"m": 1.0, "dm": 0.1, "cm": 0.01, "mm": 0.001}

#: Human-height ranges (file units, inclusive) used to detect the unit, in the order tried.
HEIGHT_RANGES = (("m", 1.0, 2.5), ("dm", 10.0, 25.0), ("cm", 100.0, 250.0),
                 ("mm", 1000.0, 2500.0))

#: Bodies outside [TINY_M, HUGE_M] (largest extent after normalisation, m) get a warning.
TINY_M = 0.05
HUGE_M = 5.0

# Z-up -> Y-up: x' = x, y' = z, z' = -y (a rotation, det +1, so face orientation is kept).
_Z_TO_Y = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def _error(path: str, message: str) -> InvalidInputError:
    return InvalidInputError(f"load_body('{path}'): {message}")


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _detect_units(height: float) -> tuple[str, str, Optional[str]]:
    """(unit, reason, warning or None) for a body `height` in file units."""
    for unit, lo, hi in HEIGHT_RANGES:
        if lo <= height <= hi:
            return unit, (f"detected from the height along the up axis: {_fmt(height)} file "
                          f"units lies in [{_fmt(lo)}, {_fmt(hi)}], a human height in {unit}"), None
    ranges = ", ".join(f"{_fmt(lo)}-{_fmt(hi)} {u}" for u, lo, hi in HEIGHT_RANGES)
    reason = (f"height along the up axis {_fmt(height)} file units fits no human-height range "
              f"({ranges}); assumed m")
    return "m", reason, (f"units not given and not recognisable from the height "
                         f"{_fmt(height)}: assumed metres (pass units= to be sure)")


def load_body(path, units: Optional[str] = None, up: Optional[str] = None,
              mesh_names: Optional[Sequence[str]] = None, name: Optional[str] = None) -> Body:
    """Reads the body surface in ``path`` and normalises it to metres, +Y up, feet at y = 0.

    Args:
        path: mesh file (any format assimp reads).
        units: "m", "dm", "cm" or "mm" (the file's length unit), or None to detect it from the
            height (module docstring).
        up: "Y" or "Z" (the file's up axis; lower case accepted), or None to detect it.
        mesh_names: keep only these meshes / scene nodes (default: merge every mesh).
        name: label of the body (default: the file's stem).

    Returns:
        ``Body`` with read-only ``vertices`` (#V, 3) float64 in m and ``faces`` (#F, 3) int32,
        and a ``BodyReport`` of the checks and decisions.

    Raises:
        InvalidInputError naming the file (see the module docstring).
    """
    p = str(path)
    # --- arguments, all problems at once --------------------------------------------------
    problems = []
    if units is not None and units not in UNIT_SCALE_M:
        problems.append(f"units = {units!r}: must be one of 'm', 'dm', 'cm', 'mm' or None")
    up_axis = None
    if up is not None:
        if isinstance(up, str) and up.upper() in ("Y", "Z"):
            up_axis = up.upper()
        else:
            problems.append(f"up = {up!r}: must be 'Y', 'Z' or None")
    names: list[str] = []
    if mesh_names is not None:
        if isinstance(mesh_names, str):
            names = [mesh_names]
        elif isinstance(mesh_names, Iterable) and all(isinstance(n, str) for n in mesh_names):
            names = list(mesh_names)
        else:
            problems.append(f"mesh_names = {mesh_names!r}: must be a list of strings or None")
    if problems:
        raise _error(p, "; ".join(problems))

    # --- read (assimp) --------------------------------------------------------------------
    try:
        mesh = _core.read_mesh(p, names, False)
    except InvalidInputError as e:  # already names the file; say who asked
        raise _error(p, str(e)) from None
    V = np.array(mesh.V, dtype=np.float64)
    F = np.array(mesh.F, dtype=np.int32)
    if V.shape[0] == 0 or F.shape[0] == 0:
        raise _error(p, "the file holds no triangle")
    if not np.all(np.isfinite(V)):
        raise _error(p, "coordinates must be finite (NaN or infinite values found)")

    # --- up axis --------------------------------------------------------------------------
    ext = V.max(axis=0) - V.min(axis=0)
    if up_axis is None:
        up_axis = "Z" if ext[2] > ext[1] else "Y"
        up_reason = (f"detected: extent along Y {_fmt(ext[1])}, along Z {_fmt(ext[2])} file "
                     f"units; the larger is up (a tie means Y)")
    else:
        up_reason = "given"
    if up_axis == "Z":
        V = V @ _Z_TO_Y.T

    # --- units ----------------------------------------------------------------------------
    warnings: list[str] = []
    height_file = float(V[:, 1].max() - V[:, 1].min())
    if units is None:
        units, units_reason, w = _detect_units(height_file)
        if w:
            warnings.append(w)
    else:
        units_reason = f"given (height along the up axis {_fmt(height_file)} {units})"
    V = V * UNIT_SCALE_M[units]

    # --- placement: feet at y = 0, centred horizontally -----------------------------------
    lo, hi = V.min(axis=0), V.max(axis=0)
    V = V - np.array([0.5 * (lo[0] + hi[0]), lo[1], 0.5 * (lo[2] + hi[2])])  # min y = 0 exactly

    # --- checks ---------------------------------------------------------------------------
    c = _core.check_mesh(V, F)
    orientable = c.inconsistent_edges == 0 and c.non_manifold_edges == 0
    if orientable and c.signed_volume < 0:
        F = F[:, [0, 2, 1]].copy()
        note = "" if c.watertight else " (the mesh is open, so the volume is approximate)"
        warnings.append(f"inside-out: signed volume {_fmt(c.signed_volume)} m^3 < 0{note}; "
                        f"every face flipped")
        c = _core.check_mesh(V, F)
    if c.boundary_edges:
        warnings.append(f"not watertight: {c.boundary_edges} boundary edges (holes); contact "
                        f"treats the body as a thin shell")
    if c.non_manifold_edges:
        warnings.append(f"non-manifold: {c.non_manifold_edges} edges shared by 3 or more faces")
    if c.inconsistent_edges:
        warnings.append(f"inconsistently oriented: {c.inconsistent_edges} edges traversed the "
                        f"same way by both faces")
    if c.degenerate_faces:
        warnings.append(f"degenerate: {c.degenerate_faces} zero-area faces")
    if c.unreferenced_vertices:
        warnings.append(f"{c.unreferenced_vertices} vertices used by no face")
    size = float((V.max(axis=0) - V.min(axis=0)).max())
    if size < TINY_M:
        warnings.append(f"tiny body: largest extent {_fmt(size)} m < {_fmt(TINY_M)} m "
                        f"(wrong units?)")
    elif size > HUGE_M:
        warnings.append(f"huge body: largest extent {_fmt(size)} m > {_fmt(HUGE_M)} m "
                        f"(wrong units?)")

    report = BodyReport(
        num_vertices=int(c.num_vertices), num_faces=int(c.num_faces),
        watertight=bool(c.watertight), manifold=c.non_manifold_edges == 0,
        oriented=bool(c.closed_and_oriented and c.signed_volume > 0),
        boundary_edges=int(c.boundary_edges), non_manifold_edges=int(c.non_manifold_edges),
        inconsistent_edges=int(c.inconsistent_edges), degenerate_faces=int(c.degenerate_faces),
        connected_components=int(c.connected_components),
        units=units, units_reason=units_reason, up=up_axis, up_reason=up_reason,
        warnings=tuple(warnings))
    V.flags.writeable = False
    F.flags.writeable = False
    return Body(vertices=V, faces=F, report=report, name=name or Path(p).stem)


__all__ = ["load_body", "UNIT_SCALE_M", "HEIGHT_RANGES", "TINY_M", "HUGE_M"]
