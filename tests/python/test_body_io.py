"""Tests of fabricdrape.load_body: unit and up-axis normalisation, placement, checks, refusals.

The test body is an ellipsoid 1.7 m tall (semi-axes 0.25 x 0.85 x 0.13 m, +Y up in the body
frame), placed off-centre and written in a chosen unit and up axis. Its coordinates are
rounded, in file units, to a power-of-two grid (~1 mm), so that they are exact in float32:
assimp stores coordinates as float, and only with exact inputs does the round trip have to
reproduce the normalised body to 1e-9 relative (it does to ~1e-16).
"""

from __future__ import annotations

import base64
import json
import math
from pathlib import Path

import numpy as np
import pytest

import fabricdrape
from fabricdrape import _core, obstacles
from fabricdrape.geometry import icosphere

SCALE = {"m": 1.0, "dm": 0.1, "cm": 0.01, "mm": 0.001}
SEMI_AXES_M = np.array([0.25, 0.85, 0.13])
OFFSET_M = np.array([0.4, -0.3, 1.1])  # not centred, feet not at 0


def body_frame_mesh():
    """The body in the body frame (m, +Y up, facing +Z), closed and outward-oriented: an
    ellipsoid with a nose (front, +Z) and its upper half sheared towards +X, so that no
    mirror or wrong rotation maps it onto itself (the icosphere alone is symmetric under
    every coordinate reflection)."""
    V, F = icosphere(1.0, 3)
    V[V[:, 2] > 0.8, 2] *= 1.4                  # nose
    upper = V[:, 1] > 0
    V[upper, 0] += 0.3 * V[upper, 1]            # shear of the upper half (det 1)
    return V * SEMI_AXES_M + OFFSET_M, F.astype(np.int32)


def to_file(V_m: np.ndarray, units: str, up: str) -> np.ndarray:
    """Body-frame metres -> file coordinates in `units`, `up` axis, on a float-exact grid."""
    V = V_m.copy()
    if up == "Z":  # inverse of load_body's (x, y, z) -> (x, z, -y)
        V = np.stack([V[:, 0], -V[:, 2], V[:, 1]], axis=1)
    V = V / SCALE[units]
    grid = 2.0 ** round(math.log2(1e-3 / SCALE[units]))
    V = np.round(V / grid) * grid
    assert np.array_equal(V.astype(np.float32).astype(np.float64), V)
    return V


def expected_body(V_file: np.ndarray, units: str, up: str) -> np.ndarray:
    """What load_body must return, computed directly: Y-up, metres, feet at 0, centred."""
    V = V_file.copy()
    if up == "Z":
        V = np.stack([V[:, 0], V[:, 2], -V[:, 1]], axis=1)
    V = V * SCALE[units]
    lo, hi = V.min(axis=0), V.max(axis=0)
    return V - np.array([(lo[0] + hi[0]) / 2, lo[1], (lo[2] + hi[2]) / 2])


def write_gltf(path: Path, meshes: dict) -> None:
    """A minimal glTF 2.0 text file: one node per mesh, float32 positions and uint32 indices
    in one base64 data-URI buffer."""
    blob, views, accessors, gl_meshes, nodes = b"", [], [], [], []
    for name, (V, F) in meshes.items():
        pos = np.asarray(V, np.float32).tobytes()
        idx = np.asarray(F, np.uint32).tobytes()
        for data, target in ((pos, 34962), (idx, 34963)):
            views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data),
                          "target": target})
            blob += data
        accessors.append({"bufferView": len(views) - 2, "componentType": 5126, "count": len(V),
                          "type": "VEC3", "min": np.min(V, 0).tolist(),
                          "max": np.max(V, 0).tolist()})
        accessors.append({"bufferView": len(views) - 1, "componentType": 5125,
                          "count": int(np.size(F)), "type": "SCALAR"})
        gl_meshes.append({"name": name, "primitives": [{
            "attributes": {"POSITION": len(accessors) - 2}, "indices": len(accessors) - 1,
            "mode": 4}]})
        nodes.append({"name": name, "mesh": len(gl_meshes) - 1})
    doc = {"asset": {"version": "2.0"}, "scene": 0,
           "scenes": [{"nodes": list(range(len(nodes)))}], "nodes": nodes,
           "meshes": gl_meshes, "accessors": accessors, "bufferViews": views,
           "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64,"
                        + base64.b64encode(blob).decode()}]}
    path.write_text(json.dumps(doc))


