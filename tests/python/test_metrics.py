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


def _projected_area_loop(V, F, resolution=600):
    """The rasteriser one triangle at a time (the vectorised one's oracle): the same cells
    and the same barycentric test."""
    P = np.asarray(V, float)[:, [0, 2]]
    lo, hi = P.min(axis=0), P.max(axis=0)
    h = float(np.max(hi - lo)) / resolution
    nx, nz = int(np.ceil((hi[0] - lo[0]) / h)) + 1, int(np.ceil((hi[1] - lo[1]) / h)) + 1
    covered = np.zeros((nx, nz), dtype=bool)
    for a, b, c in np.asarray(F):
        pa, pb, pc = P[a], P[b], P[c]
        tmin = np.floor((np.minimum(np.minimum(pa, pb), pc) - lo) / h).astype(int)
        tmax = np.ceil((np.maximum(np.maximum(pa, pb), pc) - lo) / h).astype(int)
        ix = np.arange(max(tmin[0], 0), min(tmax[0] + 1, nx))
        iz = np.arange(max(tmin[1], 0), min(tmax[1] + 1, nz))
        X, Z = np.meshgrid(lo[0] + (ix + 0.5) * h, lo[1] + (iz + 0.5) * h, indexing="ij")
        d = (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pc[0] - pa[0]) * (pb[1] - pa[1])
        if ix.size == 0 or iz.size == 0 or abs(d) < 1e-300:
            continue
        l1 = ((pb[0] - X) * (pc[1] - Z) - (pc[0] - X) * (pb[1] - Z)) / d
        l2 = ((pc[0] - X) * (pa[1] - Z) - (pa[0] - X) * (pc[1] - Z)) / d
        covered[np.ix_(ix, iz)] |= (l1 >= 0) & (l2 >= 0) & (1 - l1 - l2 >= 0)
    return float(covered.sum()) * h * h


@pytest.mark.parametrize("chunk_cells", [1, 997, 1 << 20])
def test_projected_area_matches_the_per_triangle_rasteriser(chunk_cells):
    # a crumpled sheet (overlaps, slivers, a triangle of zero projected area) at a coarse
    # resolution: every cell the same, whatever the chunking
    rng = np.random.default_rng(7)
    mesh = _core.make_rectangle(0.4, 0.3, 9, 7)
    V = _core.horizontal_sheet(mesh.pattern_uv_m, 0.0) + rng.normal(0, 0.03, (63, 3))
    F = np.asarray(mesh.triangles)
    V[F[5, 1]] = V[F[5, 0]]  # a degenerate triangle
    got = projected_area_m2(V, F, resolution=80, chunk_cells=chunk_cells)
    assert got == _projected_area_loop(V, F, resolution=80)
    assert got > 0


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
