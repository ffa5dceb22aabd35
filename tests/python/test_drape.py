"""fabricdrape.drape: to-rest runs (dynamic phase, then the settling phase) end in a state
that is an equilibrium by an independent measure: the sphere carries the cloth's weight."""

import dataclasses

import numpy as np
import pytest

from fabricdrape import _core, fabrics, obstacles
from fabricdrape.drape import DrapeScene, EngineOptions, Run, free_tick, run
from fabricdrape.errors import InvalidInputError


def test_to_rest_settles_and_the_sphere_carries_the_weight():
    mesh = _core.make_rectangle(0.3, 0.3, 11, 11)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, 0.1 + 0.01)
    scene = DrapeScene("sphere", fabrics.get("cotton-rayon"), mesh, x0, [obstacles.sphere(0.1)])
    res = run(scene, time_s=0.5, to_rest=True, rest_limit_s=10.0, progress=False, render=False)
    m = res.metrics
    assert m["at_rest"] and m["max_penetration_m"] == 0.0
    assert m["rms_speed_m_s"] <= 2e-3 and m["max_relative_force"] <= 2e-2
    assert m["settling_from_s"] is not None and abs(m["settling_from_s"] - 0.5) < 1e-9
    assert m["sim_time_s"] > 0.5 and m["steps"] > 0
    # The step cuts by cause (both phases): each refused predictor is a refused evaluation,
    # and each cut is one of the Newton solver's failures (which also count its retries).
    # Each Newton restart follows a refused predictor or a refused converged state.
    assert 0 < m["inadmissible_predictors"] + m["newton_restarts"]
    assert m["inadmissible_predictors"] + m["newton_restarts"] <= m["inadmissible_trial_states"]
    assert (m["inadmissible_predictors"] + m["newton_divergences"]
            <= m["nonlinear_convergence_failures"])
    # Global balance, not the per-node criterion: the contact forces' vertical sum equals
    # the weight (the cloth hangs free of everything else) within 1 %.
    model = _core.ClothModel(mesh, [scene.fabric.native], _core.ClothModelOptions())
    x = res.V.reshape(-1)
    posed = [_core.PosedObstacle(o.shape, o.pose) for o in scene.obstacles]
    Fc = np.asarray(model.contact_forces(x, np.zeros_like(x), posed)).reshape(-1, 3)
    weight = float(np.sum(model.masses_kg)) * 9.80665
    assert abs(Fc[:, 1].sum() - weight) <= 0.01 * weight, (Fc[:, 1].sum(), weight)


def test_free_ticks_stay_on_their_grid_past_the_time_reached_and_end_on_the_end():
    assert free_tick(0.0, 0.02, 2.0) == 0.02
    assert abs(free_tick(0.485, 0.02, 2.0) - 0.5) < 1e-12
    assert abs(free_tick(24 * 0.02, 0.02, 2.0) - 0.5) < 1e-12  # on a tick: the next one
    assert free_tick(1.995, 0.02, 2.0) == 2.0
    for reached in np.linspace(0.0, 1.0, 997):
        t = free_tick(reached, 0.02, 5.0)
        assert reached < t <= reached + 0.02 + 1e-12
        assert abs(t / 0.02 - round(t / 0.02)) < 1e-9


def test_to_rest_with_a_moving_obstacle_is_refused_before_any_time_is_spent():
    mesh = _core.make_rectangle(0.3, 0.3, 5, 5)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, 0.05)
    moving = dataclasses.replace(obstacles.floor(0.0), velocity_m_s=(0.0, 0.1, 0.0))
    scene = DrapeScene("lift", fabrics.get("cotton-rayon"), mesh, x0, [moving])
    with pytest.raises(InvalidInputError, match="to_rest needs fixed obstacles"):
        run(scene, time_s=0.1, to_rest=True, progress=False, render=False)


def _assert_refused(options: EngineOptions, match: str) -> None:
    """A small drape on a floor with these options is refused with InvalidInputError
    matching `match` (the field, the value, the rule)."""
    mesh = _core.make_rectangle(0.3, 0.3, 5, 5)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, 0.05)
    scene = DrapeScene("floor", fabrics.get("cotton-rayon"), mesh, x0, [obstacles.floor(0.0)])
    with pytest.raises(InvalidInputError, match=match):
        run(scene, time_s=0.01, progress=False, render=False, options=options)


