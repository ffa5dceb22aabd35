"""Watertight triangle meshes of implicit surfaces: marching cubes + relaxation.

The zero level set of a field sampled on a regular grid is extracted by scikit-image's
marching cubes (Lewiner et al., J. Graphics Tools 8(2), 2003: the topologically consistent
case table, so the surface of a field that is positive on the grid boundary is a closed,
consistently oriented 2-manifold; vertices on shared grid edges are shared). Marching cubes
gives about two triangles per grid cell crossed (marching tetrahedra gives about eight, too
many for a 1 cm mesh of a whole body). The mesh is then relaxed tangentially and projected
back onto the exact implicit surface (Newton steps along the field gradient), which removes
the grid's slivers and staircase while keeping every vertex on the smooth surface.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

Field = Callable[[np.ndarray], np.ndarray]

def _marching_cubes(values: np.ndarray, origin: np.ndarray, h_m: float):
    """Zero level set of ``values`` (nx, ny, nz) sampled at origin + h (i, j, k), inside
    values < 0; V (#V, 3) m, F (#F, 3) int64 oriented outward."""
    from skimage.measure import marching_cubes

    # Samples exactly on the level would give zero-length edges; nudge them outside.
    values = np.where(np.abs(values) < 1e-9, 1e-9, values)
    V, F, _, _ = marching_cubes(values, level=0.0, spacing=(h_m, h_m, h_m), method="lewiner",
                                allow_degenerate=False)
    V = V + origin
    F = F.astype(np.int64)
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    if np.einsum("ij,ij->i", a, np.cross(b, c)).sum() < 0.0:  # 6 x signed volume
        F = F[:, ::-1].copy()
    return V, F


def largest_component(V: np.ndarray, F: np.ndarray):
    """Keep the connected component (through shared vertices) with the most faces; drop
    unreferenced vertices. Returns V, F re-indexed."""
    label = np.arange(len(V))
    while True:
        m = label[F].min(axis=1)
        new = label.copy()
        np.minimum.at(new, F.ravel(), np.repeat(m, 3))
        new = new[new]  # pointer jumping
        if np.array_equal(new, label):
            break
        label = new
    face_label = label[F[:, 0]]
    ids, counts = np.unique(face_label, return_counts=True)
    F = F[face_label == ids[np.argmax(counts)]]
    used = np.unique(F)
    remap = np.full(len(V), -1, np.int64)
    remap[used] = np.arange(len(used))
    return V[used], remap[F]


def gradient(field: Field, P: np.ndarray, eps_m: float = 1e-4) -> np.ndarray:
    """Central-difference gradient of ``field`` at P (N, 3) -> (N, 3), one batched call."""
    E = np.kron(np.eye(3), [[1.0], [-1.0]]) * eps_m  # (6, 3): +x, -x, +y, -y, +z, -z
    f = field((P[None, :, :] + E[:, None, :]).reshape(-1, 3)).reshape(6, -1)
    return np.stack([f[0] - f[1], f[2] - f[3], f[4] - f[5]], axis=1) / (2 * eps_m)


def project(field: Field, V: np.ndarray, steps: int = 2, g: np.ndarray | None = None) -> np.ndarray:
    """Newton steps V <- V - f grad f / |grad f|^2 onto the zero level set; with ``g`` given,
    that gradient is reused (points that moved little)."""
    for _ in range(steps):
        gg = gradient(field, V) if g is None else g
        f = field(V)
        V = V - (f / np.maximum(np.einsum("ij,ij->i", gg, gg), 1e-12))[:, None] * gg
    return V


def relax_on_surface(field: Field, V: np.ndarray, F: np.ndarray, iterations: int = 8,
                     step: float = 0.5) -> np.ndarray:
    """Tangential uniform-Laplacian smoothing, each step followed by projection onto the
    surface. Evens out the triangle sizes and shapes of the marching-cubes mesh without
    moving the surface; ends with two exact Newton projections."""
    E = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    deg = np.bincount(E[:, 0], minlength=len(V)).astype(float)
    for _ in range(iterations):
        acc = np.zeros_like(V)
        np.add.at(acc, E[:, 0], V[E[:, 1]])
        L = acc / deg[:, None] - V
        g = gradient(field, V)
        n = g / np.maximum(np.linalg.norm(g, axis=1, keepdims=True), 1e-12)
        L -= np.einsum("ij,ij->i", L, n)[:, None] * n
        V = project(field, V + step * L, steps=2, g=g)
    return project(field, V, steps=2)


def mesh_field(field: Field, lo_m: np.ndarray, hi_m: np.ndarray, h_m: float,
               relax_iterations: int = 8):
    """Triangulate the zero set of ``field`` inside the box [lo_m, hi_m] (m) at grid step
    h_m: marching tetrahedra, largest component, relaxation onto the surface.
    Returns V (#V, 3) float64, F (#F, 3) int32."""
    lo = np.asarray(lo_m, float) - 2 * h_m
    hi = np.asarray(hi_m, float) + 2 * h_m
    n = np.ceil((hi - lo) / h_m).astype(int) + 1
    axes = [lo[d] + h_m * np.arange(n[d]) for d in range(3)]
    G = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    values = field(G).reshape(n)
    V, F = _marching_cubes(values, lo, h_m)
    V, F = largest_component(V, F)
    V = relax_on_surface(field, V, F, iterations=relax_iterations)
    return V, F.astype(np.int32)
