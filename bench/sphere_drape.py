#!/usr/bin/env python3
"""Benchmark: the seed's Example 1 (1 x 1 m cloth, 50 x 50 nodes, sphere r = 0.125 m, 2 s).

Prints, for CVODE with the default options: wall time, steps, evaluations, the share of wall
time in force assembly, Jacobian assembly, factorisation + solves and contact, and peak
memory. Then the fixed-step implicit Euler baseline at the largest step (halving from
4 ms) whose final state is within 1 mm RMS of CVODE's, and the ratio of the wall times.
Finally the time per step at 25 x 25 and 100 x 100 nodes (cost growth with size).
All numbers are measured in this one process, so ratios hold on a noisy machine.

    python bench/sphere_drape.py            # the full benchmark (several minutes)
    python bench/sphere_drape.py --quick    # 25 x 25 nodes, 0.5 s: a smoke run
"""

import argparse
import resource
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))

from fabricdrape import _core, fabrics, obstacles  # noqa: E402
from fabricdrape.drape import DrapeScene, EngineOptions, Run  # noqa: E402


def scene(nodes: int, size: float = 1.0, radius: float = 0.125) -> DrapeScene:
    mesh = _core.make_rectangle(size, size, nodes, nodes)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, radius + 0.02)
    return DrapeScene("sphere", fabrics.get("cotton-rayon"), mesh, x0, [obstacles.sphere(radius)])


def drape(nodes: int, t_end: float, **opt) -> Run:
    r = Run(scene(nodes), EngineOptions(**opt))
    t = 0.0
    while t < t_end - 1e-12:
        t = min(t + 0.02, t_end)
        r.advance_to(t)
    return r


def contact_share(r: Run, reps: int = 5) -> float:
    """Fraction of an energy evaluation spent on the contact barrier at the final state."""
    x = np.asarray(r.drape.x)
    obst = r.drape.obstacles()

    def timed(o):
        t0 = time.perf_counter()
        for _ in range(reps):
            r.model.energies(x, o)
        return time.perf_counter() - t0
    with_c, without = timed(obst), timed([])
    return max(0.0, (with_c - without) / with_c) if with_c > 0 else 0.0


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--nodes", type=int, default=50)
    p.add_argument("--time", type=float, default=2.0)
    a = p.parse_args()
    nodes, t_end = (25, 0.5) if a.quick else (a.nodes, a.time)

    print(f"== CVODE, {nodes} x {nodes} nodes, {t_end} s simulated")
    r = drape(nodes, t_end)
    m = r.metrics()
    wall = m["wall_time_s"]
    print(f"wall {wall:.2f} s, steps {m['steps']}, rhs {m['rhs_evals']}, jacobians "
          f"{m['jacobian_evals']}, factorizations {m['factorizations']}, "
          f"max_penetration_m {m['max_penetration_m']}, nan {not np.all(np.isfinite(r.V))}")
    print(f"share of wall: forces {m['time_in_forces_s'] / wall:.0%}, jacobians "
          f"{m['time_in_jacobians_s'] / wall:.0%}, factorisation+solves "
          f"{(m['time_in_factorization_s'] + m['time_in_solves_s']) / wall:.0%}, contact "
          f"(of energy evaluation) {contact_share(r):.0%}")
    print(f"peak memory {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")
    ref = r.V.copy()

    print("== implicit Euler baseline (fixed step)")
    h = 4e-3
    best = None
    while h >= 1.25e-4:
        try:
            e = drape(nodes, t_end, integrator="implicit_euler", euler_step_s=h)
            rms = float(np.sqrt(np.mean(np.sum((e.V - ref) ** 2, axis=1))))
            print(f"h = {h:g} s: wall {e.wall_s:.2f} s, RMS distance to CVODE {rms * 1e3:.2f} mm")
            if rms <= 1e-3:
                best = (h, e.wall_s)
                break
        except Exception as exc:  # a failed fixed step is a data point, not a crash
            print(f"h = {h:g} s: failed ({str(exc).splitlines()[0][:100]})")
        h /= 2
    if best:
        print(f"baseline h = {best[0]:g} s; wall ratio implicit Euler / CVODE = "
              f"{best[1] / wall:.2f}")
    else:
        print("no fixed step down to 1.25e-4 s reached CVODE's state within 1 mm RMS")

    print("== cost per step against size (0.1 s simulated)")
    for n in ((13, 25) if a.quick else (25, 100)):
        s = drape(n, 0.1)
        st = s.drape.stats()
        print(f"{n} x {n}: {s.wall_s / max(st.steps, 1) * 1e3:.2f} ms/step over {st.steps} steps "
              f"({s.wall_s:.2f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
