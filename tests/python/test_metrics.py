"""Drape metrics against shapes whose answers are known exactly."""

import math

import numpy as np
import pytest

from fabricdrape import _core
from fabricdrape.metrics import drape_area_ratio, folds, projected_area_m2


def test_projected_area_of_flat_and_folded_sheets():
    mesh = _core.make_rectangle(1.0, 0.5, 11, 6)
    V = _core.horizontal_sheet(mesh.pattern_uv_m, 0.3)
    assert projected_area_m2(V, mesh.triangles) == pytest.approx(0.5, rel=0.01)
    # fold the sheet in half along x = 0: the two layers overlap and count once
    Vf = V.copy()
    right = Vf[:, 0] > 0
    Vf[right, 0] = -Vf[right, 0]
    Vf[right, 1] += 0.01
    assert drape_area_ratio(Vf, mesh.triangles, 0.5) == pytest.approx(0.5, rel=0.02)


@pytest.mark.parametrize("lobes", [4, 5, 8, 11])
def test_folds_counts_lobes_of_a_star(lobes):
    phi = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    r = 0.3 + 0.03 * np.cos(lobes * phi + 0.3)
    V = np.stack([r * np.cos(phi), -0.2 + 0 * phi, r * np.sin(phi)], axis=1)
    n = len(phi)
    F = np.array([(i, (i + 1) % n, (i + 2) % n) for i in range(n)])  # a ring of slivers
    assert folds(V, F) == lobes


def test_flat_square_has_four_lobes():
    mesh = _core.make_rectangle(1.0, 1.0, 21, 21)
    V = _core.horizontal_sheet(mesh.pattern_uv_m, 0.0)
    assert folds(V, mesh.triangles) == 4
