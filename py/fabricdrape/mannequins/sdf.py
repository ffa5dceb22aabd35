"""Implicit-surface building blocks for the mannequin generator (numpy, vectorised).

Every function takes points ``P`` as an (N, 3) float64 array in metres and returns an (N,)
float64 field that is negative inside, positive outside and close to the Euclidean signed
distance near the surface (|grad| ~ 1), so smooth unions of them blend over a predictable
width. Formulas for the round cone, ellipsoid and smooth minimum are Inigo Quilez's
("Distance functions", iquilezles.org/articles/distfunctions; "Smooth minimum",
iquilezles.org/articles/smin, polynomial quadratic version).
"""

from __future__ import annotations

import numpy as np


def smooth_min(a: np.ndarray, b: np.ndarray, k_m: float) -> np.ndarray:
    """Polynomial smooth minimum (smooth union) of two fields, blend width ``k_m`` (m).

    smin = min(a, b) - h^2 k / 4 with h = max(k - |a - b|, 0) / k (Quilez, "Smooth minimum",
    quadratic polynomial). Equal to min(a, b) where |a - b| >= k, so surfaces farther apart
    than k are untouched; C1 everywhere.
    """
    if k_m <= 0.0:
        return np.minimum(a, b)
    h = np.maximum(k_m - np.abs(a - b), 0.0) / k_m
    return np.minimum(a, b) - h * h * k_m * 0.25


def smooth_max(a: np.ndarray, b: np.ndarray, k_m: float) -> np.ndarray:
    """Smooth maximum (smooth intersection), -smooth_min(-a, -b, k_m)."""
    return -smooth_min(-a, -b, k_m)


def round_cone(P: np.ndarray, a: np.ndarray, b: np.ndarray, r1_m: float, r2_m: float) -> np.ndarray:
    """Exact signed distance to the convex hull of the balls (a, r1_m) and (b, r2_m).

    a, b: (3,) m. Requires |r1 - r2| < |b - a|. Quilez, "Distance functions", sdRoundCone
    (the single-square-root form).
    """
    a = np.asarray(a, float)
    ba = np.asarray(b, float) - a
    l2 = float(ba @ ba)
    rr = r1_m - r2_m
    a2 = l2 - rr * rr
    il2 = 1.0 / l2
    pa = P - a
    y = pa @ ba
    z = y - l2
    q = pa * l2 - y[:, None] * ba
    x2 = np.einsum("ij,ij->i", q, q)
    y2 = y * y * l2
    z2 = z * z * l2
    k = np.sign(rr) * rr * rr * x2
    d_end2 = np.sqrt(x2 + z2) * il2 - r2_m
    d_end1 = np.sqrt(x2 + y2) * il2 - r1_m
    d_side = (np.sqrt(np.maximum(x2 * a2 * il2, 0.0)) + y * rr) * il2 - r1_m
    return np.where(np.sign(z) * a2 * z2 > k, d_end2, np.where(np.sign(y) * a2 * y2 < k, d_end1, d_side))


def ellipsoid(P: np.ndarray, center: np.ndarray, radii_m: np.ndarray) -> np.ndarray:
    """Approximate signed distance to an axis-aligned ellipsoid (exact on the axes).

    d = k0 (k0 - 1) / k1 with k0 = |p / r|, k1 = |p / r^2| (Quilez, "Distance functions",
    sdEllipsoid, the bound that stays close to the distance near the surface).
    """
    r = np.asarray(radii_m, float)
    p = P - np.asarray(center, float)
    k0 = np.linalg.norm(p / r, axis=1)
    k1 = np.maximum(np.linalg.norm(p / (r * r), axis=1), 1e-12)
    return k0 * (k0 - 1.0) / k1


def vertical_cylinder(P: np.ndarray, center: np.ndarray, radius_m: float, half_height_m: float,
                      rounding_m: float = 0.0) -> np.ndarray:
    """Exact signed distance to a capped cylinder with axis along +Y, edges rounded by
    ``rounding_m`` (Quilez, sdCappedCylinder / sdRoundedCylinder)."""
    p = P - np.asarray(center, float)
    dx = np.hypot(p[:, 0], p[:, 2]) - (radius_m - rounding_m)
    dy = np.abs(p[:, 1]) - (half_height_m - rounding_m)
    outside = np.hypot(np.maximum(dx, 0.0), np.maximum(dy, 0.0))
    return np.minimum(np.maximum(dx, dy), 0.0) + outside - rounding_m