def sorted_rows(V: np.ndarray) -> np.ndarray:
    return V[np.lexsort((V[:, 2], V[:, 1], V[:, 0]))]


# (file name, units, up axis, pass units/up explicitly?)
CASES = [("body_cm_zup.obj", "cm", "Z", False),
         ("body_mm.stl", "mm", "Y", False),
         ("body_m_zup.ply", "m", "Z", False),
         ("body_m_given.ply", "m", "Z", True),
         ("body_dm.glb", "dm", "Y", False),
         ("body_cm.gltf", "cm", "Y", False),
         ("body_cm_given.gltf", "cm", "Z", True)]


@pytest.mark.parametrize("fname,units,up,given", CASES)
def test_round_trip_is_metres_y_up_feet_at_zero_centred(tmp_path, fname, units, up, given):
    V_m, F = body_frame_mesh()
    V_file = to_file(V_m, units, up)
    path = tmp_path / fname
    if path.suffix == ".gltf":
        # A second mesh in the file (a stand), dropped by mesh_names.
        stand_V, stand_F = icosphere(1.0, 1)
        write_gltf(path, {"body": (V_file, F), "stand": (stand_V + 5000.0, stand_F)})
        body = fabricdrape.load_body(path, mesh_names=["body"],
                                     **({"units": units, "up": up} if given else {}))
    else:
        _core.write_mesh(str(path), V_file, F)
        body = fabricdrape.load_body(path, **({"units": units, "up": up} if given else {}))
    r = body.report
    assert (r.units, r.up) == (units, up)
    if given:
        assert r.units_reason.startswith("given") and r.up_reason == "given"
    else:
        assert "detected" in r.units_reason and "detected" in r.up_reason
        # the reason states the number it used: the height in file units
        height_file = np.ptp(V_file[:, 2] if up == "Z" else V_file[:, 1])
        assert f"{height_file:.6g}" in r.units_reason
    assert r.warnings == ()
    assert (r.num_vertices, r.num_faces) == (len(V_m), len(F))
    assert r.watertight and r.manifold and r.oriented and r.connected_components == 1
    V = body.vertices
    assert V.dtype == np.float64 and body.faces.dtype == np.int32
    assert V[:, 1].min() == 0.0                                   # feet at y = 0
    lo, hi = V.min(axis=0), V.max(axis=0)
    assert abs(lo[0] + hi[0]) <= 1e-12 and abs(lo[2] + hi[2]) <= 1e-12  # centred
    want = expected_body(V_file, units, up)
    want_height = want[:, 1].max()
    assert abs(body.height_m - want_height) <= 1e-9 * want_height
    assert abs(body.height_m - 1.7) <= 2e-3                       # the grid moves it < 1 mm
    # the same point set (vertex order may differ: the reader welds by position)
    assert np.max(np.abs(sorted_rows(V) - sorted_rows(want))) <= 1e-9 * want_height
    # outward orientation kept through rotation and scaling: the enclosed volume is positive
    c = _core.check_mesh(V, body.faces)
    want_volume = _core.check_mesh(*body_frame_mesh()).signed_volume
    assert abs(c.signed_volume - want_volume) <= 1e-3 * want_volume  # the ~1 mm grid
    # Independent of load_body's formulas: the result is the original body-frame mesh
    # (nose at +Z, shear towards +X, +Y up), only translated, to within the file grid.
    lo_m, hi_m = V_m.min(axis=0), V_m.max(axis=0)
    orig = V_m - np.array([(lo_m[0] + hi_m[0]) / 2, lo_m[1], (lo_m[2] + hi_m[2]) / 2])
    grid_m = 2.0 ** round(math.log2(1e-3 / SCALE[units])) * SCALE[units]
    nearest = np.linalg.norm(V[:, None, :] - orig[None, :, :], axis=2).min(axis=1)
    assert nearest.max() <= 2 * grid_m
    assert body.name == path.stem
    assert not V.flags.writeable


