#!/usr/bin/env python3
"""Benchmark: the seed's Example 1 (1 x 1 m cloth, 50 x 50 nodes, sphere r = 0.125 m, 2 s).

1. CVODE with the default options over the whole example, without and with
   self-collision (the default): wall time, steps, evaluations, the share of wall time in
   force assembly, Jacobian assembly, factorisation + solves and contact, peak memory, the
   drape's measures, self-intersections, and the ratio of the two wall times. The run
   without self-collision is repeated on one thread (EngineOptions.threads = 1; the default
   uses two on a two-core machine), which gives the same trajectory, and the ratio printed.
2. Equal accuracy, CVODE against the fixed-step implicit Euler baseline. A cloth wrapping
   a sphere buckles as soon as it lands (hoop compression), so its later states depend on
   perturbations at the rounding level: two tight CVODE runs (rtol 1e-5 and 1e-6) of a
   25 x 25 cloth already differ by 10 mm RMS at 0.2 s. A final state "within 1 mm" is
   therefore not a reproducible target at 2 s. The comparison is made over the first
   `--window` seconds (default 0.15 s: the fall and the first contact), where a tight
   CVODE run (rtol 1e-7) is the reference: the error of a run is the RMS node distance to
   it at the end of the window. The baseline's step is halved from 4 ms until its error is
   at most CVODE's (the same accuracy), and the ratio of the two wall times over the
   window is printed.
3. The time per step at other sizes (cost growth with the node count).

All timings are measured in this one process, so the ratios hold on a noisy machine.

    python bench/sphere_drape.py            # the full benchmark (tens of minutes)
    python bench/sphere_drape.py --quick    # 25 x 25 nodes, 0.5 s, short window: a smoke run
"""

import argparse
import resource
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))

from fabricdrape import _core, fabrics, obstacles  # noqa: E402
from fabricdrape.drape import DrapeScene, EngineOptions, Run, free_tick  # noqa: E402
from fabricdrape.errors import SimulationError  # noqa: E402


def scene(nodes: int, size: float = 1.0, radius: float = 0.125) -> DrapeScene:
    """Example 1: a flat cloth 2 cm above the sphere's top."""
    mesh = _core.make_rectangle(size, size, nodes, nodes)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, radius + 0.02)
    return DrapeScene("sphere", fabrics.get("cotton-rayon"), mesh, x0, [obstacles.sphere(radius)])


def drape(nodes: int, t_end: float, **opt) -> Run:
    r = Run(scene(nodes), EngineOptions(**opt))
    while r.time_s < t_end:  # free 0.02 s progress ticks, t_end exact: as fabricdrape.run
        r.advance_to(free_tick(r.time_s, 0.02, t_end), t_end)
    return r


def rms_m(a: np.ndarray, b: np.ndarray) -> float:
    """RMS node distance between two #V x 3 position arrays, m."""
    return float(np.sqrt(np.mean(np.sum((a - b) ** 2, axis=1))))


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


def report_run(r: Run) -> dict:
    m = r.metrics()
    wall = m["wall_time_s"]
    print(f"wall {wall:.2f} s, steps {m['steps']}, rhs {m['rhs_evals']}, jacobians "
          f"{m['jacobian_evals']} (forced {m['forced_jacobian_updates']}), factorizations "
          f"{m['factorizations']}, Newton failures {m['nonlinear_convergence_failures']}, "
          f"max_penetration_m {m['max_penetration_m']}, nan {not np.all(np.isfinite(r.V))}, "
          f"self_intersections {m['self_intersections']}, CCD refusals {m['ccd_refusals']}")
    print(f"share of wall: forces {m['time_in_forces_s'] / wall:.0%}, jacobians "
          f"{m['time_in_jacobians_s'] / wall:.0%}, factorisation+solves "
          f"{(m['time_in_factorization_s'] + m['time_in_solves_s']) / wall:.0%}, contact "
          f"(of an energy evaluation) {contact_share(r):.0%}")
    print(f"drape: folds {m['folds']}, drape_area_ratio {m['drape_area_ratio']:.3f}, "
          f"kinetic energy {m['kinetic_energy_J']:.3g} J, max strain {m['max_strain']:.4f}")
    return m


