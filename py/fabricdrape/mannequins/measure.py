"""Tape-style girths of a body mesh: horizontal sections, convex hull perimeters.

A tape measure held horizontally around the body bridges concavities, so the girth at a
landmark height is the perimeter of the convex hull of the body's horizontal section there
(ISO 8559-1 girths are taken this way). Arms are not inside the tape: sections of the arms
(parts ``upper_arm_*`` / ``forearm_*``) are left out; at hip level the section is the
pelvis (or the pelvis and both thighs), as a tape around the hips would be.
"""

from __future__ import annotations

from typing import Dict, List

import numpy as np

from ..body import Body
from ..errors import InvalidInputError
from .measurements import GIRTH_LANDMARKS

_ARM_PREFIXES = ("upper_arm", "forearm")


def hull_perimeter(points_xz: np.ndarray) -> float:
    """Perimeter of the 2-D convex hull of (N, 2) points (Andrew's monotone chain)."""
    P = np.unique(np.asarray(points_xz, float), axis=0)
    if len(P) < 3:
        return 0.0 if len(P) < 2 else 2.0 * float(np.linalg.norm(P[1] - P[0]))

    def chain(points):
        out: List[tuple] = []
        for px, pz in points:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (pz - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (px - out[-2][0])) <= 0.0:
                out.pop()
            out.append((px, pz))
        return out

    pts = P.tolist()
    lower = chain(pts)
    upper = chain(pts[::-1])
    hull = np.array(lower[:-1] + upper[:-1])
    return float(np.linalg.norm(np.roll(hull, -1, axis=0) - hull, axis=1).sum())


def section_loops(V: np.ndarray, F: np.ndarray, y_m: float):
    """Closed polylines of the section of a closed mesh by the plane y = y_m.

    Returns a list of (points (K, 3), vertex_ids (K, 2)) with, for every section point, the
    mesh edge it lies on. Vertices exactly on the plane are treated as above it."""
    above = V[:, 1] >= y_m
    fa = above[F]
    n_above = fa.sum(axis=1)
    cut = F[(n_above == 1) | (n_above == 2)]
    if len(cut) == 0:
        return []
    # Each cut face has two crossing edges; key them by their (lo, hi) vertex pair.
    edges = np.stack([cut[:, [0, 1]], cut[:, [1, 2]], cut[:, [2, 0]]], axis=1)  # (C, 3, 2)
    crosses = above[edges[..., 0]] != above[edges[..., 1]]
    pairs = np.sort(edges[crosses].reshape(-1, 2, 2), axis=2)  # (C, 2, 2): two edges per face
    key = pairs[..., 0].astype(np.int64) * len(V) + pairs[..., 1]
    ukey, inv = np.unique(key.ravel(), return_inverse=True)
    seg = inv.reshape(-1, 2)
    lo, hi = ukey // len(V), ukey % len(V)
    t = (y_m - V[lo, 1]) / (V[hi, 1] - V[lo, 1])
    pts = V[lo] + t[:, None] * (V[hi] - V[lo])
    # Every section point is on exactly two segments (closed manifold): walk the loops.
    nbr = [[] for _ in range(len(ukey))]
    for a, b in seg:
        nbr[a].append(b)
        nbr[b].append(a)
    seen = np.zeros(len(ukey), bool)
    loops = []
    for start in range(len(ukey)):
        if seen[start]:
            continue
        loop = [start]
        seen[start] = True
        prev, cur = -1, start
        while True:
            nxt = [q for q in nbr[cur] if q != prev]
            if not nxt or seen[nxt[0]]:
                break
            prev, cur = cur, nxt[0]
            seen[cur] = True
            loop.append(cur)
        idx = np.array(loop)
        loops.append((pts[idx], np.stack([lo[idx], hi[idx]], axis=1)))
    return loops


def girth_at(body: Body, y_m: float, exclude_arms: bool = True) -> float:
    """Tape girth (m) of ``body`` at height y_m: hull perimeter of the section's loops,
    arm loops excluded (by part labels; without labels, loops whose centre is farther than
    0.25 m from the vertical axis through the body's bounding-box centre are left out)."""
    loops = section_loops(body.vertices, body.faces, y_m)
    keep = []
    arm_ids = [i for i, n in enumerate(body.part_names) if n.startswith(_ARM_PREFIXES)]
    centre = 0.5 * (body.bounds_m[0] + body.bounds_m[1])
    for pts, ev in loops:
        if exclude_arms and body.parts is not None:
            if np.isin(body.parts[ev[:, 0]], arm_ids).mean() > 0.5:
                continue
        elif exclude_arms and np.hypot(*(pts[:, [0, 2]].mean(axis=0) - centre[[0, 2]])) > 0.25:
            continue
        keep.append(pts[:, [0, 2]])
    if not keep:
        return 0.0
    return hull_perimeter(np.concatenate(keep))


def measure_girths(body: Body) -> Dict[str, float]:
    """Measured tape girths (cm) of a body at its landmark heights.

    The heights are those of ``body.measurements_cm`` (``bust_height``, ``waist_height``, ...
    see measurements.GIRTH_LANDMARKS), in the body frame (floor at y = 0). Returns
    girth name -> cm for each girth whose landmark height is known, plus ``height`` (cm, the
    body's vertical extent)."""
    m = body.measurements_cm
    missing = [h for h in GIRTH_LANDMARKS.values() if h not in m]
    if len(missing) == len(GIRTH_LANDMARKS):
        raise InvalidInputError(f"measure_girths: body {body.name!r} has no landmark heights "
                                f"(rule: measurements_cm must hold {', '.join(GIRTH_LANDMARKS.values())})")
    out = {}
    for girth, height in GIRTH_LANDMARKS.items():
        if height in m:
            out[girth] = 100.0 * girth_at(body, m[height] / 100.0)
    out["height"] = 100.0 * body.height_m
    return out
