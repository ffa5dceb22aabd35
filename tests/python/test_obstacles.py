"""Tests of fabricdrape.obstacles for bodies: a drape on a triangle-mesh body.

A 9 x 9 cloth (0.3 m square) falls from 1 cm above a sphere of radius 0.1 m given as a mesh
body (icosphere of 5,120 faces, written to OBJ and read back with load_body) for 0.3 s. The
contact uses the body's triangles (MeshShape). It must never penetrate, and the centre node
must rest on the top: above it by the contact offset plus a fraction of the barrier support,
d in (t, t + dhat], within the mesh's chordal error.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

import fabricdrape
from fabricdrape import _core, fabrics, obstacles
from fabricdrape.body import Body
from fabricdrape.drape import DrapeScene, EngineOptions, Run, run
from fabricdrape.geometry import icosphere


def test_mesh_body_obstacle_holds_the_body_mesh(tmp_path):
    V, F = icosphere(0.1, 2)
    path = tmp_path / "ball.obj"
    _core.write_mesh(str(path), V, F)
    body = fabricdrape.load_body(path, units="m")
    ob = obstacles.mesh_body(body, center_m=(0.0, 0.5, 0.0))
    assert ob.kind == "mesh" and ob.params["contact"] == "signed distance"
    assert ob.params["band_m"] == 0.0 and ob.params["warnings"] == []
    np.testing.assert_array_equal(ob.mesh[0], body.vertices + [0.0, 0.5, 0.0])
    np.testing.assert_array_equal(ob.mesh[1], body.faces)
    # the posed shape: 1 cm above the top of the (placed) body
    top = np.array([0.0, 0.5 + body.vertices[:, 1].max() + 0.01, 0.0])
    assert abs(_core.PosedObstacle(ob.shape, ob.pose).distance_m(top) - 0.01) < 1e-12
    with pytest.raises(fabricdrape.InvalidInputError, match="band_m"):
        obstacles.mesh_body(body, band_m=-1.0)
    with pytest.raises(fabricdrape.InvalidInputError, match="Body"):
        obstacles.mesh_body((V, F))


def test_cloth_drops_onto_a_mesh_sphere_body_and_rests_on_top(tmp_path):
    r = 0.1
    V, F = icosphere(r, 4)
    path = tmp_path / "sphere_body.obj"
    _core.write_mesh(str(path), V, F)
    body = fabricdrape.load_body(path, units="m")
    assert isinstance(body, Body) and body.report.oriented
    ob = obstacles.mesh_body(body)
    top_y = float(body.vertices[:, 1].max())           # a vertex of the icosphere: (0, r, 0)
    assert abs(top_y - 2 * r) < 1e-6
    mesh = _core.make_rectangle(0.3, 0.3, 9, 9, 0.0)
    x0 = np.asarray(_core.horizontal_sheet(mesh.pattern_uv_m, top_y + 0.01))
    centre = int(np.argmin(np.linalg.norm(x0[:, [0, 2]], axis=1)))
    assert np.linalg.norm(x0[centre, [0, 2]]) < 1e-12
    scene = DrapeScene("mesh-sphere", fabrics.get("cotton"), mesh, x0, [ob])
    offset = Run(scene).model.contact_parameters.thickness_m  # the contact offset t
    dhat = Run(scene).model.contact_parameters.dhat_m
    t0 = time.perf_counter()
    res = run(scene, time_s=0.3, progress=False, render=False)
    wall = time.perf_counter() - t0
    m = res.metrics
    print(f"\n[ measured ] 9x9 cloth on a 5120-face mesh sphere, 0.3 s simulated: wall {wall:.2f} s, "
          f"steps {m['steps']}, centre height above the top {1e3 * (res.V[centre, 1] - top_y):.3f} mm, "
          f"rms speed {m['rms_speed_m_s']:.3g} m/s")
    assert m["status"] == "ok"
    assert m["max_penetration_m"] == 0.0
    # Resting on the top. With body-vertex contact (the default) the flat triangles around the
    # centre must clear the sphere's vertices under their interiors, so the centre node sits
    # up to the depth of the longest edge's chord, L^2 / (8 r), above its node barrier:
    # phi - t in (0, dhat + L^2 / (8 r)] (t = contact offset; L = the 0.053 m diagonal,
    # 3.5 mm).
    longest_edge = np.hypot(0.3 / 8, 0.3 / 8)
    sag = longest_edge**2 / (8 * r)
    posed = _core.PosedObstacle(ob.shape, ob.pose)
    gap = posed.distance_m(res.V[centre]) - offset
    print(f"[ measured ] centre node gap {1e3 * gap:.3f} mm (bound {1e3 * (dhat + sag):.3f} mm)")
    assert 0.0 < gap <= dhat + sag, gap
    assert res.V[centre, 1] - top_y < offset + dhat + sag + 1e-4
    # it wrapped: the corners hang well below the top
    assert res.V[:, 1].min() < top_y - 0.03
    assert wall < 60.0


def test_body_vertex_contact_option_reaches_the_model(tmp_path):
    """EngineOptions.body_vertex_contact switches the mesh-body vertex barrier on: a spike's
    apex 0.25 mm (half the vertex barrier's support) beyond the contact offset under the
    interior of a coarse cloth triangle, with every cloth node far from the body, gives a
    positive contact energy with the option and exactly 0 without it."""
    h = 0.05
    V = np.array([[-0.02, 0, -0.02], [0.02, 0, -0.02], [0.02, 0, 0.02], [-0.02, 0, 0.02],
                  [0.0, h, 0.0]])
    F = np.array([[0, 1, 2], [0, 2, 3], [0, 4, 1], [1, 4, 2], [2, 4, 3], [3, 4, 0]])
    path = tmp_path / "spike.obj"
    _core.write_mesh(str(path), V, F)
    body = fabricdrape.load_body(path, units="m")
    centre = np.array([-0.15, 0.0, -0.02])  # under a triangle's interior, >= 2 cm from its edges
    ob = obstacles.mesh_body(body, center_m=tuple(centre))
    apex = body.vertices[np.argmax(body.vertices[:, 1])] + centre
    mesh = _core.make_rectangle(0.4, 0.4, 3, 3, 0.0)
    energies = {}
    for on in (False, True):
        start = np.asarray(_core.horizontal_sheet(mesh.pattern_uv_m, apex[1] + 0.1))
        r = Run(DrapeScene("spike", fabrics.get("cotton"), mesh, start, [ob]),
                EngineOptions(body_vertex_contact=on, self_collision=False))
        offset = r.model.contact_parameters.thickness_m
        x = np.asarray(_core.horizontal_sheet(mesh.pattern_uv_m, apex[1] + offset + 0.25e-3))
        posed = [_core.PosedObstacle(ob.shape, ob.pose)]
        energies[on] = r.model.energies(x.reshape(-1), posed).contact_J
    assert energies[False] == 0.0
    assert energies[True] > 0.0


def _rim_crossings(V, F, radius_m, y_m, segments=2000):
    """Number of (rim segment, cloth triangle) pairs that intersect (Moller & Trumbore 1997),
    for the rim circle of the given radius at height y_m split into `segments` chords."""
    a = 2 * np.pi * np.arange(segments + 1) / segments
    P = np.stack([radius_m * np.cos(a), np.full_like(a, y_m), radius_m * np.sin(a)], axis=1)
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    e1, e2 = B - A, C - A
    count = 0
    for s in range(segments):
        d = P[s + 1] - P[s]
        h = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, h)
        ok = np.abs(det) > 1e-14
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        sv = P[s] - A
        u = inv * np.einsum("ij,ij->i", sv, h)
        q = np.cross(sv, e1)
        v = inv * (q @ d)
        t = inv * np.einsum("ij,ij->i", e2, q)
        count += int(np.sum(ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= 0) & (t <= 1)))
    return count


@pytest.mark.parametrize("rim_samples", [True, False])
def test_a_table_rim_does_not_cut_through_a_coarse_cloth(rim_samples):
    """A 0.9 m cloth of 25 x 25 nodes (3.75 cm spacing) dropped on a round table top
    (r = 0.3 m, a sharp rim). The node barrier alone lets the rim cut through the cloth's
    triangles between nodes; the rim samples of contact_points.hpp (body-vertex pairs) keep
    it out. Reference: exact intersection of the two rim circles (2,000 chords each) with
    the cloth triangles after 0.6 s. Measured 2026-12-18: 0 crossings with the samples, 24
    without (the control, run with body_vertex_contact=False, shows the check can fail; on
    13 x 13 nodes: 2 against 8, short pokes where a cloth crease lies across the rim,
    which only rim-edge against cloth-edge pairs would exclude)."""
    r, hh, top = 0.3, 0.01, 0.5
    mesh = _core.make_rectangle(0.9, 0.9, 25, 25)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, top + hh + 0.01)
    scene = DrapeScene("table", fabrics.get("cotton"), mesh, x0,
                       [obstacles.cylinder(r, hh, (0.0, top, 0.0))])
    drape_run = Run(scene, EngineOptions(body_vertex_contact=rim_samples))
    for k in range(1, 31):
        drape_run.advance_to(0.02 * k)
    V = np.asarray(drape_run.drape.x).reshape(-1, 3)
    F = np.asarray(mesh.triangles)
    crossings = _rim_crossings(V, F, r, top + hh) + _rim_crossings(V, F, r, top - hh)
    assert drape_run.metrics()["max_penetration_m"] == 0.0
    if rim_samples:
        assert crossings == 0
    else:
        assert crossings > 0


def _ridge_body(tmp_path, half_width_m=0.03, height_m=0.05, half_length_m=0.4):
    """A closed triangular prism lying along z (a knife-edge ridge): 6 vertices, its apex a
    single 0.8 m edge at height height_m, loaded back through load_body."""
    w, h, L = half_width_m, height_m, half_length_m
    V = np.array([[-w, 0, -L], [w, 0, -L], [0, h, -L], [-w, 0, L], [w, 0, L], [0, h, L]], float)
    F = np.array([[0, 2, 1], [3, 4, 5],              # end caps
                  [0, 3, 5], [0, 5, 2],              # -x slope
                  [1, 2, 5], [1, 5, 4],              # +x slope
                  [0, 1, 4], [0, 4, 3]])             # bottom
    # orient outward from the centroid (robust to the hand-written winding)
    c = V.mean(axis=0)
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    flip = np.einsum("ij,ij->i", n, V[F].mean(axis=1) - c) < 0
    F[flip] = F[flip][:, ::-1]
    path = tmp_path / "ridge.obj"
    _core.write_mesh(str(path), V, F)
    return fabricdrape.load_body(path, units="m", up="Y")  # longer than tall: say which is up


@pytest.mark.parametrize("edge_contact", [True, False])
def test_a_knife_edge_ridge_does_not_cut_through_a_coarse_cloth(tmp_path, edge_contact):
    """A 0.4 m cloth of 5 x 5 nodes (10 cm spacing) falls from 1 cm above a prism's ridge
    (one 0.8 m mesh edge, longer than the cloth, between two node columns): no body vertex
    and no cloth node meets the other mesh, so only body-edge against cloth-edge pairs
    (body_edge_contact.hpp) can hold the cloth on the ridge. Reference: the exact
    body/cloth triangle intersection count (CGAL, _core.body_cloth_intersections) after
    0.3 s. With the edge pairs: 0 and no penetration. The control without them must show
    crossings (the ridge cuts the cloth), so the check can fail."""
    body = _ridge_body(tmp_path)
    ob = obstacles.mesh_body(body, center_m=(0.05, 0.0, 0.0))  # apex at x = 0.05
    apex_y = float(body.vertices[:, 1].max())
    mesh = _core.make_rectangle(0.4, 0.4, 5, 5, 0.0)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, apex_y + 0.01)
    scene = DrapeScene("ridge", fabrics.get("cotton"), mesh, x0, [ob, obstacles.floor(0.0)])
    r = Run(scene, EngineOptions(self_collision=False, body_edge_contact=edge_contact))
    for k in range(1, 16):
        r.advance_to(0.02 * k)
    V = np.asarray(r.drape.x).reshape(-1, 3)
    Vb, Fb = ob.mesh
    crossings = len(_core.body_cloth_intersections(np.asarray(Vb, float), np.asarray(Fb, np.int32),
                                                   V, np.asarray(mesh.triangles)))
    m = r.metrics()
    print(f"\n[ measured ] ridge, edge contact {edge_contact}: {crossings} crossing pairs, "
          f"{m['steps']} steps, highest cloth node {V[:, 1].max() - apex_y:+.4f} m above the apex")
    if edge_contact:
        assert m["max_penetration_m"] == 0.0
        assert crossings == 0
        # held on the ridge: the cloth's highest node lies above the apex
        assert V[:, 1].max() > apex_y
    else:
        assert crossings > 0
