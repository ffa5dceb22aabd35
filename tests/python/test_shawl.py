"""py/shawl.py (a square shawl over a mannequin's shoulders), its pressure map and
--mannequin parsing.

Fast tests: a coarse shawl over a short time (outputs, no penetration, pressure.ply and its
integral), the pressure of a sheet at rest on a flat-topped body against its weight (an
independent reference: a resting sheet on a horizontal surface presses with rho g), and the
--mannequin errors. Nightly: the default shawl (silk, 21 x 21, size 38 body) to rest.
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fabricdrape import _core, fabrics, load_body, obstacles
from fabricdrape.drape import DrapeScene, EngineOptions, run
from fabricdrape.errors import InvalidInputError
from fabricdrape.pressure import (pressure_from_run, read_pressure_ply,
                                  vertex_areas_m2, write_pressure_ply)
from fabricdrape.scripts import mannequin_from, parse_mannequin

ROOT = Path(__file__).resolve().parents[2]


def shawl(*args, timeout=1200):
    return subprocess.run([sys.executable, str(ROOT / "py" / "shawl.py"), *args],
                          capture_output=True, text=True, timeout=timeout)


def check_pressure_file(out: Path, metrics: dict):
    """pressure.ply reads back (also through VTK, an independent reader), has one pressure
    per body vertex, and integrates to the total normal force of metrics.json."""
    V, F, props = read_pressure_ply(out / "pressure.ply")
    body = mannequin_from("38")
    assert V.shape == body.vertices.shape and np.allclose(V, body.vertices, atol=1e-12)
    assert np.array_equal(F, body.faces)
    p = props["pressure_Pa"]
    # The areas are recomputed here from the file's own mesh, not taken from the file.
    A = vertex_areas_m2(V, F)
    np.testing.assert_allclose(props["area_m2"], A, rtol=1e-12)
    total = metrics["pressure"]["total_normal_force_N"]
    # sum_v p_v A_v = sum_i f_n,i up to round-off (17-digit values, ~1e4 terms): 1e-9.
    assert float(p @ A) == pytest.approx(total, rel=1e-9)
    import vtk
    r = vtk.vtkPLYReader()
    r.SetFileName(str(out / "pressure.ply"))
    r.Update()
    assert r.GetOutput().GetNumberOfPoints() == len(V)
    assert r.GetOutput().GetNumberOfCells() == len(F)
    return V, F, p, A


def test_shawl_fast_run_writes_outputs_and_pressure(tmp_path):
    out = tmp_path / "s"
    # 16 nodes (8 cm): with 12 (11 cm) the nodes straddle the shoulders and the cloth
    # falls through between them (the contact is node-vs-body, docs/engine.md)
    # 0.5 s: with air drag the sheet lands more slowly, and its centre lifts off the shoulders
    # for a moment (body contact 0.72 N at 0.2 s, 0 at 0.3 s, 0.96 N at 0.4 s, 5.5 N at 0.5 s)
    r = shawl("--nodes", "16", "--no-rest", "--time", "0.5", "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    for f in ("final.obj", "final.ply", "final.png", "config.json", "metrics.json",
              "pressure.ply"):
        assert (out / f).stat().st_size > 0, f
    m = json.loads((out / "metrics.json").read_text())
    assert m["status"] == "ok" and m["sim_time_s"] == pytest.approx(0.5)
    assert m["max_penetration_m"] == 0.0
    assert m["self_intersections"] == 0  # self-collision is on by default
    assert m["body_cloth_crossings"] == 0  # body-edge pairs are on by default
    cfg = json.loads((out / "config.json").read_text())
    assert cfg["fabric"]["name"] == "silk" and cfg["body"] == "body-38"
    assert cfg["obstacles"][0]["kind"] == "mesh"
    # The start clears the body: the hole is wider than the neck, the sheet above the
    # shoulders (the engine refuses an intersecting start anyway).
    assert cfg["hole_radius_m"] > cfg["start"]["neck_radius_m"]
    assert cfg["start"]["sheet_y_m"] == pytest.approx(cfg["start"]["shoulder_y_m"] + 0.02)
    V, F, p, A = check_pressure_file(out, m)
    assert m["pressure"]["total_normal_force_N"] > 0  # the cloth has landed
    # Pressure only where the cloth touches: every loaded vertex belongs to a body triangle
    # closest to a cloth node within the contact range (dhat + offset, from config.json)
    # of the body, or lies itself within that range of a cloth triangle (the body-vertex
    # pairs, which reach offset + dhat / 2); everywhere else exactly 0.
    obj = (out / "final.obj").read_text().splitlines()
    x = np.loadtxt([l[2:] for l in obj if l.startswith("v ")]).reshape(-1, 3)
    Fc = np.array([[int(w.split("/")[0]) - 1 for w in l.split()[1:4]] for l in obj
                   if l.startswith("f ")], np.int32)
    tree = _core.TriangleMeshTree(V, F.astype(np.int32))
    cp = tree.closest_points(x)
    reach = cfg["contact"]["dhat_m"] + cfg["contact"]["thickness_m"]
    near = np.asarray(cp.distance) <= reach + 1e-9
    touched = np.zeros(len(V), bool)
    touched[F[np.asarray(cp.triangle)[near]].ravel()] = True
    cloth = _core.TriangleMeshTree(x, Fc)
    touched |= np.asarray(cloth.closest_points(np.ascontiguousarray(V)).distance) <= reach + 1e-9
    # ... or ends a body edge that may be within that range of a cloth edge (the body-edge
    # pairs put their reaction on the edge's two ends): its midpoint within reach + half its
    # length of the cloth, a superset of those edges.
    Eb = np.asarray(tree.edges)
    mid = 0.5 * (V[Eb[:, 0]] + V[Eb[:, 1]])
    half = 0.5 * np.linalg.norm(V[Eb[:, 1]] - V[Eb[:, 0]], axis=1)
    close = np.asarray(cloth.closest_points(np.ascontiguousarray(mid)).distance) <= reach + half + 1e-9
    touched[Eb[close].ravel()] = True
    assert np.all(p[~touched] == 0.0)
    assert np.count_nonzero(p > 0) > 0
    assert np.all(p >= 0.0)  # tensile (damping) components are dropped, and reported
    assert m["pressure"]["dropped_tensile_force_N"] <= 0.0
    # Legs and feet (below 0.9 m) are far below the cloth: no pressure there.
    assert np.all(p[V[:, 1] < 0.9] == 0.0)


def flat_top_body(path: Path, side_m=0.4, height_m=1.0, cells=8) -> Path:
    """A closed box (OBJ) whose top face is a cells x cells grid of triangles."""
    h, n = side_m / 2, cells
    g = np.linspace(-h, h, n + 1)
    top = [(x, height_m, z) for z in g for x in g]
    V = top + [(-h, 0, -h), (h, 0, -h), (h, 0, h), (-h, 0, h)]
    F = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            F += [(a, a + n + 1, a + 1), (a + 1, a + n + 1, a + n + 2)]  # +Y outward
    k = (n + 1) ** 2
    c = {"00": 0, "n0": n, "nn": k - 1, "0n": k - n - 1}   # top corners
    b = {"00": k, "n0": k + 1, "nn": k + 2, "0n": k + 3}   # bottom corners
    F += [(b["00"], b["n0"], b["nn"]), (b["00"], b["nn"], b["0n"])]  # bottom, -Y
    # Sides: each top edge row of the grid fanned to the two bottom corners below it.
    edges = [(list(range(n + 1)), "00", "n0"),                                  # z = -h
             ([i * (n + 1) + n for i in range(n + 1)], "n0", "nn"),             # x = +h
             ([k - 1 - i for i in range(n + 1)], "nn", "0n"),                   # z = +h
             ([(n - i) * (n + 1) for i in range(n + 1)], "0n", "00")]           # x = -h
    for ring, b0, b1 in edges:
        for t in range(n):
            F.append((ring[t], b[b0], ring[t + 1]))
        F.append((b[b0], b[b1], ring[-1]))
    V = np.asarray(V, float)
    F = np.asarray(F)
    # Orient every face outward (the box is convex): flip those whose normal points inward.
    cen = V[F].mean(axis=1) - (0, height_m / 2, 0)
    nrm = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    inward = np.einsum("ij,ij->i", nrm, cen) < 0
    F[inward] = F[inward][:, ::-1]
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in V]
    lines += [f"f {a + 1} {b_ + 1} {c_ + 1}" for a, b_, c_ in F]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_pressure_of_a_sheet_at_rest_is_its_weight(tmp_path):
    """A 0.2 m silk square at rest on a flat top: the body carries the weight (sum of the
    contact forces = M g within the bound the rest criterion gives), the pressure integrates
    to the normal force exactly, and the pressure at top vertices well inside the sheet is
    rho g (the independent reference), within 1 %: a node's force goes to the vertices of
    its triangle by barycentric weights, which reproduces a uniform load exactly when the
    nodes sample each body triangle evenly (here 2.5 cm cloth spacing on a 5 cm body grid,
    aligned); what is left is the rest residual (max_relative_force ~ 0.4 %) and the
    barrier's sag. Measured: 0.7465-0.7469 Pa against rho g = 0.7453 Pa (0.2 %)."""
    body = load_body(flat_top_body(tmp_path / "box.obj"), units="m")
    assert body.report.oriented and body.report.watertight
    silk = fabrics.get("silk")
    mesh = _core.make_rectangle(0.2, 0.2, 9, 9)
    top = float(body.vertices[:, 1].max())
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, top + 0.0012)
    ob = obstacles.mesh_body(body)
    res = run(DrapeScene("flat", silk, mesh, x0, [ob]), time_s=0.3, to_rest=True,
              rest_limit_s=5.0, progress=False, render=False)
    assert res.metrics["at_rest"], res.metrics
    r = res.final
    x, v = np.asarray(r.drape.x), np.asarray(r.drape.v)
    pm = pressure_from_run(r, ob.shape.tree)
    m = np.asarray(r.model.masses_kg)
    g = 9.80665
    W = m.sum() * g
    assert W == pytest.approx(silk.rho * 0.04 * g, rel=1e-9)  # lumped masses: rho x area
    # Bound from the rest criterion (see py/shawl.py finish()): |sum F_i| <= r sum(m g + |c|).
    rel = r.drape.max_relative_force()
    bound = rel * (W + pm.contact_force_abs_sum_N) + r.options.alpha_1_s * np.linalg.norm(m @ v.reshape(-1, 3))
    assert np.linalg.norm(pm.contact_force_N - (0, W, 0)) <= bound
    assert bound < 0.05 * W  # the bound is tight enough to mean something
    assert pm.integral_pressure_N == pytest.approx(pm.total_normal_force_N, rel=1e-12)
    # On a flat top the normal is +Y and friction vanishes at rest: pressure carries it all.
    assert pm.normal_force_vector_N[1] == pytest.approx(W, rel=0.05)
    V = np.asarray(ob.shape.tree.V)
    inner = (np.abs(V[:, 0]) < 0.06) & (np.abs(V[:, 2]) < 0.06) & (V[:, 1] > top - 1e-9)
    assert inner.sum() == 9
    rho_g = W / 0.04
    np.testing.assert_allclose(pm.pressure_Pa[inner], rho_g, rtol=0.01)
    # Off the sheet (the top's border ring and the sides) there is no pressure.
    outside = (np.abs(V[:, 0]) > 0.16) | (np.abs(V[:, 2]) > 0.16) | (V[:, 1] < top - 1e-9)
    assert np.all(pm.pressure_Pa[outside] == 0.0)
    # The file round-trips.
    write_pressure_ply(tmp_path / "p.ply", V, np.asarray(ob.shape.tree.F), pm)
    V2, F2, props = read_pressure_ply(tmp_path / "p.ply")
    np.testing.assert_array_equal(props["pressure_Pa"], pm.pressure_Pa)


