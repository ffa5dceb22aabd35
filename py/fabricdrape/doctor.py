"""Self-checks of the native dependencies, each against an independent answer.

``run_all()`` exercises, in this process: Simbody (a pendulum realized to Acceleration
against -g/L sin theta), SUNDIALS CVODE (an oscillator against cos omega t), CGAL (AABB
closest points against a brute-force search) and assimp (a PLY write/read round trip).
Used by ``python -m fabricdrape doctor``.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core
from .geometry import icosphere, point_triangle_distance


@dataclass(frozen=True)
class Check:
    name: str
    ok: bool
    detail: str


def check_simbody() -> Check:
    r = _core.check_simbody_pendulum(0.5, 0.4)
    err = abs(r.angular_acceleration_rad_s2 - r.expected_rad_s2)
    return Check("simbody", err <= 1e-12 * abs(r.expected_rad_s2),
                 f"Simbody {r.simbody_version}: pendulum alpha = "
                 f"{r.angular_acceleration_rad_s2:.12g} rad/s^2, -g/L sin(theta) = "
                 f"{r.expected_rad_s2:.12g}")


def check_cvode() -> Check:
    r = _core.check_cvode_oscillator(2 * math.pi, 2.0, 1e-9)
    return Check("cvode", r.max_abs_error_m < 1e-6,
                 f"SUNDIALS {r.sundials_version}: oscillator max error {r.max_abs_error_m:.2e} m "
                 f"over 2 periods, {r.stats.steps} steps, {r.stats.factorizations} factorisations")


def check_cgal() -> Check:
    V, F = icosphere(0.3, 1)
    tree = _core.TriangleMeshTree(V, F)
    P = np.random.default_rng(0).uniform(-0.5, 0.5, size=(30, 3))
    got = tree.closest_points(P).distance
    brute = [min(point_triangle_distance(p, *V[f]) for f in F) for p in P]
    err = float(np.max(np.abs(got - brute)))
    return Check("cgal", err < 1e-12, f"AABB closest points vs brute force: max diff {err:.1e} m")


def check_assimp() -> Check:
    V, F = icosphere(0.2, 1)
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "sphere.ply"
        _core.write_mesh(str(p), V, F)
        m = _core.read_mesh(str(p), keep_order=True)
    ok = m.F.shape == F.shape and np.array_equal(m.F, F) and np.allclose(m.V, V, atol=1e-6)
    return Check("assimp", bool(ok), f"PLY round trip of {len(F)} triangles: "
                 f"{'identical' if ok else 'DIFFERENT'}")


def run_all() -> list[Check]:
    return [check_simbody(), check_cvode(), check_cgal(), check_assimp()]


__all__ = ["Check", "run_all", "check_simbody", "check_cvode", "check_cgal", "check_assimp"]
