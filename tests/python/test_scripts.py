"""The example scripts, run as a user runs them (small resolutions), and their errors."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def script(name, *args, timeout=600):
    return subprocess.run([sys.executable, str(ROOT / "py" / name), *args], capture_output=True,
                          text=True, timeout=timeout)


def test_sphere_writes_every_output(tmp_path):
    out = tmp_path / "s"
    r = script("sphere.py", "--nodes", "11", "--size", "0.3", "--radius", "0.1", "--time", "0.4",
               "--frames", "4", "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    for f in ("final.obj", "final.ply", "final.png", "anim.gif", "config.json", "metrics.json"):
        assert (out / f).stat().st_size > 0, f
    m = json.loads((out / "metrics.json").read_text())
    for key in ("sim_time_s", "wall_time_s", "steps", "rhs_evals", "jacobian_evals",
                "factorizations", "nodes", "triangles", "max_penetration_m", "max_strain",
                "mean_strain", "kinetic_energy_J", "at_rest", "folds", "drape_area_ratio",
                "self_intersections"):
        assert key in m, key
    assert m["nodes"] == 121 and m["triangles"] == 200
    assert m["max_penetration_m"] == 0.0 and m["self_intersections"] == 0
    assert m["sim_time_s"] == pytest.approx(0.4)
    cfg = json.loads((out / "config.json").read_text())
    assert cfg["fabric"]["name"] == "cotton-rayon" and cfg["radius_m"] == 0.1


def test_tablecloth_runs(tmp_path):
    out = tmp_path / "t"
    r = script("tablecloth.py", "--fabric", "rayon", "--nodes", "11", "--size", "0.5",
               "--table-size", "0.3", "--time", "0.3", "--out", str(out), "--quiet",
               "--no-render")
    assert r.returncode == 0, r.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["max_penetration_m"] == 0.0 and m["nodes"] == 121 and m["self_intersections"] == 0


@pytest.mark.parametrize("args, message", [
    (["--fabric", "velvet"], "fabric 'velvet'"),
    (["--nodes", "1"], "nx = 1"),
    (["--size", "-1"], "size_x_m = -1"),
    (["--radius", "0"], "radius_m = 0"),
    (["--time", "0"], "time_s = 0"),
    (["--drop", "-0.2"], "intersects"),
])
def test_bad_input_is_one_clear_line(tmp_path, args, message):
    r = script("sphere.py", "--nodes", "5", "--size", "0.3", "--radius", "0.1", "--quiet",
               "--out", str(tmp_path / "x"), *args)
    assert r.returncode != 0
    assert r.stderr.startswith("error: "), r.stderr
    assert message in r.stderr, r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "x" / "final.obj").exists()


def test_body_vertex_contact_is_on_by_default_and_can_be_turned_off():
    """Body-vertex contact is the default in the engine and the scripts; the flag turns it off."""
    import argparse

    from fabricdrape.drape import EngineOptions
    from fabricdrape.scripts import add_common_arguments
    assert EngineOptions().body_vertex_contact is True
    p = argparse.ArgumentParser()
    add_common_arguments(p, fabric="silk", time_s=1.0)
    assert p.parse_args([]).body_vertex_contact is True
    assert p.parse_args(["--no-body-vertex-contact"]).body_vertex_contact is False
    assert p.parse_args(["--body-vertex-contact"]).body_vertex_contact is True
