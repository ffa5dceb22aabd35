"""fabricdrape.mannequins.posable: the size-38 mannequin as a posable multibody.

The segment poses are read from Simbody (PosableMannequin.meshes_at, Run.obstacle_meshes);
the expected positions are computed here independently with numpy rotation matrices.
"""

import math

import numpy as np
import pytest

from fabricdrape import _core, fabrics, mannequins
from fabricdrape.drape import DrapeScene, run
from fabricdrape.errors import InvalidInputError
from fabricdrape.mannequins.posable import SEGMENTS


def _rz(deg):
    a = math.radians(deg)
    return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])


@pytest.fixture(scope="module")
def rest():
    return mannequins.posable(mannequins.get(38))


def test_segments_are_closed_meshes_of_the_body(rest):
    body = rest.body
    print(f"posable size 38: built in {rest.build_s:.1f} s, triangles {rest.params['triangles']}")
    assert rest.segments == SEGMENTS
    assert all(s.solid for s in rest.shapes)  # signed distance: closed, oriented
    assert all(n > 300 for n in rest.params["triangles"].values())
    # At rest each arm segment covers the body's vertices of that part: every body vertex
    # labelled forearm_l / upper_arm_l lies within 4 mm of the segment's surface or inside
    # it (its own blend with the torso is 6 mm wide), in the body frame.
    V0 = rest.meshes_at(0.0)
    for name in ("upper_arm_l", "forearm_l", "upper_arm_r", "forearm_r"):
        k = SEGMENTS.index(name)
        P = body.vertices[body.parts == body.part_names.index(name)]
        shape = _core.MeshShape(*V0[k])
        d = np.array([shape.distance_m(p) for p in P[::7]])
        assert d.max() < 4e-3, (name, d.max())
    # The root is the body without its arms: its top is the head's top.
    assert abs(V0[0][0][:, 1].max() - body.vertices[:, 1].max()) < 3e-3


def test_set_arm_angles_moves_the_segments_by_forward_kinematics(rest):
    pm = rest.posed(pose_deg={"shoulder_l": (0, 0, 40), "elbow_l": (0, 0, 30)})
    V0, V = rest.meshes_at(0.0), pm.meshes_at(0.0)
    S, E = rest.body.joints_m["shoulder_l"], rest.body.joints_m["elbow_l"]
    ua, fa = SEGMENTS.index("upper_arm_l"), SEGMENTS.index("forearm_l")
    # upper arm: rotated by 40 deg about the shoulder (z = forward axis)
    want = (V0[ua][0] - S) @ _rz(40).T + S
    assert np.abs(V[ua][0] - want).max() < 1e-9
    # forearm: 30 deg about the elbow, then 40 deg about the shoulder
    want = ((V0[fa][0] - E) @ _rz(30).T + (E - S)) @ _rz(40).T + S
    assert np.abs(V[fa][0] - want).max() < 1e-9
    # the rest does not move; the left hand went up (rz > 0 raises the left arm)
    for k in (0, SEGMENTS.index("upper_arm_r"), SEGMENTS.index("forearm_r")):
        assert np.abs(V[k][0] - V0[k][0]).max() < 1e-12
    assert V[fa][0][:, 1].min() > V0[fa][0][:, 1].min() + 0.2


def test_prescribed_motion_over_time(rest):
    pm = rest.posed(motion=[(0.2, {"shoulder_r": (0, 0, 0)}), (0.6, {"shoulder_r": (0, 0, -60)})])
    assert pm.moving and not rest.moving
    V0 = rest.meshes_at(0.0)
    S = rest.body.joints_m["shoulder_r"]
    k = SEGMENTS.index("upper_arm_r")
    for t, deg in ((0.1, 0.0), (0.4, -30.0), (2.0, -60.0)):  # smoothstep: half-way at t = 0.4
        want = (V0[k][0] - S) @ _rz(deg).T + S
        assert np.abs(pm.meshes_at(t)[k][0] - want).max() < 1e-9, t


