#!/usr/bin/env python3
"""A square table cloth drapes over a table: the seed paper's Example 4.

    python py/tablecloth.py --fabric cotton
    python py/tablecloth.py --fabric rayon --table square

The table top is a cylinder (round, sharp rim) or a box (square) whose top is at
--table-height; the cloth starts flat and horizontal, centred, --drop above it.
"""

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # a fresh clone without install

from fabricdrape import _core, obstacles  # noqa: E402
from fabricdrape.drape import DrapeScene, run  # noqa: E402
from fabricdrape.scripts import (add_common_arguments, engine_from, fabric_from,  # noqa: E402
                                 main_guard, out_dir)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_common_arguments(p, fabric="cotton", time_s=2.0)
    p.add_argument("--size", type=float, default=1.0, help="cloth side, m")
    p.add_argument("--nodes", type=int, default=40, help="nodes per side")
    p.add_argument("--table", choices=("round", "square"), default="round", help="table top shape")
    p.add_argument("--table-size", type=float, default=0.6,
                   help="table top diameter (round) or side (square), m")
    p.add_argument("--table-height", type=float, default=0.75, help="height of the top, m")
    p.add_argument("--top-thickness", type=float, default=0.03, help="table top thickness, m")
    p.add_argument("--drop", type=float, default=0.02, help="start height above the top, m")
    p.add_argument("--no-floor", action="store_true", help="no floor at y = 0")
    args = p.parse_args(argv)

    def body():
        fabric = fabric_from(args)
        mesh = _core.make_rectangle(args.size, args.size, args.nodes, args.nodes,
                                    args.grain * 3.141592653589793 / 180)
        x0 = _core.horizontal_sheet(mesh.pattern_uv_m, args.table_height + args.drop)
        half = args.top_thickness / 2
        centre = (0.0, args.table_height - half, 0.0)
        if args.table == "round":
            top = obstacles.cylinder(args.table_size / 2, half, centre)
        else:
            top = obstacles.box((args.table_size / 2, half, args.table_size / 2), centre)
        obs = [top] + ([] if args.no_floor else [obstacles.floor(0.0)])
        scene = DrapeScene("tablecloth", fabric, mesh, x0, obs,
                           extra_config={"size_m": args.size, "nodes_per_side": args.nodes,
                                         "table": args.table, "table_size_m": args.table_size,
                                         "table_height_m": args.table_height,
                                         "top_thickness_m": args.top_thickness,
                                         "drop_m": args.drop, "grain_deg": args.grain,
                                         "bending_scale": args.bending_scale})
        return run(scene, time_s=args.time, to_rest=args.to_rest, rest_limit_s=args.rest_limit,
                   frames=args.frames, out_dir=out_dir(args, "tablecloth"),
                   options=engine_from(args), progress=not args.quiet,
                   render=not args.no_render).metrics

    return main_guard(body)


if __name__ == "__main__":
    sys.exit(main())
