"""Parametric mannequins: girths, mesh quality, arm clearance, library files, bad input.

Tolerances: re-measured tape girths within 1 cm of the asked ones (the generator calibrates
to 0.2 mm on the implicit surface; the mesh adds chord and rounding error), height within
0.5 cm. The girth is measured independently of the generator: sections of the mesh, convex
hull perimeter (measure.py), not the generator's ray casting.
"""

import json
import time

import numpy as np
import pytest

from fabricdrape import InvalidInputError, _core, mannequins
from fabricdrape.mannequins import library, measure, measurements

GIRTHS = ("bust_girth", "underbust_girth", "waist_girth", "high_hip_girth", "hip_girth", "neck_girth")
CUSTOM = dict(height=180, bust_girth=100, waist_girth=90, hip_girth=104)


@pytest.fixture(scope="module")
def default_body():
    t0 = time.perf_counter()
    body = mannequins.generate()
    return body, time.perf_counter() - t0


@pytest.fixture(scope="module")
def custom_body():
    return mannequins.generate(**CUSTOM)


@pytest.fixture(scope="module")
def dress_form():
    return mannequins.generate("dress-form", **CUSTOM)


def _check_mesh(body):
    c = _core.check_mesh(body.vertices, body.faces)
    assert c.watertight and c.closed_and_oriented
    assert c.signed_volume > 0
    assert c.connected_components == 1
    assert c.degenerate_faces == 0
    assert c.num_vertices - c.num_edges + c.num_faces == 2  # genus 0 (no spurious handles)
    r = body.report
    assert r.watertight and r.oriented and r.units == "m" and r.units_reason == "generated" and r.up == "Y"


def _check_girths(body, asked, tol_cm=1.0):
    got = mannequins.measure_girths(body)
    for g in GIRTHS:
        assert abs(got[g] - asked[g]) < tol_cm, (g, got[g], asked[g])
    return got


def test_default_size_38(default_body):
    body, seconds = default_body
    m = body.measurements_cm
    assert (m["height"], m["bust_girth"], m["waist_girth"], m["hip_girth"]) == (168, 88, 72, 97)
    assert set(measurements.FIELDS) <= set(m)
    got = _check_girths(body, m)
    assert abs(got["height"] - 168.0) < 0.5
    _check_mesh(body)
    assert seconds < 15.0  # one body in < ~10 s on an unloaded machine


def test_custom_measurements(custom_body):
    for k, v in CUSTOM.items():
        assert custom_body.measurements_cm[k] == v
    got = _check_girths(custom_body, custom_body.measurements_cm)
    assert abs(got["height"] - 180.0) < 0.5
    _check_mesh(custom_body)


def test_frame_parts_joints(default_body):
    body, _ = default_body
    V = body.vertices
    assert abs(V[:, 1].min()) < 1e-6  # feet on the floor
    centre = 0.5 * (V.min(axis=0) + V.max(axis=0))
    assert abs(centre[0]) < 1e-9 and abs(centre[2]) < 1e-9
    assert body.part_names == mannequins.BODY_PARTS
    assert body.parts.shape == (len(V),)
    assert set(np.unique(body.parts)) == set(range(len(body.part_names)))
    j = body.joints_m
    for name in ("neck", "shoulder_l", "shoulder_r", "elbow_l", "elbow_r", "hip_l", "hip_r"):
        assert j[name].shape == (3,)
    assert j["shoulder_l"][0] > 0 > j["shoulder_r"][0]  # left = +x
    assert j["elbow_l"][1] < j["shoulder_l"][1] and j["hip_l"][1] < j["shoulder_l"][1]
    # Facing +Z: the breasts (front) are ahead of the buttocks.
    torso = V[body.parts == 0]
    at_bust = torso[np.abs(torso[:, 1] - body.measurements_cm["bust_height"] / 100) < 0.01]
    z_axis = 0.5 * (at_bust[:, 2].max() + at_bust[:, 2].min())
    assert at_bust[:, 2].max() - z_axis > 0.0
    # A-pose: elbow-to-shoulder direction 30-40 degrees from vertical.
    d = j["elbow_l"] - j["shoulder_l"]
    angle = np.degrees(np.arctan2(abs(d[0]), -d[1]))
    assert 30.0 <= angle <= 40.0


