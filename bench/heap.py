#!/usr/bin/env python3
"""Benchmark: the self-collision stress scene, a cloth dropped in a heap on a floor.

A square cloth (default 72 x 72 nodes, 10,082 triangles, 1 x 1 m, cotton-rayon) starts
vertical, its lower edge 1 cm above a floor and tilted 10 degrees out of the vertical so
that it buckles, and falls onto the floor, folding over itself into a heap. Prints the wall
time, the integrator's counters, the share of an evaluation spent in collision (obstacle
barrier + self-contact broad and narrow phase, measured by timing the model's energy with
and without them at the final state, with a fresh broad phase: an upper bound, since runs
reuse the self-contact candidates between evaluations), and the exact self-intersection count (must be 0)
and penetration (must be 0).

    python bench/heap.py            # 72 x 72 nodes, 1.5 s simulated (long)
    python bench/heap.py --quick    # 30 x 30 nodes, 0.8 s
"""

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))

from fabricdrape import _core, fabrics, obstacles  # noqa: E402
from fabricdrape.drape import DrapeScene, EngineOptions, Run  # noqa: E402


def heap_scene(nodes: int, size_m: float = 1.0, tilt_deg: float = 10.0) -> DrapeScene:
    mesh = _core.make_rectangle(size_m, size_m, nodes, nodes)
    uv = np.asarray(mesh.pattern_uv_m)
    u = uv[:, 0] - uv[:, 0].min()
    w = uv[:, 1] - uv[:, 1].min()  # height along the sheet
    a = math.radians(tilt_deg)
    x0 = np.stack([u - 0.5 * size_m, 0.01 + w * math.cos(a), w * math.sin(a)], axis=1)
    return DrapeScene("heap", fabrics.get("cotton-rayon"), mesh, x0, [obstacles.floor(0.0)])


def collision_share(r: Run, reps: int = 5) -> float:
    x = np.asarray(r.drape.x)
    obst = r.drape.obstacles()
    bare = Run(r.scene, EngineOptions(self_collision=False)).model

    def timed(model, o):
        t0 = time.perf_counter()
        for _ in range(reps):
            model.energies(x, o)
        return time.perf_counter() - t0
    full, none = timed(r.model, obst), timed(bare, [])
    return max(0.0, (full - none) / full) if full > 0 else 0.0


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--nodes", type=int, default=72)
    p.add_argument("--time", type=float, default=1.5)
    a = p.parse_args()
    nodes, t_end = (30, 0.8) if a.quick else (a.nodes, a.time)
    sc = heap_scene(nodes)
    r = Run(sc)
    tris = int(len(np.asarray(sc.mesh.triangles)))
    print(f"== heap: {nodes} x {nodes} nodes, {tris} triangles, {t_end} s simulated")
    t = 0.0
    while t < t_end - 1e-12:
        t = min(t + 0.05, t_end)
        r.advance_to(t)
        m = r.metrics()
        print(f"t = {t:.2f} s: wall {m['wall_time_s']:.1f} s, steps {m['steps']}, "
              f"self_intersections {m['self_intersections']}", flush=True)
    m = r.metrics()
    wall = m["wall_time_s"]
    print(f"wall {wall:.2f} s, steps {m['steps']}, rhs {m['rhs_evals']}, jacobians "
          f"{m['jacobian_evals']}, factorizations {m['factorizations']}, Newton failures "
          f"{m['nonlinear_convergence_failures']}, inadmissible {m['inadmissible_trial_states']}"
          f" (CCD {m['ccd_refusals']})")
    print(f"share of wall: forces {m['time_in_forces_s'] / wall:.0%}, jacobians "
          f"{m['time_in_jacobians_s'] / wall:.0%}, factorisation+solves "
          f"{(m['time_in_factorization_s'] + m['time_in_solves_s']) / wall:.0%}; collision "
          f"(of an energy evaluation with a fresh broad phase; runs reuse a Verlet list) "
          f"{collision_share(r):.0%}")
    print(f"self_intersections {m['self_intersections']}, max_penetration_m "
          f"{m['max_penetration_m']}, self-contact pairs at the end "
          f"{len(r.model.self_contact_pairs(np.asarray(r.drape.x)))}")
    return 0 if m["self_intersections"] == 0 and m["max_penetration_m"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
