#!/usr/bin/env python3
"""A square cloth falls onto a sphere: the seed paper's Examples 1-3.

    python py/sphere.py --fabric cotton-rayon                      # Example 1
    python py/sphere.py --fabric cotton-rayon --bending-scale 5    # Example 2 (also 1, 0.2)
    python py/sphere.py --fabric cotton-1 --size 0.6 --radius 0.09  # Example 3 (and cotton-2)

The cloth starts flat and horizontal, centred over the sphere, --drop above its top; there
is no floor unless --floor is given. Outputs go to --out (see fabricdrape.drape).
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
    add_common_arguments(p, fabric="cotton-rayon", time_s=2.0)
    p.add_argument("--size", type=float, default=1.0, help="cloth side, m")
    p.add_argument("--nodes", type=int, default=50, help="nodes per side (seed: 50)")
    p.add_argument("--radius", type=float, default=0.125, help="sphere radius, m")
    p.add_argument("--drop", type=float, default=0.02,
                   help="start height of the cloth above the sphere's top, m")
    p.add_argument("--floor", type=float, default=None,
                   help="add a floor this far below the sphere's centre, m (default: none)")
    args = p.parse_args(argv)

    def body():
        fabric = fabric_from(args)
        mesh = _core.make_rectangle(args.size, args.size, args.nodes, args.nodes,
                                    args.grain * 3.141592653589793 / 180)
        x0 = _core.horizontal_sheet(mesh.pattern_uv_m, args.radius + args.drop)
        obs = [obstacles.sphere(args.radius)]
        if args.floor is not None:
            obs.append(obstacles.floor(-args.floor))
        scene = DrapeScene("sphere", fabric, mesh, x0, obs,
                           extra_config={"size_m": args.size, "nodes_per_side": args.nodes,
                                         "radius_m": args.radius, "drop_m": args.drop,
                                         "grain_deg": args.grain,
                                         "bending_scale": args.bending_scale})
        return run(scene, time_s=args.time, to_rest=args.to_rest, rest_limit_s=args.rest_limit,
                   frames=args.frames, out_dir=out_dir(args, "sphere"),
                   options=engine_from(args), progress=not args.quiet,
                   render=not args.no_render).metrics

    return main_guard(body)


if __name__ == "__main__":
    sys.exit(main())