@pytest.mark.parametrize("which", ["default", "custom"])
def test_arms_clear_of_torso(which, default_body, custom_body):
    body = default_body[0] if which == "default" else custom_body
    V, P = body.vertices, body.parts
    names = body.part_names
    arm = np.isin(P, [names.index(n) for n in names if n.startswith(("upper_arm", "forearm"))])
    y_armpit = body.measurements_cm["armpit_height"] / 100
    A = V[arm & (V[:, 1] < y_armpit)]
    T = V[P == names.index("torso")]
    # vertex-to-vertex distance exceeds the surface gap by at most about half an edge
    # (< 1 cm at 1.3 cm edges), so >= 3 cm here means a gap >= 2 cm.
    dmin = min(np.sqrt(((A[i:i + 500, None] - T[None]) ** 2).sum(-1)).min() for i in range(0, len(A), 500))
    assert dmin >= 0.03, dmin


def test_dress_form(dress_form):
    _check_mesh(dress_form)
    _check_girths(dress_form, dress_form.measurements_cm)
    assert dress_form.part_names == mannequins.DRESS_FORM_PARTS
    # no head: the top is the neck stub, a few cm above the neck girth level
    assert dress_form.height_m < dress_form.measurements_cm["neck_height"] / 100 + 0.06
    assert abs(dress_form.vertices[:, 1].min()) < 1e-6


@pytest.mark.parametrize("size", sorted(measurements.SIZE_CHART))
@pytest.mark.parametrize("kind", library.KINDS)
def test_library_file(size, kind):
    body = mannequins.get(size, kind=kind)
    meta = json.loads((library.LIBRARY_DIR / f"{kind}-{size}.json").read_text())
    h, b, w, hip = measurements.SIZE_CHART[size]
    m = meta["measurements_cm"]
    assert (m["height"], m["bust_girth"], m["waist_girth"], m["hip_girth"]) == (h, b, w, hip)
    r = body.report
    assert r.watertight and r.oriented and r.connected_components == 1 and r.degenerate_faces == 0
    assert r.num_faces == meta["num_faces"] <= 40000
    assert (library.LIBRARY_DIR / f"{kind}-{size}.obj").stat().st_size < 2e6
    _check_girths(body, m)
    if kind == "body":
        assert abs(100 * body.height_m - h) < 0.5


def test_library_reads_with_assimp():
    path = library.LIBRARY_DIR / "body-38.obj"
    mesh = _core.read_mesh(str(path))
    c = _core.check_mesh(mesh.V, mesh.F)
    assert c.watertight and c.closed_and_oriented and c.num_faces == mannequins.get(38).report.num_faces


def test_default_size_is_38():
    assert mannequins.get().measurements_cm["bust_girth"] == 88


def test_unknown_measurement_named():
    with pytest.raises(InvalidInputError, match="chest_girth"):
        mannequins.generate(chest_girth=90)


def test_all_violations_at_once():
    with pytest.raises(InvalidInputError) as e:
        mannequins.generate(height=250, waist_girth=160, hip_girth=100, neck_girth=-3)
    msg = str(e.value)
    assert "neck_girth = -3" in msg  # non-positive is reported before the ratio rules
    with pytest.raises(InvalidInputError) as e:
        mannequins.generate(height=250, waist_girth=160, hip_girth=100)
    msg = str(e.value)
    assert "height = 250" in msg and "100..230" in msg
    assert "waist_girth = 160" in msg and "1.5 x hip_girth" in msg


@pytest.mark.parametrize("bad", [dict(bust_girth=0), dict(height=float("nan")), dict(hip_girth="97"),
                                 dict(height=99), dict(underbust_girth=95)])
def test_bad_values_named(bad):
    (name, value), = bad.items()
    with pytest.raises(InvalidInputError, match=name):
        mannequins.generate(**bad)


def test_bad_size_and_kind():
    with pytest.raises(InvalidInputError, match="size = 39"):
        mannequins.get(39)
    with pytest.raises(InvalidInputError, match="kind = 'robot'"):
        mannequins.get(38, kind="robot")
    with pytest.raises(InvalidInputError, match="kind"):
        mannequins.generate("robot")


def test_hull_perimeter_reference():
    # circle of radius 0.1 sampled densely, plus interior points: 2 pi r
    t = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    pts = np.concatenate([0.1 * np.stack([np.cos(t), np.sin(t)], 1), np.random.default_rng(1).uniform(-0.05, 0.05, (50, 2))])
    assert abs(measure.hull_perimeter(pts) - 2 * np.pi * 0.1) < 1e-5
    # a concave "C" shape: the tape bridges it, the hull is the square's perimeter
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]])
    assert abs(measure.hull_perimeter(sq) - 4.0) < 1e-12