def report_failure_or_run(make_run) -> dict | None:
    """report_run(make_run()), or the failure's message and wall time if the run stops with a
    SimulationError (e.g. the integrator's stall guard): a failed run is a result here."""
    t0 = time.perf_counter()
    try:
        return report_run(make_run())
    except SimulationError as exc:
        print(f"FAILED after {time.perf_counter() - t0:.1f} s wall: {exc}")
        return None


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--nodes", type=int, default=50)
    p.add_argument("--time", type=float, default=2.0)
    p.add_argument("--window", type=float, default=0.15, help="accuracy window, s")
    a = p.parse_args()
    nodes, t_end, window = (25, 0.5, 0.1) if a.quick else (a.nodes, a.time, a.window)

    print(f"== 1a. CVODE, defaults without self-collision, {nodes} x {nodes} nodes, "
          f"{t_end} s simulated")
    off = report_failure_or_run(lambda: drape(nodes, t_end, self_collision=False))
    print(f"peak memory {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")
    print("== 1a'. the same on one thread (EngineOptions.threads = 1; the trajectory is the "
          "same bit for bit)")
    serial = report_failure_or_run(lambda: drape(nodes, t_end, self_collision=False, threads=1))
    if serial and off:
        print(f"two threads against one: {serial['wall_time_s'] / off['wall_time_s']:.2f} x "
              f"faster (same steps: {serial['steps'] == off['steps']})")
    print(f"== 1b. CVODE, defaults (self-collision on), {nodes} x {nodes} nodes, {t_end} s simulated")
    on = report_failure_or_run(lambda: drape(nodes, t_end))
    if on and off:
        print(f"self-collision costs {on['wall_time_s'] / off['wall_time_s']:.2f} x the run without")

    print(f"== 2. equal accuracy over the first {window} s "
          "(error = RMS node distance to a tight CVODE run)")
    ref = drape(nodes, window, rtol=1e-7, atol_position_m=1e-8, atol_velocity_m_s=1e-6)
    print(f"reference (rtol 1e-7): {ref.drape.stats().steps} steps, {ref.wall_s:.1f} s")
    cv = drape(nodes, window)
    err_cv = rms_m(cv.V, ref.V)
    print(f"CVODE defaults: wall {cv.wall_s:.2f} s, {cv.drape.stats().steps} steps, "
          f"error {err_cv * 1e3:.3f} mm")
    h, best = 4e-3, None
    while h >= 6.25e-5:
        try:
            e = drape(nodes, window, integrator="implicit_euler", euler_step_s=h)
            err = rms_m(e.V, ref.V)
            print(f"implicit Euler h = {h * 1e3:g} ms: wall {e.wall_s:.2f} s, error "
                  f"{err * 1e3:.3f} mm, Newton iterations {e.drape.stats().nonlinear_iterations}")
            if err <= err_cv:
                best = (h, e.wall_s)
                break
        except Exception as exc:  # a failed fixed step is a data point, not a crash
            print(f"implicit Euler h = {h * 1e3:g} ms: failed ({str(exc).splitlines()[0][:120]})")
        h /= 2
    if best:
        print(f"equal accuracy: baseline h = {best[0] * 1e3:g} ms; wall ratio implicit Euler / "
              f"CVODE = {best[1] / cv.wall_s:.2f}")
    else:
        print(f"no fixed step down to {h * 2e3:g} ms reached CVODE's error; the last one's "
              "wall time is a lower bound of the baseline's cost")

    print("== 3. cost per step against size (0.1 s simulated)")
    for n in ((13, 25) if a.quick else (25, 50, 100)):
        s = drape(n, 0.1)
        st = s.drape.stats()
        print(f"{n} x {n}: {s.wall_s / max(st.steps, 1) * 1e3:.2f} ms/step over {st.steps} steps "
              f"({s.wall_s:.2f} s), {st.jacobian_evals} Jacobians")
    return 0


if __name__ == "__main__":
    sys.exit(main())