@pytest.mark.parametrize("value, size, kind", [
    ("38", 38, "body"), ("size-38", 38, "body"), ("body-42", 42, "body"),
    ("dress-form-38", 38, "dress-form"), ("Dress-Form-34", 34, "dress-form"), (" 46 ", 46, "body"),
])
def test_mannequin_names(value, size, kind):
    c = parse_mannequin(value)
    assert (c.size, c.kind, c.path) == (size, kind, None)


def test_mannequin_path(tmp_path):
    p = flat_top_body(tmp_path / "box.obj")
    c = parse_mannequin(str(p))
    assert c.path == p and c.size is None
    b = mannequin_from(str(p))
    assert b.name == "box" and len(b.faces) > 0


@pytest.mark.parametrize("value, message", [
    ("37", "--mannequin = '37': size 37 is not in the library"),
    ("size-50", "--mannequin = 'size-50': size 50"),
    ("dress-form-", "--mannequin = 'dress-form-': neither a library mannequin nor an existing"),
    ("no/such/body.obj", "--mannequin = 'no/such/body.obj': neither"),
    ("", "--mannequin = '': neither"),
])
def test_mannequin_errors_name_the_value(value, message):
    with pytest.raises(InvalidInputError) as e:
        parse_mannequin(value)
    assert message in str(e.value)
    assert "34, 36, 38, 40, 42, 44, 46" in str(e.value)  # the rule lists the sizes


