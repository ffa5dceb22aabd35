#!/usr/bin/env python3
"""A 1.2 x 1.2 m square shawl falls over the shoulders of a mannequin and drapes to rest.

    python py/shawl.py --fabric silk                          # generated body, size 38
    python py/shawl.py --fabric silk --mannequin dress-form-40
    python py/shawl.py --fabric silk --mannequin scan.obj     # any mesh fabricdrape.load_body reads

The start: the square is flat and horizontal, --drop above the shoulders, centred on the
neck axis, with a round neck hole cut out of its centre (a poncho-style opening) so that it
starts around the neck, below the head, and touches nothing. A sheet starting above the head
cannot fall over both shoulders without the head poking through it, and one placed behind
the head (its front edge just behind the skull) misses the shoulder tops, which lie in front
of the back of the head: only a hole gets the cloth onto the front and the back of both
shoulders without an intersecting start. The hole removes the triangles with a node closer
to the neck axis than --hole-radius (default: the widest point of the neck's cross-section
at the sheet height plus --clearance); the rest of the square is kept as is.

How the start is found on any body (placed by fabricdrape.load_body or the library: metres,
+Y up, feet at y = 0, facing +Z): the shoulder top is the highest body point farther than
--neck-half-width from the body's vertical axis sideways (so the arms must hang below the
shoulders: an A or I pose, not a raised T pose); the sheet lies --drop above it; the neck is
the body's cross-section within --clearance of the sheet's plane, its bounding-box centre
the neck axis.

Drapes to rest by default (--no-rest for a fixed --time). Outputs go to --out as for the
other scenes (final.obj/ply/png, config.json, metrics.json with max_penetration_m against
the body and self_intersections of the cloth) and pressure.ply: the body mesh with the
contact pressure per vertex in Pa (fabricdrape/pressure.py: each cloth node's normal contact
force, shared by the barycentric weights of its closest body triangle, divided by each
vertex's area share, 1/3 of its adjacent triangles).
"""

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # a fresh clone without install

import numpy as np  # noqa: E402

from fabricdrape import _core, obstacles  # noqa: E402
from fabricdrape.drape import DrapeScene, run  # noqa: E402
from fabricdrape.errors import InvalidInputError  # noqa: E402
from fabricdrape.pressure import pressure_from_run, write_pressure_ply  # noqa: E402
from fabricdrape.scripts import (add_common_arguments, add_mannequin_argument,  # noqa: E402
                                 engine_from, fabric_from, main_guard, mannequin_from, out_dir)


def shoulder_start(V: np.ndarray, neck_half_width_m: float, drop_m: float,
                   clearance_m: float) -> dict:
    """Sheet height (m), neck axis (x, z, m) and neck radius (m) of a body's vertices V
    (#V x 3, m, +Y up, centred on x = z = 0): see the module docstring."""
    side = np.abs(V[:, 0]) > neck_half_width_m
    if not np.any(side):
        raise InvalidInputError(f"shawl: the body is nowhere wider than 2 x --neck-half-width "
                                f"= {2 * neck_half_width_m} m (rule: a body with shoulders)")
    shoulder_y = float(V[side, 1].max())
    sheet_y = shoulder_y + drop_m
    ring = V[np.abs(V[:, 1] - sheet_y) <= clearance_m]
    if len(ring) == 0:
        raise InvalidInputError(f"shawl: no body at the sheet height {sheet_y:.3f} m (shoulders "
                                f"at {shoulder_y:.3f} m + --drop {drop_m} m; rule: the sheet must "
                                "start around the neck, below the top of the head)")
    cx = 0.5 * (ring[:, 0].min() + ring[:, 0].max())
    cz = 0.5 * (ring[:, 2].min() + ring[:, 2].max())
    r = float(np.hypot(ring[:, 0] - cx, ring[:, 2] - cz).max())
    return {"shoulder_y_m": shoulder_y, "sheet_y_m": sheet_y, "neck_axis_xz_m": (float(cx), float(cz)),
            "neck_radius_m": r}


