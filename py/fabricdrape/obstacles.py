"""Rigid obstacles for drape scenes: shape + placement + a mesh to draw it.

World frame: metres, +Y up. Each function returns an ``Obstacle`` holding the C++ shape, its
pose (``_core.Pose``), an optional constant velocity (m/s) and a triangle mesh (V, F) of
the surface for rendering and output. For the analytic shapes (sphere, floor, box,
cylinder) the contact uses the analytic signed distance, never the drawn mesh; for a body
(``mesh_body``) the contact uses the body's own triangles (``_core.MeshShape``), which are
also what is drawn.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _core
from .body import Body
from .errors import InvalidInputError
from .geometry import icosphere


@dataclass(frozen=True)
class Obstacle:
    kind: str
    shape: object                   #: _core.Sphere, Plane, Box, Cylinder, Capsule or MeshShape
    center_m: tuple[float, float, float]
    mesh: tuple[np.ndarray, np.ndarray] | None  #: V (#V x 3, m), F (#F x 3) or None (floor)
    velocity_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    params: dict = field(default_factory=dict)

    @property
    def pose(self) -> "_core.Pose":
        return _core.Pose(np.eye(3), np.asarray(self.center_m, float))

    def config(self) -> dict:
        """JSON-ready description (for config.json)."""
        return {"kind": self.kind, "center_m": list(self.center_m),
                "velocity_m_s": list(self.velocity_m_s)} | self.params


def _positive(name: str, value: float) -> float:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise InvalidInputError(f"obstacle: {name} = {value!r}: must be a finite number > 0 (m)")
    return float(value)


def _center(center_m) -> tuple[float, float, float]:
    c = np.asarray(center_m, float).reshape(-1)
    if c.shape != (3,) or not np.all(np.isfinite(c)):
        raise InvalidInputError(f"obstacle: center_m = {center_m!r}: must be 3 finite numbers (m)")
    return (float(c[0]), float(c[1]), float(c[2]))


def sphere(radius_m: float, center_m=(0.0, 0.0, 0.0)) -> Obstacle:
    r = _positive("radius_m", radius_m)
    c = _center(center_m)
    return Obstacle("sphere", _core.Sphere(r), c, icosphere(r, 4, c), params={"radius_m": r})


def floor(height_m: float = 0.0) -> Obstacle:
    """The half-space below y = height_m."""
    if not (isinstance(height_m, (int, float)) and math.isfinite(height_m)):
        raise InvalidInputError(f"obstacle: height_m = {height_m!r}: must be a finite number (m)")
    return Obstacle("floor", _core.Plane(), (0.0, float(height_m), 0.0), None)


def _cylinder_mesh(r: float, hh: float, c, segments: int = 96):
    ang = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    ring = np.stack([r * np.cos(ang), np.zeros_like(ang), r * np.sin(ang)], axis=1)
    top, bot = ring + (0, hh, 0), ring - (0, hh, 0)
    V = np.vstack([top, bot, [(0, hh, 0)], [(0, -hh, 0)]]) + np.asarray(c)
    n = segments
    F = []
    for i in range(n):
        j = (i + 1) % n
        F += [(i, j, n + i), (j, n + j, n + i)]   # side, outward
        F += [(2 * n, j, i)]                      # top, +Y
        F += [(2 * n + 1, n + i, n + j)]          # bottom, -Y
    V = V.astype(float)
    F = np.array(F, dtype=np.int32)
    # orient each face outward from the centre (robust to the ring's handedness)
    cen = V[F].mean(axis=1) - np.asarray(c)
    nrm = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    flip = np.einsum("ij,ij->i", nrm, cen) < 0
    F[flip] = F[flip][:, ::-1]
    return V, F


def cylinder(radius_m: float, half_height_m: float, center_m=(0.0, 0.0, 0.0)) -> Obstacle:
    """A vertical cylinder with a sharp rim (a round table top)."""
    r, hh, c = _positive("radius_m", radius_m), _positive("half_height_m", half_height_m), _center(center_m)
    return Obstacle("cylinder", _core.Cylinder(r, hh), c, _cylinder_mesh(r, hh, c),
                    params={"radius_m": r, "half_height_m": hh})


def box(half_extents_m, center_m=(0.0, 0.0, 0.0)) -> Obstacle:
    """An axis-aligned box (a rectangular table top)."""
    e = np.asarray(half_extents_m, float).reshape(-1)
    if e.shape != (3,) or not np.all(np.isfinite(e)) or np.any(e <= 0):
        raise InvalidInputError(
            f"obstacle: half_extents_m = {half_extents_m!r}: must be 3 finite numbers > 0 (m)")
    c = _center(center_m)
    s = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    V = s * e + np.asarray(c)
    F = np.array([(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
                  (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)], np.int32)
    cen = V[F].mean(axis=1) - np.asarray(c)
    nrm = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    flip = np.einsum("ij,ij->i", nrm, cen) < 0
    F[flip] = F[flip][:, ::-1]
    return Obstacle("box", _core.Box(e), c, (V, F), params={"half_extents_m": e.tolist()})


def mesh_body(body: Body, band_m: float | None = None, center_m=(0.0, 0.0, 0.0)) -> Obstacle:
    """A rigid body surface (``fabricdrape.load_body`` or a generated mannequin) as an obstacle.

    The contact uses the body's triangles (``_core.MeshShape``, built once): for a closed,
    consistently oriented body the signed distance; for any other (a scan with holes) a thin
    shell, unsigned distance - ``band_m`` (default 2 mm, cpp/fabricdrape/contact/
    mesh_shape.hpp), keeping the cloth off both sides. The body's own vertices are in its
    frame (m, +Y up, feet at y = 0); ``center_m`` places that frame's origin in the world.
    The drawn mesh is the body's mesh, placed there.
    """
    if not isinstance(body, Body):
        raise InvalidInputError(f"mesh_body: body = {type(body).__name__}: must be a "
                                f"fabricdrape.body.Body (see fabricdrape.load_body)")
    c = _center(center_m)
    V = np.asarray(body.vertices, float)
    F = np.asarray(body.faces, np.int32)
    if band_m is None:
        shape = _core.MeshShape(V, F)
    else:
        shape = _core.MeshShape(V, F, _positive("band_m", band_m))
    params = {"body": body.name, "vertices": int(len(V)), "faces": int(len(F)),
              "contact": "signed distance" if shape.solid else "shell",
              "band_m": float(shape.band_m), "warnings": list(shape.warnings)}
    return Obstacle("mesh", shape, c, (V + np.asarray(c), F.copy()), params=params)