def test_bad_inputs_raise_with_the_file_name(tmp_path):
    V_m, F = body_frame_mesh()
    good = tmp_path / "good_body.obj"
    _core.write_mesh(str(good), V_m, F)
    garbage = tmp_path / "garbage_body.xyz"
    garbage.write_bytes(b"\x00\x01 not a mesh " * 20)
    empty = tmp_path / "empty_body.obj"
    empty.write_text("# an OBJ file with no face at all, only comments and a vertex\nv 0 0 0\n"
                     + "# padding so that assimp reads it\n" * 4)
    nan = tmp_path / "nan_body.obj"
    nan.write_text("v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n")
    inf = tmp_path / "inf_body.obj"
    inf.write_text("v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n")
    cases = [(tmp_path / "missing_body.obj", {}, "does not exist"),
             (garbage, {}, "assimp cannot read"),
             (empty, {}, "No meshes remaining"),  # assimp drops the point-only mesh
             (nan, {}, "finite"),
             (inf, {}, "finite"),
             (good, {"units": "inch"}, "units"),
             (good, {"units": "M"}, "units"),
             (good, {"up": "X"}, "up"),
             (good, {"up": 1}, "up"),
             (good, {"mesh_names": [3]}, "mesh_names"),
             (good, {"mesh_names": ["no_such_mesh"]}, "mesh_names")]
    for path, kwargs, phrase in cases:
        with pytest.raises(fabricdrape.InvalidInputError) as info:
            fabricdrape.load_body(path, **kwargs)
        msg = str(info.value)
        assert path.name in msg, msg
        assert phrase in msg, msg


def test_a_mesh_with_a_hole_reports_boundary_edges_and_warns(tmp_path):
    V, F = body_frame_mesh()
    keep = V[F].mean(axis=1)[:, 1] > OFFSET_M[1] - 0.8  # cut off the soles: a hole
    path = tmp_path / "open_body.ply"
    _core.write_mesh(str(path), V, F[keep])
    body = fabricdrape.load_body(path)
    r = body.report
    assert r.boundary_edges > 0 and not r.watertight and not r.oriented
    assert any("not watertight" in w and str(r.boundary_edges) in w for w in r.warnings), r.warnings
    # as an obstacle it is a shell
    ob = obstacles.mesh_body(body, band_m=1e-3)
    assert ob.params["contact"] == "shell" and ob.shape.band_m == 1e-3


def test_an_inside_out_mesh_is_flipped_with_a_warning(tmp_path):
    V, F = body_frame_mesh()
    path = tmp_path / "inside_out_body.obj"
    _core.write_mesh(str(path), V, F[:, ::-1].copy())
    body = fabricdrape.load_body(path)
    r = body.report
    assert any("inside-out" in w for w in r.warnings), r.warnings
    assert r.oriented
    assert _core.check_mesh(body.vertices, body.faces).signed_volume > 0


def test_degenerate_faces_and_unusual_sizes_warn(tmp_path):
    V, F = body_frame_mesh()
    # a zero-area face on the midpoint of an existing edge (also opens a T-junction)
    V2 = np.vstack([V, 0.5 * (V[F[0, 0]] + V[F[0, 1]])])
    F2 = np.vstack([F, [[F[0, 0], F[0, 1], len(V)]]]).astype(np.int32)
    path = tmp_path / "degenerate_body.ply"
    _core.write_mesh(str(path), V2, F2)
    r = fabricdrape.load_body(path).report
    assert r.degenerate_faces == 1
    assert any(w.startswith("degenerate: 1 ") for w in r.warnings), r.warnings
    # tiny: a 1.7 m body read as mm; huge: a 6.8 m one (units given)
    path = tmp_path / "size_body.ply"
    _core.write_mesh(str(path), V, F)
    tiny = fabricdrape.load_body(path, units="mm").report
    assert any(w.startswith("tiny body") for w in tiny.warnings), tiny.warnings
    normal = fabricdrape.load_body(tmp_path / "size_body.ply", units="m")
    assert not normal.report.warnings
    _core.write_mesh(str(path), V * 4, F)
    huge = fabricdrape.load_body(path, units="m").report
    assert any(w.startswith("huge body") for w in huge.warnings), huge.warnings
    # units that cannot be recognised: assumed m, with the height in the reason
    _core.write_mesh(str(path), V * 0.2, F)
    r = fabricdrape.load_body(path).report
    assert r.units == "m" and "0.34" in r.units_reason and "assumed m" in r.units_reason
    assert any("units not given" in w for w in r.warnings), r.warnings
