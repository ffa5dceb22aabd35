"""The exact self-intersection count as bound in Python (fabricdrape._core), and its place in
metrics.json."""

import numpy as np

from fabricdrape import _core


def test_two_crossing_triangles_are_one_pair_and_separated_ones_none():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0],            # in the plane z = 0
                  [0.2, 0.2, -0.5], [0.3, 0.2, 0.5], [0.25, 0.9, 0.0]], float)
    F = np.array([[0, 1, 2], [3, 4, 5]], np.int32)
    assert _core.count_self_intersections(V, F) == 1
    assert _core.self_intersecting_triangle_pairs(V, F) == [(0, 1)]
    V2 = V.copy()
    V2[3:, 2] += 2.0  # lifted clear of the first
    assert _core.count_self_intersections(V2, F) == 0


def test_flat_sheet_has_none():
    mesh = _core.make_rectangle(0.5, 0.5, 9, 9)
    V = _core.horizontal_sheet(mesh.pattern_uv_m, 0.1)
    assert _core.count_self_intersections(V, np.asarray(mesh.triangles)) == 0
