"""Contact pressure of a cloth on a mesh body, per body vertex (a fit map), and its PLY file.

Definition (what ``contact_pressure`` computes, in this order):

1. Per cloth node i: the contact force ``f_i`` (N, 3-vector) the body exerts on the node,
   barrier + friction + contact damping (``ClothModel.contact_forces`` with the body alone),
   and the unit normal ``n_i`` from the node's closest body point to the node (the distance's
   gradient, the direction the barrier pushes; for a closed body the outward normal, and it
   also holds for an open scan used as a shell; the face normal if the node lies on the
   surface). The normal force is
   ``f_n,i = max(f_i . n_i, 0)`` (N): the friction is tangential and is left out, and a
   negative normal component (contact damping pulling on a node that moves away while the
   cloth lands or bounces; it vanishes at rest) is dropped, since a body cannot pull on the
   cloth; the dropped sum is reported (``dropped_tensile_force_N``).
2. ``f_n,i`` is shared among the three vertices of the closest body triangle by the
   barycentric weights of the closest point (``TriangleMeshTree.closest_points``), so the
   sum of the shares is ``f_n,i``.
3. With body-vertex contact (the default for mesh bodies, docs/engine.md), the body's
   vertices also press on the cloth's triangles, and its edges on the cloth's edges, directly:
   the cloth's force on vertex v through those pairs (an edge pair's force on the body
   edge's two end vertices), ``g_v`` (``ClothModel.body_vertex_reactions_N``), adds
   ``f_n,v = max(-g_v . n_v, 0)`` to the vertex's share, with ``n_v`` the area-weighted
   vertex normal (outward for a closed body); a negative part is dropped and reported as in
   step 1. The node forces of step 1 are then the node contacts' alone
   (``contact_forces(..., body_vertex_pairs=False)``), so nothing is counted twice.
4. Each vertex's share sum is divided by the vertex's area ``A_v`` = 1/3 of the areas of its
   adjacent triangles (the lumped, "barycentric cell" area), giving ``p_v`` in Pa.

So the integral of the pressure over the body, with the same lumped quadrature (equal to the
exact integral of the piecewise-linear interpolant of p_v, since a linear function's
integral over a triangle is its area times the mean of its corner values), is exactly the
total normal force: ``sum_v p_v A_v = sum_i f_n,i + sum_v f_n,v``. ``p_v >= 0``, and it is 0 on vertices
that no pressing node is closest to. The pressure is a nodal quantity: its resolution is the cloth's
node spacing, so a single vertex under a node carries that node's whole force over the
vertex's area (finer body than cloth -> spiky map; compare totals, not peaks).

The PLY file (``write_pressure_ply``) is ASCII: the body mesh (``x y z`` in m) with the
vertex properties ``pressure_Pa`` and ``area_m2``, readable by any PLY reader (VTK,
MeshLab, ParaView, Blender) for a fit map.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InvalidInputError


@dataclass(frozen=True)
class PressureMap:
    """Contact pressure of a cloth on a body mesh (module docstring for the definition)."""
    pressure_Pa: np.ndarray           #: (#Vb,) per body vertex, Pa
    vertex_area_m2: np.ndarray        #: (#Vb,) 1/3 of the adjacent triangle areas, m^2
    node_normal_force_N: np.ndarray   #: (#N,) max(f_i . n_i, 0) per cloth node, N
    node_normal_m: np.ndarray         #: (#N, 3) body outward normal at each node's closest point
    contact_force_N: np.ndarray       #: (3,) sum of the full contact forces f_i, N
    contact_force_abs_sum_N: float = 0.0  #: sum_i |f_i| + sum_v |g_v|, N (scale of the balance)
    dropped_tensile_force_N: float = 0.0  #: sum of the negative normal parts left out, N (<= 0)
    #: (#Vb,) f_n,v of the body-vertex pairs per body vertex, N (zeros without them)
    vertex_normal_force_N: np.ndarray | None = None
    #: (#Vb, 3) the area-weighted outward vertex normals n_v used for them
    vertex_normal_m: np.ndarray | None = None

    @property
    def total_normal_force_N(self) -> float:
        """sum_i f_n,i + sum_v f_n,v (N): equal to integral_pressure_N by construction."""
        extra = 0.0 if self.vertex_normal_force_N is None else float(self.vertex_normal_force_N.sum())
        return float(self.node_normal_force_N.sum()) + extra

    @property
    def integral_pressure_N(self) -> float:
        """sum_v p_v A_v (N): the pressure integrated over the body surface."""
        return float(np.dot(self.pressure_Pa, self.vertex_area_m2))

    @property
    def normal_force_vector_N(self) -> np.ndarray:
        """(3,) sum_i f_n,i n_i + sum_v f_n,v n_v (N): the resultant of the pressure alone (no
        friction), the body's push on the cloth."""
        out = (self.node_normal_force_N[:, None] * self.node_normal_m).sum(axis=0)
        if self.vertex_normal_force_N is not None:
            out = out + (self.vertex_normal_force_N[:, None] * self.vertex_normal_m).sum(axis=0)
        return out

    @property
    def contact_area_m2(self) -> float:
        """Body area (m^2) of the vertices with a positive pressure."""
        return float(self.vertex_area_m2[self.pressure_Pa > 0].sum())

    def summary(self) -> dict:
        """JSON-ready numbers for metrics.json."""
        p = self.pressure_Pa
        return {"total_normal_force_N": self.total_normal_force_N,
                "integral_pressure_N": self.integral_pressure_N,
                "normal_force_vector_N": self.normal_force_vector_N.tolist(),
                "contact_force_N": self.contact_force_N.tolist(),
                "contact_force_abs_sum_N": self.contact_force_abs_sum_N,
                "dropped_tensile_force_N": self.dropped_tensile_force_N,
                "max_pressure_Pa": float(p.max()) if len(p) else 0.0,
                "contact_area_m2": self.contact_area_m2,
                "loaded_vertices": int(np.count_nonzero(p > 0)),
                "loaded_nodes": int(np.count_nonzero(self.node_normal_force_N > 0))}