@pytest.mark.parametrize("field", ["error_norm", "settle_error_norm"])
def test_an_unknown_error_norm_is_refused_naming_the_field(field):
    _assert_refused(EngineOptions(**{field: "l2"}), f"{field} = 'l2': must be one of 'rms'")


@pytest.mark.parametrize("bad", [-0.01, float("nan")])
def test_a_bad_energy_growth_limit_is_refused_naming_the_field(bad):
    _assert_refused(EngineOptions(energy_growth_limit=bad),
                    "energy_growth_limit = .*: must be finite and >= 0")


@pytest.mark.parametrize("bad", [3, -1])
def test_a_bad_thread_count_is_refused_naming_the_field(bad):
    _assert_refused(EngineOptions(threads=bad), "threads = .*: must be 0 \\(automatic\\), 1 or 2")


@pytest.mark.parametrize("field,bad", [("max_order", 0), ("max_order", 6), ("max_order", 1.5),
                                       ("settle_max_order", 0), ("max_order", True)])
def test_a_bad_bdf_order_is_refused_naming_the_field(field, bad):
    _assert_refused(EngineOptions(**{field: bad}), f"{field} = .*: must be an integer in 1..5")


@pytest.mark.parametrize("bad", [-0.01, float("nan"), float("inf")])
def test_a_bad_friction_secant_speed_is_refused_naming_the_field(bad):
    _assert_refused(EngineOptions(friction_secant_speed_m_s=bad),
                    "friction_secant_speed_m_s = .*: must be finite and >= 0")


def test_one_and_two_threads_give_the_same_drape():
    """The helper thread changes the wall time only: same steps, same final state."""
    mesh = _core.make_rectangle(0.3, 0.3, 7, 7)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, 0.12)
    scene = DrapeScene("sphere", fabrics.get("cotton-rayon"), mesh, x0, [obstacles.sphere(0.1)])
    results = [run(scene, time_s=0.2, progress=False, render=False,
                   options=EngineOptions(threads=t)) for t in (1, 2)]
    assert results[0].metrics["steps"] == results[1].metrics["steps"] > 10
    assert np.array_equal(results[0].V, results[1].V)
    for k in ("self_contact_rebuilds", "self_contact_swaps", "self_contact_near_refreshes"):
        assert results[0].metrics[k] == results[1].metrics[k], k


def test_the_verlet_upkeep_is_counted_with_self_collision_only():
    """metrics.json's self_contact_* counters: each rebuild of a Verlet list refreshes its
    near list, so near refreshes >= rebuilds >= 1 (the first list); without self-collision
    there is no list."""
    mesh = _core.make_rectangle(0.3, 0.3, 7, 7)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, 0.12)
    scene = DrapeScene("sphere", fabrics.get("cotton-rayon"), mesh, x0, [obstacles.sphere(0.1)])
    on, off = (run(scene, time_s=0.2, progress=False, render=False,
                   options=EngineOptions(self_collision=sc)).metrics for sc in (True, False))
    assert 1 <= on["self_contact_rebuilds"] <= on["self_contact_near_refreshes"]
    assert on["self_contact_swaps"] >= 0
    assert (off["self_contact_rebuilds"], off["self_contact_swaps"],
            off["self_contact_near_refreshes"]) == (0, 0, 0)


