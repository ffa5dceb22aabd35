"""The seed paper's drape claims, simulated to rest (long: marked nightly).

Example 2 (Wu, Au & Yuen 2003): the same cloth over a sphere with its bending moduli scaled
by 5 and by 1/5 drapes with 4 and 8 folds respectively: the stiffer cloth makes fewer folds.
The counts found are printed; the test asserts the ordering, at rest."""

import json

import pytest

from fabricdrape import _core, fabrics, obstacles
from fabricdrape.drape import DrapeScene, run


def drape_to_rest(bending_scale: float, nodes: int = 36):
    f = fabrics.get("cotton-rayon").with_bending_scale(bending_scale)
    mesh = _core.make_rectangle(1.0, 1.0, nodes, nodes)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, 0.125 + 0.02)
    scene = DrapeScene("sphere", f, mesh, x0, [obstacles.sphere(0.125)])
    return run(scene, time_s=1.0, to_rest=True, rest_limit_s=10.0, progress=False,
               render=False).metrics


@pytest.mark.nightly
def test_stiffer_cloth_makes_fewer_folds():
    stiff, soft = drape_to_rest(5.0), drape_to_rest(0.2)
    print(json.dumps({"x5": {k: stiff[k] for k in ("folds", "at_rest", "sim_time_s", "wall_time_s")},
                      "x0.2": {k: soft[k] for k in ("folds", "at_rest", "sim_time_s", "wall_time_s")}}))
    assert stiff["max_penetration_m"] == 0.0 and soft["max_penetration_m"] == 0.0
    assert stiff["folds"] < soft["folds"]