def test_invalid_joint_names_and_angles_are_named(rest):
    with pytest.raises(InvalidInputError) as e:
        rest.posed(pose_deg={"knee_l": (0, 0, 10), "elbow_l": (0, float("nan"), 0)})
    msg = str(e.value)
    assert "'knee_l' is unknown" in msg and "shoulder_l, elbow_l" in msg, msg
    assert "'elbow_l'" in msg and "3 finite angles in degrees" in msg, msg
    with pytest.raises(InvalidInputError, match="times must increase strictly"):
        rest.posed(motion=[(0.5, {"elbow_r": (0, 0, 10)}), (0.5, {"elbow_r": (0, 0, 20)})])
    with pytest.raises(InvalidInputError, match="must be 3 finite angles"):
        rest.posed(pose_deg={"elbow_r": 10})
    with pytest.raises(InvalidInputError, match="generated whole body"):
        mannequins.posable(mannequins.get(38, kind="dress-form"))


def test_cloth_on_a_moving_arm(rest, tmp_path):
    # Left upper arm horizontal (37 + 53 deg from vertical), forearm straight on; a 6 cm,
    # 7 x 7 node patch starts 5 mm above the forearm's top, settles for 0.3 s, then the
    # shoulder raises the arm 10 deg more over 0.4 s. The patch rides up with it.
    pose = {"shoulder_l": (0, 0, 53), "elbow_l": (0, 0, -8)}
    pm = rest.posed(pose_deg=pose, motion=[(0.3, {"shoulder_l": (0, 0, 53)}),
                                           (0.7, {"shoulder_l": (0, 0, 63)})])
    fa = SEGMENTS.index("forearm_l")
    placed = rest.posed(pose_deg=pose).meshes_at(0.0)
    Vf = placed[fa][0]
    x_mid = float(np.median(Vf[:, 0]))
    near = Vf[np.abs(Vf[:, 0] - x_mid) < 0.01]
    top = near[np.argmax(near[:, 1])]
    # start 5 mm above the highest body point under the patch's footprint
    allV = np.vstack([V for V, _ in placed])
    under = allV[(np.abs(allV[:, 0] - top[0]) < 0.04) & (np.abs(allV[:, 2] - top[2]) < 0.04)]
    mesh = _core.make_rectangle(0.06, 0.06, 7, 7)
    x0 = np.asarray(_core.horizontal_sheet(mesh.pattern_uv_m, under[:, 1].max() + 0.005)) + [top[0], 0, top[2]]
    scene = DrapeScene("arm", fabrics.get("cotton-rayon"), mesh, x0, [pm])
    res = run(scene, time_s=0.8, out_dir=tmp_path, progress=False, render=True)
    m = res.metrics
    print(f"moving arm: {m['steps']} steps, {m['wall_time_s']:.2f} s wall, "
          f"max penetration {m['max_penetration_m']:.3g} m")
    assert m["status"] == "ok" and m["max_penetration_m"] == 0.0
    # The arm turned 10 deg about the shoulder: the patch's point rose by about
    # |x_mid - x_shoulder| sin(10 deg): its mean height must have risen by at least 60 % of
    # that, and it must still sit on the raised forearm.
    S = rest.body.joints_m["shoulder_l"]
    rise = (x_mid - S[0]) * math.sin(math.radians(10))
    assert res.V[:, 1].mean() - x0[:, 1].mean() > 0.6 * rise
    # Still on the forearm: some node lies within the contact reach (offset + dhat) of the
    # forearm at its final pose. (Where on the sloped arm the patch ends depends on how it
    # slid, so heights are not compared.)
    Vf_end, Ff_end = pm.meshes_at(0.8)[fa]
    forearm = _core.MeshShape(np.asarray(Vf_end, float), np.asarray(Ff_end, np.int32))
    cp = res.final.model.contact_parameters
    reach = cp.thickness_m + cp.dhat_m
    closest = min(forearm.distance_m(p) for p in res.V)
    assert 0.0 < closest < reach, (closest, reach)
    assert (tmp_path / "final.png").is_file() and (tmp_path / "metrics.json").is_file()
