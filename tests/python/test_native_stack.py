"""The five native dependencies, each exercised for real, in one Python process.

Simbody (a pendulum realized to Acceleration), SUNDIALS CVODE (an oscillator against its
closed form), CGAL (AABB closest points against a brute-force oracle) and assimp (a write /
read round trip), all through fabricdrape._core, in this same interpreter: it also proves
that Simbody's bundled CPodes and SUNDIALS 6.4 coexist (docs/stack.md, trap 2)."""

import math

import numpy as np
import pytest

from fabricdrape import _core
from fabricdrape.geometry import icosphere, point_triangle_distance


def test_simbody_realizes_to_acceleration():
    r = _core.check_simbody_pendulum(0.8, 1.1, 2.0)
    assert r.angular_acceleration_rad_s2 == pytest.approx(-9.80665 / 0.8 * math.sin(1.1),
                                                          rel=1e-12)


def test_cvode_integrates_oscillator():
    r = _core.check_cvode_oscillator(2.0 * math.pi, 3.0, 1e-9)  # 3 periods of 1 s
    assert r.sundials_version.startswith("6.4")
    assert r.max_abs_error_m < 1e-6
    assert r.x_m == pytest.approx(1.0, abs=1e-6)
    assert r.stats.steps > 50 and r.stats.factorizations > 0


def test_cgal_closest_points_match_brute_force():
    V, F = icosphere(0.3, 2, (0.1, -0.2, 0.05))
    tree = _core.TriangleMeshTree(V, F)
    rng = np.random.default_rng(1)
    P = rng.uniform(-0.6, 0.6, size=(200, 3))
    got = tree.closest_points(P)
    for p, d in zip(P, got.distance):
        brute = min(point_triangle_distance(p, *V[f]) for f in F)
        assert d == pytest.approx(brute, abs=1e-12)
    inside = np.linalg.norm(P - (0.1, -0.2, 0.05), axis=1) < 0.29  # well inside the polyhedron
    sd = tree.signed_distances(P).distance
    assert np.all(sd[inside] < 0) and np.all(sd[np.linalg.norm(P - (0.1, -0.2, 0.05), axis=1) > 0.31] > 0)


@pytest.mark.parametrize("suffix", [".obj", ".ply", ".stl"])
def test_assimp_round_trip(tmp_path, suffix):
    V, F = icosphere(0.2, 1)
    path = tmp_path / f"sphere{suffix}"
    _core.write_mesh(str(path), V, F)
    m = _core.read_mesh(str(path))
    assert m.F.shape == F.shape
    assert m.V.shape == V.shape
    # same triangles up to vertex order: compare sorted corner coordinates (float precision)
    def corners(Vx, Fx):
        return np.sort(np.round(Vx[Fx].reshape(-1, 9), 6), axis=0)
    np.testing.assert_allclose(corners(m.V, m.F), corners(V, F), atol=1e-6)


def test_bad_mesh_file_is_a_python_error(tmp_path):
    p = tmp_path / "garbage.obj"
    p.write_text("this is not a mesh\n")
    with pytest.raises(ValueError, match="garbage.obj"):
        _core.read_mesh(str(p))
    with pytest.raises(ValueError, match="nope.ply"):
        _core.read_mesh(str(tmp_path / "nope.ply"))
