"""The seed's Example 2 (Wu, Au & Yuen 2003): the same cloth on the sphere of Example 1 with
its bending moduli scaled by 5 and by 0.2. The seed reports that the stiffer cloth forms
fewer folds (4 at x5, 8 at x0.2). Checked at rest, as a user runs it (py/sphere.py
--to-rest), at 40 x 40 nodes so the pair fits the nightly budget (without self-collision; see
drape_to_rest).

Measured fold counts at rest (x5 / x0.2), start 2 cm above the sphere unless stated:
- 2026-12-13 evening (before that night's solver changes): 6 / 7, drape area ratio
  0.122 / 0.093;
- 2026-12-13 late (the block factorisation, closed-form hinge gradient, self-contact
  changes; rounding alone changes a drape's folds): 7 / 6 (area 0.114 / 0.101); starting
  2.1 cm above: 5 / 4 (0.131 / 0.094); 2.2 cm: 5 / 4 (0.125 / 0.117);
- 2026-12-14 (settling with the per-node error norm, docs/engine.md "At rest"): 7 / 7
  (0.114 / 0.100), at rest after 4.04 / 4.58 s simulated and 26 / 32 s wall (before:
  12.0 / 7.2 s, 179 / 120 s);
- 2026-12-18 (the energy guard, docs/engine.md): 5 / 6 (0.118 / 0.100), at rest after
  3.76 / 4.28 s simulated and 26 / 27 s wall.
So at this resolution and without self-collision the fold counts of the two cases are within
one of each other and the stiffer cloth made as many or more folds in four of six runs: the
seed's fold claim is NOT reliably reproduced here (an expected failure below, kept visible;
it passed once). The projected
area (the drape coefficient's reading of stiffness: the stiffer cloth stands out further,
Cusick 1968) is larger for the stiffer cloth in all four runs, and is asserted.

Folds are the lobes of the hanging skirt around the vertical axis (fabricdrape.metrics.folds).
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NODES = "40"  # 2.6 cm spacing: at 30 x 30 both cases made 5 folds (the soft one under-resolved)


def sphere(tmp_path: Path, scale: str, *args: str, nodes: str = NODES) -> dict:
    out = tmp_path / f"x{scale}"
    r = subprocess.run([sys.executable, str(ROOT / "py" / "sphere.py"), "--fabric",
                        "cotton-rayon", "--bending-scale", scale, "--nodes", nodes,
                        "--no-render", "--quiet", "--out", str(out), *args],
                       capture_output=True, text=True, timeout=3000)
    assert r.returncode == 0, r.stderr
    return json.loads((out / "metrics.json").read_text())


def drape_to_rest(tmp_path: Path, scale: str) -> dict:
    # Without self-collision, to fit the nightly budget: with it, the x5 drape rested after
    # 4.6 s simulated (216 s wall, 4 folds, 0 self-intersections), but the soft x0.2 drape's
    # settling phase (rtol 1e-6) took ~5,000 steps per simulated second among its creases'
    # self-contact pairs and was still at RMS 6 mm/s after 3.25 s (264 s wall; measured
    # 2026-12-13). Self-collision in the soft case is checked over the fall below.
    return sphere(tmp_path, scale, "--to-rest", "--rest-limit", "20", "--no-self-collision")


@pytest.fixture(scope="module")
def example2_at_rest(tmp_path_factory):
    """Both drapes of Example 2 at rest (run once for the tests below): (x5, x0.2) metrics."""
    tmp = tmp_path_factory.mktemp("example2")
    stiff = drape_to_rest(tmp, "5")
    soft = drape_to_rest(tmp, "0.2")
    print(f"\n[example 2] folds at rest: x5 -> {stiff['folds']} (seed 4), "
          f"x0.2 -> {soft['folds']} (seed 8); drape area ratio {stiff['drape_area_ratio']:.3f}"
          f" / {soft['drape_area_ratio']:.3f}; rest after {stiff['sim_time_s']:.2f} s / "
          f"{soft['sim_time_s']:.2f} s simulated, {stiff['wall_time_s']:.0f} s / "
          f"{soft['wall_time_s']:.0f} s wall")
    return stiff, soft


@pytest.mark.nightly
def test_stiffer_cloth_stands_out_further_at_rest(example2_at_rest):
    stiff, soft = example2_at_rest
    assert stiff["at_rest"] and soft["at_rest"]
    assert stiff["max_penetration_m"] == 0.0 and soft["max_penetration_m"] == 0.0
    assert stiff["drape_area_ratio"] > soft["drape_area_ratio"]


@pytest.mark.nightly
@pytest.mark.xfail(strict=False, reason="the seed's fold claim is not reproduced at 40 x 40 "
                   "without self-collision: measured 7/6, 5/4, 5/4 folds (x5/x0.2) on "
                   "2026-12-13 late, 7/7 on 2026-12-14, 5/6 on 2026-12-18 (module "
                   "docstring)")
def test_stiffer_cloth_makes_fewer_folds_at_rest(example2_at_rest):
    stiff, soft = example2_at_rest
    assert stiff["folds"] < soft["folds"]


@pytest.mark.nightly
def test_soft_cloth_never_crosses_itself_with_self_collision(tmp_path):
    """The seed's soft case (x0.2), which folds the most, over its 2 s fall with
    self-collision on (the default): no crossing triangle pair and no node in the sphere.
    (Without self-collision Example 1 at 25 x 25 ended with 253 crossing pairs, so the
    check can fail.)"""
    # 25 x 25 nodes: measured 41 s wall, 2,023 steps, 14 CCD refusals, 0 crossing pairs. At
    # 40 x 40 one run took 104 s, another (chunked differently by run()) more than 12 min,
    # too uncertain for the nightly budget.
    m = sphere(tmp_path, "0.2", "--time", "2.0", nodes="25")
    print(f"\n[example 2, x0.2, self-collision] {m['steps']} steps, {m['wall_time_s']:.0f} s wall,"
          f" CCD refusals {m['ccd_refusals']}, self_intersections {m['self_intersections']}")
    assert m["status"] == "ok"
    assert m["self_intersections"] == 0 and m["max_penetration_m"] == 0.0
