"""Measures of a draped cloth, from its positions (numpy; no simulation).

- ``drape_area_ratio``: area of the cloth's projection on the horizontal (x, z) plane,
  counting overlapping layers once (union of the projected triangles, rasterised on a grid
  of ``resolution`` cells along the longer side), divided by the flat (rest) area. The
  classic drape coefficient of a Cusick test is 1 minus a variant of this.
- ``folds``: the number of lobes of the hanging cloth around a vertical axis. The outline
  radius r(phi) is the largest horizontal distance from the axis of any node in each 2-degree
  azimuth bin, smoothed by a circular moving average over 20 degrees; a lobe is a local
  maximum of r(phi) (from points sampled along every mesh edge) whose prominence (height above the higher of the two minima around it)
  is at least max(5 % of (r_max - r_min), 2 mm). A flat square gives 4 (its corners).
"""

from __future__ import annotations

import numpy as np


def projected_area_m2(V: np.ndarray, F: np.ndarray, resolution: int = 600,
                      chunk_cells: int = 1 << 20) -> float:
    """Union area of the triangles' projection on the (x, z) plane, m^2.

    V: #V x 3 positions, m; F: #F x 3 node indices. A grid cell (side = the longer extent /
    ``resolution``) counts when its centre is inside (edges included) some triangle's
    projection. Vectorised: each triangle's cells (those of its bounding box) are tested at
    once, ``chunk_cells`` (cell, triangle) tests at a time (memory bound); triangles of zero
    projected area are skipped."""
    P = np.asarray(V, float)[:, [0, 2]]
    F = np.asarray(F, dtype=np.int64).reshape(-1, 3)
    lo, hi = P.min(axis=0), P.max(axis=0)
    span = float(np.max(hi - lo))
    if span <= 0 or len(F) == 0:
        return 0.0
    h = span / resolution
    nx, nz = int(np.ceil((hi[0] - lo[0]) / h)) + 1, int(np.ceil((hi[1] - lo[1]) / h)) + 1
    covered = np.zeros(nx * nz, dtype=bool)
    pa, pb, pc = P[F[:, 0]], P[F[:, 1]], P[F[:, 2]]
    tmin = np.floor((np.minimum(np.minimum(pa, pb), pc) - lo) / h).astype(np.int64)
    tmax = np.ceil((np.maximum(np.maximum(pa, pb), pc) - lo) / h).astype(np.int64)
    x0, z0 = np.maximum(tmin[:, 0], 0), np.maximum(tmin[:, 1], 0)
    cx = np.maximum(np.minimum(tmax[:, 0] + 1, nx) - x0, 0)  # cells per triangle along x
    cz = np.maximum(np.minimum(tmax[:, 1] + 1, nz) - z0, 0)
    d = (pb[:, 0] - pa[:, 0]) * (pc[:, 1] - pa[:, 1]) - (pc[:, 0] - pa[:, 0]) * (pb[:, 1] - pa[:, 1])
    keep = np.flatnonzero((cx > 0) & (cz > 0) & ~(np.abs(d) < 1e-300))
    counts = cx[keep] * cz[keep]
    done = np.concatenate([[0], np.cumsum(counts)])  # tests before each triangle
    start = 0
    while start < len(keep):
        # a run of triangles with at most chunk_cells tests in all (at least one triangle)
        stop = max(start + 1, int(np.searchsorted(done, done[start] + chunk_cells, "right")) - 1)
        t, n = keep[start:stop], counts[start:stop]
        tri = np.repeat(t, n)  # triangle of each test
        k = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)  # cell within its box
        ix = x0[tri] + k // cz[tri]
        iz = z0[tri] + k % cz[tri]
        X, Z = lo[0] + (ix + 0.5) * h, lo[1] + (iz + 0.5) * h
        a, b, c, dd = pa[tri], pb[tri], pc[tri], d[tri]
        l1 = ((b[:, 0] - X) * (c[:, 1] - Z) - (c[:, 0] - X) * (b[:, 1] - Z)) / dd
        l2 = ((c[:, 0] - X) * (a[:, 1] - Z) - (a[:, 0] - X) * (c[:, 1] - Z)) / dd
        inside = (l1 >= 0) & (l2 >= 0) & (1 - l1 - l2 >= 0)
        covered[(ix * nz + iz)[inside]] = True
        start = stop
    return float(covered.sum()) * h * h


def drape_area_ratio(V: np.ndarray, F: np.ndarray, flat_area_m2: float) -> float:
    """Projected (union) area / flat area."""
    return projected_area_m2(V, F) / flat_area_m2


def _edge_samples(V: np.ndarray, F: np.ndarray, per_edge: int = 12) -> np.ndarray:
    """Points along every edge of the mesh (the outline is made of edges, not nodes)."""
    E = np.vstack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    E = np.unique(np.sort(E, axis=1), axis=0)
    t = np.linspace(0.0, 1.0, per_edge)[:, None, None]
    return ((1 - t) * V[E[:, 0]][None] + t * V[E[:, 1]][None]).reshape(-1, 3)


def outline_radius(V: np.ndarray, F: np.ndarray, axis_xz=(0.0, 0.0),
                   bins: int = 180) -> np.ndarray:
    """r(phi): the largest horizontal distance from the axis of the cloth (its edges sampled
    densely) per azimuth bin, m (#bins)."""
    d = _edge_samples(np.asarray(V, float), np.asarray(F))[:, [0, 2]] - np.asarray(axis_xz, float)
    phi = np.mod(np.arctan2(d[:, 1], d[:, 0]), 2 * np.pi)
    r = np.hypot(d[:, 0], d[:, 1])
    k = np.minimum((phi / (2 * np.pi) * bins).astype(int), bins - 1)
    out = np.zeros(bins)
    np.maximum.at(out, k, r)
    # empty bins take the neighbours' value (interpolate circularly)
    if np.any(out == 0) and np.any(out > 0):
        idx = np.nonzero(out > 0)[0]
        out = np.interp(np.arange(bins), idx, out[idx], period=bins)
    return out


def folds(V: np.ndarray, F: np.ndarray, axis_xz=(0.0, 0.0), bins: int = 180,
          smooth_deg: float = 20.0) -> int:
    """Number of lobes of the outline around the vertical axis through axis_xz."""
    r = outline_radius(V, F, axis_xz, bins)
    w = max(1, int(round(smooth_deg / 360 * bins)))
    kernel = np.ones(w) / w
    rs = np.convolve(np.concatenate([r[-w:], r, r[:w]]), kernel, mode="same")[w:-w]
    threshold = max(0.05 * (rs.max() - rs.min()), 2e-3)
    n = len(rs)
    count = 0
    for i in range(n):
        if rs[i] > rs[i - 1] and rs[i] >= rs[(i + 1) % n]:
            # prominence: walk both ways to the lowest point before a higher value
            left = right = rs[i]
            j = (i - 1) % n
            while rs[j] <= rs[i] and j != i:
                left = min(left, rs[j])
                j = (j - 1) % n
            j = (i + 1) % n
            while rs[j] <= rs[i] and j != i:
                right = min(right, rs[j])
                j = (j + 1) % n
            if rs[i] - max(left, right) >= threshold:
                count += 1
    return count