def test_the_energy_guard_keeps_a_self_colliding_drape_passive_and_running():
    """Example 1 with self-collision at 25 x 25 nodes, started 3 mm higher, blended norm,
    0.5 s. With every obstacle fixed the total energy can only fall (every non-conservative
    force dissipates). Measured 2026-12-18: without the guard (energy_growth_limit = 0) BDF
    steps raised it by 1.18 x the energy scale between two 0.02 s stops, launched corner
    nodes and the run stalled at t = 0.395 s; with the default guard it finished (959
    steps, 13 refused) and E rose by at most 0.0032 of the scale between stops.
    The guard bounds each step (1e-2 of the scale), not the 10-40 steps between two stops:
    on the code of 2026-12-18 afternoon (forces equal to 2.5e-16 relative, other rounding,
    so another fold pattern) the same run took 907 steps, 13 refused, and E rose by 0.045
    of the scale between 0.32 and 0.34 s. Checked: the run finishes, and E never rises
    between stops by more than 0.1 of the scale, a tenth of the blow-up the guard stops."""
    mesh = _core.make_rectangle(1.0, 1.0, 25, 25)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, 0.125 + 0.023)
    scene = DrapeScene("sphere", fabrics.get("cotton-rayon"), mesh, x0, [obstacles.sphere(0.125)])
    opts = EngineOptions(error_norm="blended")
    assert opts.energy_growth_limit == 1e-2
    r = Run(scene, opts)
    m = np.asarray(r.model.masses_kg)

    def energy_and_scale():
        x = np.asarray(r.drape.x)
        v = np.asarray(r.drape.v).reshape(-1, 3)
        e = r.model.energies(x, r.drape.obstacles())
        kinetic = 0.5 * float(np.sum(m * np.sum(v ** 2, axis=1)))
        elastic = e.membrane_J + e.bending_J + abs(e.contact_J) + abs(e.self_contact_J)
        total = kinetic + e.membrane_J + e.bending_J + e.gravity_J + e.contact_J + e.self_contact_J
        return total, kinetic + elastic

    e0, s0 = energy_and_scale()
    worst, t = 0.0, 0.0
    while t < 0.5 - 1e-12:
        t = min(t + 0.02, 0.5)
        r.advance_to(t)  # raises SimulationError on a stall
        e1, s1 = energy_and_scale()
        worst = max(worst, (e1 - e0) / s0)
        e0, s0 = e1, s1
    metrics = r.metrics()
    print(f"\n[energy guard] {metrics['steps']} steps, {metrics['energy_refusals']} refused by "
          f"the guard, largest energy rise between stops {worst:.4f} of the scale")
    assert worst <= 0.1
    assert metrics["self_intersections"] == 0 and metrics["max_penetration_m"] == 0.0
    assert 1 <= metrics["self_contact_rebuilds"] <= metrics["self_contact_near_refreshes"]


def test_newton_restarts_replace_failed_attempts_and_can_be_switched_off():
    """EngineOptions.restart_newton (on by default): where the BDF predictor cannot be
    evaluated (a fold extrapolated through the cloth) or a converged state is refused, CVODE's
    Newton iteration restarts halfway along the path's safe part instead of failing the
    attempt (docs/engine.md, Integration). Example 1 with self-collision at 25 x 25 nodes,
    0.4 s: with it, restarts happen and no predictor failure is passed on to CVODE; without
    it, none happen and predictors fail. Both keep the cloth free of intersections."""
    mesh = _core.make_rectangle(1.0, 1.0, 25, 25)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, 0.125 + 0.02)
    scene = DrapeScene("sphere", fabrics.get("cotton-rayon"), mesh, x0, [obstacles.sphere(0.125)])
    assert EngineOptions().restart_newton
    on, off = (run(scene, time_s=0.4, progress=False, render=False,
                   options=EngineOptions(restart_newton=flag)).metrics for flag in (True, False))
    print(f"\n[restarts] on: {on['steps']} steps, {on['newton_restarts']} restarts, "
          f"{on['inadmissible_predictors']} failed predictors; off: {off['steps']} steps, "
          f"{off['inadmissible_predictors']} failed predictors")
    assert on["newton_restarts"] > 0 and on["inadmissible_predictors"] == 0
    assert off["newton_restarts"] == 0 and off["inadmissible_predictors"] > 0
    for m in (on, off):
        assert m["self_intersections"] == 0 and m["max_penetration_m"] == 0.0


def test_a_run_continued_in_a_forked_process_does_not_hang():
    """A forked child (multiprocessing's default start method on Linux) has no helper thread:
    its TaskPair runs both halves itself. The child advances the run its parent made and
    reaches the same state as the parent."""
    import multiprocessing as mp

    mesh = _core.make_rectangle(0.3, 0.3, 7, 7)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, 0.12)
    scene = DrapeScene("sphere", fabrics.get("cotton-rayon"), mesh, x0, [obstacles.sphere(0.1)])
    r = Run(scene, EngineOptions(threads=2))
    r.advance_to(0.05)
    ctx = mp.get_context("fork")
    q = ctx.Queue()

    def child():
        r.advance_to(0.1)
        q.put(np.asarray(r.drape.x).tolist())

    p = ctx.Process(target=child)
    p.start()
    p.join(timeout=120)
    assert p.exitcode == 0, f"child exit code {p.exitcode} (None: hung)"
    x_child = np.asarray(q.get(timeout=5))
    r.advance_to(0.1)
    assert np.array_equal(x_child, np.asarray(r.drape.x))