def test_shawl_bad_mannequin_is_one_clear_line(tmp_path):
    r = shawl("--mannequin", "size-99", "--nodes", "5", "--quiet", "--out", str(tmp_path / "x"))
    assert r.returncode == 2
    assert r.stderr.startswith("error: --mannequin = 'size-99'"), r.stderr
    assert not (tmp_path / "x" / "metrics.json").exists()
    r = shawl("--mannequin", str(tmp_path / "missing.obj"), "--nodes", "5", "--quiet")
    assert r.returncode == 2 and "missing.obj" in r.stderr and "neither" in r.stderr


@pytest.mark.nightly
def test_default_shawl_to_rest(tmp_path):
    """The default shawl (silk, 21 x 21, size 38 body) to rest. Measured 2026-12-18 with the
    damped body-edge pairs (another job on the other core): at rest at 3.5 s simulated,
    5,430 steps, 349 s wall, 0 body/cloth crossings, contact force 1.000004 x the weight,
    pressure 0.957 x the weight. Measured on the 2-core
    machine (2026-12-14, settling with the per-node error norm, another run on the other
    core): at rest at 4.68 s simulated (settling from 2 s), 8,246 steps, 406 s wall;
    max_penetration_m 0, self_intersections 0; contact force 0.99997 x the weight (residual
    3.0e-4 N against the rest bound 0.060 N); the pressure's vertical resultant 0.988 x the
    weight. With the RMS error norm in the settling phase this shawl (after the solver
    changes of 2026-12-13 night) was still moving at 3.6 cm/s RMS after 20 s: a corner node
    kicked by the integrator (docs/engine.md, "At rest"). Earlier (2026-12-13, RMS norm):
    at rest at 6.18 s simulated (settling from 2 s), 11,710 steps, 613 s wall (527 s CPU);
    max_penetration_m 0, self_intersections 0; contact force 1.0001 x the weight (residual
    1.8e-4 N against the rest bound 0.058 N); the pressure's vertical resultant 1.033 x the
    weight (friction takes the difference). Before body-vertex contact: 4.18 s, 3,397
    steps, 157 s wall, pressure 0.9993 x the weight."""
    out = tmp_path / "d"
    r = shawl("--out", str(out), "--quiet", "--no-render", timeout=3600)
    assert r.returncode == 0, r.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["at_rest"] and m["max_penetration_m"] == 0.0 and m["self_intersections"] == 0
    # Exact body/cloth triangle intersections: 21 at 2 s and 22 at rest before the body-edge
    # pairs (body_edge_contact.hpp), 0 with them at 2 s (measured 2026-12-18).
    assert m["body_cloth_crossings"] == 0
    fb = m["force_balance"]
    assert fb["residual_N"] <= fb["bound_at_rest_N"]
    assert fb["vertical_contact_over_weight"] == pytest.approx(1.0, abs=0.05)
    assert 0 < fb["vertical_pressure_over_weight"] <= 1.05  # friction carries the rest
    check_pressure_file(out, m)