def square_with_hole(size_m: float, nodes: int, grain_deg: float, hole_radius_m: float):
    """The size x size square (nodes x nodes grid, warp at grain_deg from the pattern x axis)
    without the triangles that have a node within hole_radius_m of its centre, unused nodes
    dropped. Returns the ClothMesh and each kept node's (x, z) offset from the centre, m
    (pattern x -> world +x, pattern y -> world -z, as horizontal_sheet)."""
    full = _core.make_rectangle(size_m, size_m, nodes, nodes, np.deg2rad(grain_deg))
    uv = np.asarray(full.pattern_uv_m)
    xz = np.column_stack([uv[:, 0] - size_m / 2, size_m / 2 - uv[:, 1]])
    T = np.asarray(full.triangles)
    inside = np.hypot(xz[:, 0], xz[:, 1]) < hole_radius_m
    keep_t = ~inside[T].any(axis=1)
    used = np.zeros(len(uv), bool)
    used[T[keep_t].ravel()] = True
    new_index = -np.ones(len(uv), np.int64)
    new_index[used] = np.arange(used.sum())
    mesh = _core.ClothMesh(int(used.sum()), new_index[T[keep_t]].astype(np.int32),
                           np.asarray(full.rest_material_m)[keep_t],
                           [int(p) for p in np.asarray(full.triangle_panel)[keep_t]],
                           list(full.panels), uv[used])
    return mesh, xz[used]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0], epilog=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    add_common_arguments(p, fabric="silk", time_s=2.0)
    add_mannequin_argument(p, default="38")
    p.set_defaults(to_rest=True)
    p.add_argument("--no-rest", dest="to_rest", action="store_false",
                   help="stop at --time instead of draping to rest (default: to rest)")
    p.add_argument("--size", type=float, default=1.2, help="side of the square, m (default 1.2)")
    # 21: to rest in 157 s wall / 118 s CPU (4.18 s simulated, 2 cores under a load of ~5);
    # 31 had not reached 2 s simulated after 196 s CPU; 12 (11 cm) lets the shoulders pass
    # between the nodes.
    p.add_argument("--nodes", type=int, default=21,
                   help="nodes per side (default 21: 6 cm spacing; the contact is node-vs-body, "
                        "so keep the spacing well under the shoulder width, ~10 cm)")
    p.add_argument("--drop", type=float, default=0.02,
                   help="start height of the sheet above the shoulder top, m (default 0.02)")
    p.add_argument("--hole-radius", type=float, default=None,
                   help="neck hole radius, m (default: the neck's radius at the sheet height "
                        "+ --clearance)")
    p.add_argument("--clearance", type=float, default=0.015,
                   help="gap between the hole's edge and the neck, and the height band of the "
                        "neck cross-section, m (default 0.015)")
    p.add_argument("--neck-half-width", type=float, default=0.1,
                   help="body points farther sideways than this are shoulders, not neck or "
                        "head, m (default 0.1)")
    args = p.parse_args(argv)

    def body():
        fabric = fabric_from(args)
        mannequin = mannequin_from(args.mannequin)
        for name in ("size", "clearance", "neck_half_width"):
            if not getattr(args, name) > 0:
                raise InvalidInputError(f"--{name.replace('_', '-')} = {getattr(args, name)}: "
                                        "must be > 0 (m)")
        V = np.asarray(mannequin.vertices, float)
        start = shoulder_start(V, args.neck_half_width, args.drop, args.clearance)
        hole = (args.hole_radius if args.hole_radius is not None
                else start["neck_radius_m"] + args.clearance)
        if not 0 <= hole < args.size / 2:
            raise InvalidInputError(f"--hole-radius = {hole}: must be in [0, --size / 2) (m)")
        mesh, xz = square_with_hole(args.size, args.nodes, args.grain, hole)
        cx, cz = start["neck_axis_xz_m"]
        x0 = np.column_stack([xz[:, 0] + cx, np.full(len(xz), start["sheet_y_m"]), xz[:, 1] + cz])
        body_ob = obstacles.mesh_body(mannequin)
        scene = DrapeScene("shawl", fabric, mesh, x0, [body_ob], axis_xz=(cx, cz),
                           extra_config={"size_m": args.size, "nodes_per_side": args.nodes,
                                         "mannequin": args.mannequin,
                                         "body": mannequin.name, "drop_m": args.drop,
                                         "hole_radius_m": hole, "clearance_m": args.clearance,
                                         "neck_half_width_m": args.neck_half_width,
                                         "start": start, "grain_deg": args.grain,
                                         "bending_scale": args.bending_scale})

        def finish(r, out):
            """pressure.ply and the force balance on the body (fabricdrape/pressure.py)."""
            x = np.asarray(r.drape.x)
            pm = pressure_from_run(r, body_ob.shape.tree)  # the body is obstacle 0
            if out:
                write_pressure_ply(out / "pressure.ply", V, mannequin.faces, pm)
            m = np.asarray(r.model.masses_kg)
            g_vec = np.asarray(_core.ClothModelOptions().gravity_m_s2, float)
            g = float(np.linalg.norm(g_vec))
            v = np.asarray(r.drape.v).reshape(-1, 3)
            # Force balance: internal forces sum to zero (translation invariance), so the net
            # force is sum F_i = sum c_i + M g_vec - alpha_1 sum m_i v_i. At rest every node
            # has |F_i| <= r (m_i g + |c_i|) (r = max_relative_force), which bounds the
            # residual |sum c_i + M g_vec| by r sum (m_i g + |c_i|) + alpha_1 |sum m_i v_i|.
            residual = float(np.linalg.norm(pm.contact_force_N + m.sum() * g_vec))
            rel = float(r.drape.max_relative_force())
            bound = (rel * (m.sum() * g + pm.contact_force_abs_sum_N)
                     + r.options.alpha_1_s * float(np.linalg.norm(m @ v)))
            return {"pressure": pm.summary(),
                    "cloth_mass_kg": float(m.sum()), "cloth_weight_N": float(m.sum()) * g,
                    "force_balance": {"residual_N": residual, "bound_at_rest_N": bound,
                                      "vertical_contact_over_weight":
                                          float(-pm.contact_force_N @ g_vec / g) / (m.sum() * g),
                                      "vertical_pressure_over_weight":
                                          float(-pm.normal_force_vector_N @ g_vec / g)
                                          / (m.sum() * g)}}

        return run(scene, time_s=args.time, to_rest=args.to_rest, rest_limit_s=args.rest_limit,
                   frames=args.frames, out_dir=out_dir(args, "shawl"),
                   options=engine_from(args), progress=not args.quiet,
                   render=not args.no_render, finish=finish).metrics

    return main_guard(body)


if __name__ == "__main__":
    sys.exit(main())
