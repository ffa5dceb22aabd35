"""fabricdrape.drape: to-rest runs (dynamic phase, then the settling phase) end in a state
that is an equilibrium by an independent measure: the sphere carries the cloth's weight."""

import dataclasses

import numpy as np
import pytest

from fabricdrape import _core, fabrics, obstacles
from fabricdrape.drape import DrapeScene, EngineOptions, run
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
    # Global balance, not the per-node criterion: the contact forces' vertical sum equals
    # the weight (the cloth hangs free of everything else) within 1 %.
    model = _core.ClothModel(mesh, [scene.fabric.native], _core.ClothModelOptions())
    x = res.V.reshape(-1)
    posed = [_core.PosedObstacle(o.shape, o.pose) for o in scene.obstacles]
    Fc = np.asarray(model.contact_forces(x, np.zeros_like(x), posed)).reshape(-1, 3)
    weight = float(np.sum(model.masses_kg)) * 9.80665
    assert abs(Fc[:, 1].sum() - weight) <= 0.01 * weight, (Fc[:, 1].sum(), weight)


def test_to_rest_with_a_moving_obstacle_is_refused_before_any_time_is_spent():
    mesh = _core.make_rectangle(0.3, 0.3, 5, 5)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, 0.05)
    moving = dataclasses.replace(obstacles.floor(0.0), velocity_m_s=(0.0, 0.1, 0.0))
    scene = DrapeScene("lift", fabrics.get("cotton-rayon"), mesh, x0, [moving])
    with pytest.raises(InvalidInputError, match="to_rest needs fixed obstacles"):
        run(scene, time_s=0.1, to_rest=True, progress=False, render=False)


@pytest.mark.parametrize("field", ["error_norm", "settle_error_norm"])
def test_an_unknown_error_norm_is_refused_naming_the_field(field):
    mesh = _core.make_rectangle(0.3, 0.3, 5, 5)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, 0.05)
    scene = DrapeScene("floor", fabrics.get("cotton-rayon"), mesh, x0, [obstacles.floor(0.0)])
    with pytest.raises(InvalidInputError, match=f"{field} = 'l2': must be one of 'rms'"):
        run(scene, time_s=0.01, progress=False, render=False,
            options=EngineOptions(**{field: "l2"}))


@pytest.mark.parametrize("bad", [-0.01, float("nan")])
def test_a_bad_energy_growth_limit_is_refused_naming_the_field(bad):
    mesh = _core.make_rectangle(0.3, 0.3, 5, 5)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, 0.05)
    scene = DrapeScene("floor", fabrics.get("cotton-rayon"), mesh, x0, [obstacles.floor(0.0)])
    with pytest.raises(InvalidInputError, match="energy_growth_limit = .*: must be finite and >= 0"):
        run(scene, time_s=0.01, progress=False, render=False,
            options=EngineOptions(energy_growth_limit=bad))
