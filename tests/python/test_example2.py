"""The seed's Example 2 (Wu, Au & Yuen 2003): the same cloth on the sphere of Example 1 with
its bending moduli scaled by 5 and by 0.2. The seed reports that the stiffer cloth forms
fewer folds (4 at x5, 8 at x0.2). Checked at rest, as a user runs it (py/sphere.py
--to-rest), at a reduced resolution so the pair fits the nightly budget.

Folds are the lobes of the hanging skirt around the vertical axis (fabricdrape.metrics.folds).
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NODES = "30"  # 3.4 cm spacing: a fold of the soft case (~30 cm wide) spans ~9 nodes


def drape_to_rest(tmp_path: Path, scale: str) -> dict:
    out = tmp_path / f"x{scale}"
    r = subprocess.run([sys.executable, str(ROOT / "py" / "sphere.py"), "--fabric",
                        "cotton-rayon", "--bending-scale", scale, "--nodes", NODES,
                        "--to-rest", "--rest-limit", "12", "--no-render", "--quiet",
                        "--out", str(out)], capture_output=True, text=True, timeout=3000)
    assert r.returncode == 0, r.stderr
    return json.loads((out / "metrics.json").read_text())


@pytest.mark.nightly
@pytest.mark.xfail(strict=True, reason=(
    "known failure (2026-12-13): a 30 x 30 cloth does not reach rest within 12 s simulated "
    "(RMS speed 2-3 cm/s, max net force 21-65 x a node's weight), and at 12 s the fold "
    "counts are x5: 6, x0.2: 5, the opposite of the seed's; strict, so a fix shows up"))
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
    assert stiff["folds"] < soft["folds"]
    # The stiffer cloth also stands out further (larger projected area), an independent
    # reading of the same claim.
    assert stiff["drape_area_ratio"] > soft["drape_area_ratio"]