def pchip_slopes(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Monotone cubic (Fritsch-Carlson, SIAM J. Numer. Anal. 17, 1980) node slopes.

    x: (m,) increasing; y: (m, p). Returns (m, p). End slopes are zero so that end caps that
    freeze the end values join with a continuous tangent.
    """
    h = np.diff(x)[:, None]
    delta = np.diff(y, axis=0) / h
    d = np.zeros_like(y)
    w1 = 2.0 * h[1:] + h[:-1]
    w2 = h[1:] + 2.0 * h[:-1]
    same = delta[:-1] * delta[1:] > 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        hm = (w1 + w2) / (w1 / delta[:-1] + w2 / delta[1:])
    d[1:-1] = np.where(same, hm, 0.0)
    return d


def pchip_eval(x: np.ndarray, y: np.ndarray, d: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Evaluate the cubic Hermite interpolant of nodes (x, y) with slopes d at t (clipped to
    [x0, x_end]). Returns (len(t), p)."""
    t = np.clip(t, x[0], x[-1])
    i = np.clip(np.searchsorted(x, t, side="right") - 1, 0, len(x) - 2)
    h = (x[i + 1] - x[i])[:, None]
    s = ((t - x[i]) / h[:, 0])[:, None]
    h00 = (1 + 2 * s) * (1 - s) ** 2
    h10 = s * (1 - s) ** 2
    h01 = s * s * (3 - 2 * s)
    h11 = s * s * (s - 1)
    return h00 * y[i] + h10 * h * d[i] + h01 * y[i + 1] + h11 * h * d[i + 1]


class LoftedTorso:
    """A generalised cylinder along +Y with superelliptic sections and superellipsoidal caps.

    Stations (rows): y_m, a_m (half width, x), bf_m (front half depth, +z), bb_m (back half
    depth, -z), n (superellipse exponent, 2 = ellipse), zc_m (section centre z). Between
    stations the parameters follow a monotone cubic in y. The section at height y is
    |x/a|^n + |(z - zc)/b|^n <= 1 with b = bf in front of zc and bb behind. Above the top
    station (below the bottom one) the top (bottom) section is closed by a superellipsoidal
    cap of height ``cap_top_m`` (``cap_bottom_m``), exponent ``cap_exponent``.
    Immutable after construction.
    """

    def __init__(self, stations: np.ndarray, cap_top_m: float, cap_bottom_m: float,
                 cap_exponent: float = 2.5):
        self.stations = np.array(stations, float)
        self.stations.setflags(write=False)
        self.cap_top_m = float(cap_top_m)
        self.cap_bottom_m = float(cap_bottom_m)
        self.cap_exponent = float(cap_exponent)
        self._slopes = pchip_slopes(self.stations[:, 0], self.stations[:, 1:])

    def params(self, y: np.ndarray) -> np.ndarray:
        """(N, 5) interpolated a, bf, bb, n, zc at heights y (m)."""
        return pchip_eval(self.stations[:, 0], self.stations[:, 1:], self._slopes, np.asarray(y, float))

    def __call__(self, P: np.ndarray) -> np.ndarray:
        y = P[:, 1]
        a, bf, bb, n, zc = self.params(y).T
        dz = P[:, 2] - zc
        b = np.where(dz > 0.0, bf, bb)
        rho = (np.abs(P[:, 0] / a) ** n + np.abs(dz / b) ** n) ** (1.0 / n)
        y0, y1 = self.stations[0, 0], self.stations[-1, 0]
        m = self.cap_exponent
        over = np.maximum(y - y1, 0.0) / self.cap_top_m + np.maximum(y0 - y, 0.0) / self.cap_bottom_m
        rho = (rho ** m + over ** m) ** (1.0 / m)
        # Scaled so |grad| ~ 1 across the sections; continuous in y (the caps reuse the end
        # values), so finite-difference gradients stay meaningful everywhere.
        return (rho - 1.0) * np.minimum(a, 0.5 * (bf + bb))
