"""The seed's Example 2 (Wu, Au & Yuen 2003): the same cloth on the sphere of Example 1 with
its bending moduli scaled by 5 and by 0.2. The seed reports that the stiffer cloth forms
fewer folds (4 at x5, 8 at x0.2). Checked at rest, as a user runs it (py/sphere.py
--to-rest), at 40 x 40 nodes so the pair fits the nightly budget. Measured (2026-12-13):
6 folds at x5 and 7 at x0.2, drape area ratio 0.122 and 0.093, at rest after 12.0 s and
7.2 s simulated (179 s and 120 s wall).

Folds are the lobes of the hanging skirt around the vertical axis (fabricdrape.metrics.folds).
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NODES = "40"  # 2.6 cm spacing: at 30 x 30 both cases made 5 folds (the soft one under-resolved)


def drape_to_rest(tmp_path: Path, scale: str) -> dict:
    out = tmp_path / f"x{scale}"
    r = subprocess.run([sys.executable, str(ROOT / "py" / "sphere.py"), "--fabric",
                        "cotton-rayon", "--bending-scale", scale, "--nodes", NODES,
                        "--to-rest", "--rest-limit", "20", "--no-render", "--quiet",
                        "--out", str(out)], capture_output=True, text=True, timeout=3000)
    assert r.returncode == 0, r.stderr
    return json.loads((out / "metrics.json").read_text())


@pytest.mark.nightly
def test_stiffer_cloth_makes_fewer_folds_at_rest(tmp_path):
    stiff = drape_to_rest(tmp_path, "5")
    soft = drape_to_rest(tmp_path, "0.2")
    print(f"\n[example 2] folds at rest: x5 -> {stiff['folds']} (seed 4), "
          f"x0.2 -> {soft['folds']} (seed 8); drape area ratio {stiff['drape_area_ratio']:.3f}"
          f" / {soft['drape_area_ratio']:.3f}; rest after {stiff['sim_time_s']:.2f} s / "
          f"{soft['sim_time_s']:.2f} s simulated, {stiff['wall_time_s']:.0f} s / "
          f"{soft['wall_time_s']:.0f} s wall")
    assert stiff["at_rest"] and soft["at_rest"]
    assert stiff["max_penetration_m"] == 0.0 and soft["max_penetration_m"] == 0.0
    # self-collision is on by default: the soft case folds the most and must not cross itself
    assert stiff["self_intersections"] == 0 and soft["self_intersections"] == 0
    assert stiff["folds"] < soft["folds"]
    # The stiffer cloth also stands out further (larger projected area), an independent
    # reading of the same claim.
    assert stiff["drape_area_ratio"] > soft["drape_area_ratio"]