def vertex_areas_m2(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(#V,) 1/3 of the summed areas (m^2) of the triangles around each vertex of (V, F)."""
    V = np.asarray(V, float)
    F = np.asarray(F, np.int64)
    a = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
    out = np.zeros(len(V))
    for k in range(3):
        np.add.at(out, F[:, k], a / 3.0)
    return out


def vertex_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(#V, 3) unit area-weighted vertex normals of (V, F) (the sum of the adjacent face
    normals times their areas, normalised; outward for a consistently oriented closed
    mesh); zero for a vertex in no triangle."""
    V = np.asarray(V, float)
    F = np.asarray(F, np.int64)
    fa = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])  # 2 x area x face normal
    out = np.zeros_like(V)
    for k in range(3):
        np.add.at(out, F[:, k], fa)
    norm = np.linalg.norm(out, axis=1)
    return np.divide(out, norm[:, None], out=np.zeros_like(out), where=norm[:, None] > 0)


def contact_pressure(tree, x_m: np.ndarray, contact_force_N: np.ndarray,
                     vertex_force_N: np.ndarray | None = None) -> PressureMap:
    """Pressure per vertex of the body in ``tree`` (a ``_core.TriangleMeshTree`` in the world
    frame, e.g. ``obstacles.mesh_body(...).shape.tree`` for a body placed at the origin) from
    cloth node positions ``x_m`` (#N x 3, m) and their contact forces ``contact_force_N``
    (#N x 3, N, the body's force on the nodes; with body-vertex contact the node contacts'
    only), plus, if given, ``vertex_force_N`` (#Vb x 3, N): the cloth's force on each body
    vertex through the body-vertex pairs (module docstring, step 3). Nodes without force
    contribute nothing. ``pressure_from_run`` gathers both from a run."""
    x = np.asarray(x_m, float).reshape(-1, 3)
    f = np.asarray(contact_force_N, float).reshape(-1, 3)
    if x.shape != f.shape or not (np.all(np.isfinite(x)) and np.all(np.isfinite(f))):
        raise InvalidInputError(f"contact_pressure: x_m {x.shape} and contact_force_N {f.shape} "
                                "must be finite with the same shape (#N x 3)")
    V = np.asarray(tree.V, float)
    F = np.asarray(tree.F, np.int64)
    g = None
    if vertex_force_N is not None:
        g = np.asarray(vertex_force_N, float).reshape(-1, 3)
        if g.shape != V.shape or not np.all(np.isfinite(g)):
            raise InvalidInputError(f"contact_pressure: vertex_force_N {g.shape} must be finite "
                                    f"with one row per body vertex ({V.shape[0]} x 3)")
    area = vertex_areas_m2(V, F)
    fn = np.zeros(len(x))
    normals = np.zeros_like(x)
    pressure = np.zeros(len(V))
    dropped = 0.0
    loaded = np.flatnonzero(np.linalg.norm(f, axis=1) > 0)
    if len(loaded):
        P = np.ascontiguousarray(x[loaded])
        cp = tree.closest_points(P)
        tri = F[np.asarray(cp.triangle, np.int64)]
        d = P - np.asarray(cp.point, float)
        dist = np.linalg.norm(d, axis=1)
        face_n = np.cross(V[tri[:, 1]] - V[tri[:, 0]], V[tri[:, 2]] - V[tri[:, 0]])
        face_n /= np.maximum(np.linalg.norm(face_n, axis=1), 1e-300)[:, None]
        n = np.where(dist[:, None] > 0, d / np.maximum(dist, 1e-300)[:, None], face_n)
        normals[loaded] = n
        raw = np.einsum("ij,ij->i", f[loaded], n)
        dropped = float(raw[raw < 0].sum())
        fn[loaded] = np.maximum(raw, 0.0)
        w = np.asarray(cp.barycentric, float)
        share = np.zeros(len(V))
        for k in range(3):
            np.add.at(share, tri[:, k], w[:, k] * fn[loaded])
        # A vertex with no area belongs to no triangle and so receives no share.
        np.divide(share, area, out=pressure, where=area > 0)
    fv, nv, total, abs_sum = None, None, f.sum(axis=0), float(np.linalg.norm(f, axis=1).sum())
    if g is not None:
        nv = vertex_normals(V, F)
        raw_v = -np.einsum("ij,ij->i", g, nv)  # the body's push on the cloth along n_v
        dropped += float(raw_v[raw_v < 0].sum())
        fv = np.where(area > 0, np.maximum(raw_v, 0.0), 0.0)
        pressure += np.divide(fv, area, out=np.zeros(len(V)), where=area > 0)
        total = total - g.sum(axis=0)  # the pairs' force on the cloth is -g
        abs_sum += float(np.linalg.norm(g, axis=1).sum())
    return PressureMap(pressure, area, fn, normals, total, abs_sum, dropped, fv, nv)


def pressure_from_run(run, tree, obstacle_index: int = 0) -> PressureMap:
    """The pressure of a ``fabricdrape.drape.Run`` (its current state) on its mesh obstacle
    ``obstacle_index``, whose surface is ``tree`` (world frame): the node contacts' forces
    with that obstacle alone plus its body-vertex pairs' reactions (module docstring)."""
    x = np.asarray(run.drape.x)
    v = np.asarray(run.drape.v)
    posed = run.drape.obstacles()[obstacle_index:obstacle_index + 1]
    fc = np.asarray(run.model.contact_forces(x, v, posed, body_vertex_pairs=False))
    g = np.asarray(run.model.body_vertex_reactions_N(x, v, posed)[0])
    return contact_pressure(tree, x.reshape(-1, 3), fc.reshape(-1, 3),
                            g if g.shape[0] else None)


def write_pressure_ply(path: str | Path, V: np.ndarray, F: np.ndarray, pm: PressureMap) -> None:
    """Writes the body (V: #V x 3, m; F: #F x 3) with ``pressure_Pa`` and ``area_m2`` per
    vertex as an ASCII PLY file (module docstring). Values round-trip (17 digits)."""
    V = np.asarray(V, float)
    F = np.asarray(F, np.int64)
    if len(pm.pressure_Pa) != len(V):
        raise InvalidInputError(f"write_pressure_ply: {len(pm.pressure_Pa)} pressures for "
                                f"{len(V)} vertices (rule: one per body vertex)")
    head = ["ply", "format ascii 1.0",
            "comment fabricdrape contact pressure of the cloth on the body (fit map)",
            "comment pressure_Pa: normal contact force per vertex area share, Pa; area_m2: "
            "1/3 of the adjacent triangle areas",
            f"element vertex {len(V)}", "property double x", "property double y",
            "property double z", "property double pressure_Pa", "property double area_m2",
            f"element face {len(F)}", "property list uchar int vertex_indices", "end_header"]
    cols = np.column_stack([V, pm.pressure_Pa, pm.vertex_area_m2])
    with open(path, "w") as fh:
        fh.write("\n".join(head) + "\n")
        np.savetxt(fh, cols, fmt="%.17g")
        np.savetxt(fh, np.column_stack([np.full(len(F), 3), F]), fmt="%d")


def read_pressure_ply(path: str | Path) -> tuple[np.ndarray, np.ndarray, dict]:
    """Reads an ASCII PLY written by ``write_pressure_ply`` (or any ASCII PLY of triangles
    with scalar vertex properties): V (#V x 3), F (#F x 3) and {property: (#V,)}."""
    lines = Path(path).read_text().splitlines()
    if not lines or lines[0] != "ply" or not lines[1].startswith("format ascii"):
        raise InvalidInputError(f"read_pressure_ply('{path}'): not an ASCII PLY file")
    props, nv, nf, end = [], 0, 0, None
    element = None
    for k, line in enumerate(lines):
        w = line.split()
        if w[:2] == ["element", "vertex"]:
            element, nv = "vertex", int(w[2])
        elif w[:2] == ["element", "face"]:
            element, nf = "face", int(w[2])
        elif w and w[0] == "property" and element == "vertex":
            props.append(w[-1])
        elif line == "end_header":
            end = k + 1
            break
    if end is None:
        raise InvalidInputError(f"read_pressure_ply('{path}'): no end_header")
    data = np.loadtxt(lines[end:end + nv], ndmin=2) if nv else np.zeros((0, len(props)))
    faces = np.loadtxt(lines[end + nv:end + nv + nf], dtype=np.int64, ndmin=2) if nf else \
        np.zeros((0, 4), np.int64)
    cols = {p: data[:, i] for i, p in enumerate(props)}
    V = np.column_stack([cols.pop("x"), cols.pop("y"), cols.pop("z")])
    if len(faces) and np.any(faces[:, 0] != 3):
        raise InvalidInputError(f"read_pressure_ply('{path}'): only triangles are read")
    return V, faces[:, 1:4], cols
