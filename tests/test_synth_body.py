"""Skeleton and forward kinematics of the synthetic performer."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from mocaptutor.synth.body import DEFAULT_DIMENSIONS, Body, Pose, forward_kinematics, local_angles


def test_default_dimensions_are_the_chapters():
    b = Body.default()
    assert b.joint("rhips").offset == (6.0, 0.0, 0.0)
    assert b.joint("lhips").offset == (-6.0, 0.0, 0.0)
    assert b.joint("rknee").offset == (0.0, -15.0, 0.0)
    assert b.joint("rankle").offset == (0.0, -14.0, 0.0)
    assert b.joint("rtoe").offset[2] < 0  # feet along -z


def test_parents_come_first():
    b = Body.default()
    seen = set()
    for j in b.joints:
        assert j.parent is None or j.parent in seen
        seen.add(j.name)
    assert [j.name for j in b.joints if j.parent is None] == ["root"]


def test_unknown_dimension_is_refused():
    with pytest.raises(ValueError, match="unknown body dimension"):
        Body.default(tibia=3)
    with pytest.raises(KeyError, match="no joint"):
        Body.default().joint("rtail")


def test_frankenstein_pose_every_frame_is_the_root_frame():
    b = Body.default()
    pos, ori = forward_kinematics(b, Pose(np.array([[0.0, 32.0, 0.0]]), {}))
    for name in b.names:
        np.testing.assert_allclose(ori[name][0], np.eye(3))
    # limbs along -Y, hips and shoulders along X
    np.testing.assert_allclose(pos["rankle"][0], [6, 3, 0])
    np.testing.assert_allclose(pos["lknee"][0], [-6, 17, 0])
    np.testing.assert_allclose(pos["rfinger"][0] - pos["rshoulder"][0], [0, -25, 0])
    np.testing.assert_allclose(pos["ltoe"][0] - pos["lankle"][0], [0, 0, -6])


def test_positive_knee_flexion_is_negative_x_and_moves_the_foot_back():
    b = Body.default()
    pose = Pose(np.zeros((1, 3)), {"rknee": np.array([[0.0, -30.0, 0.0]])})
    pos, _ = forward_kinematics(b, pose)
    d = pos["rankle"][0] - pos["rknee"][0]
    assert d[2] > 0  # +Z is backwards
    np.testing.assert_allclose(d, [0, -14 * np.cos(np.radians(30)), 14 * np.sin(np.radians(30))], atol=1e-12)


def test_hip_flexion_positive_x_moves_the_knee_forward():
    pos, _ = forward_kinematics(Body.default(), Pose(np.zeros((1, 3)), {"rhips": np.array([[0.0, 20.0, 0.0]])}))
    assert (pos["rknee"] - pos["rhips"])[0, 2] < 0


def test_end_effectors_cannot_rotate():
    with pytest.raises(ValueError, match="end effector"):
        forward_kinematics(Body.default(), Pose(np.zeros((1, 3)), {"rtoe": np.ones((1, 3))}))
    with pytest.raises(KeyError):
        forward_kinematics(Body.default(), Pose(np.zeros((1, 3)), {"tail": np.ones((1, 3))}))


angles3 = st.tuples(st.floats(-170, 170), st.floats(-85, 85), st.floats(-170, 170))


@settings(max_examples=40, deadline=None)
@given(st.dictionaries(st.sampled_from(Body.default().moving), angles3, max_size=8),
       st.tuples(*[st.floats(-50, 50)] * 3),
       st.floats(5, 30))
def test_fk_frames_orthonormal_bones_constant_and_angles_recovered(ang, root, thigh):
    b = Body.default(thigh=thigh)
    F = 3
    angles = {k: np.array([v, np.multiply(v, 0.5), np.multiply(v, -0.3)]) for k, v in ang.items()}
    pos, ori = forward_kinematics(b, Pose(np.tile(root, (F, 1)), angles))
    for j in b.joints:
        R = ori[j.name]
        np.testing.assert_allclose(R @ np.swapaxes(R, 1, 2), np.broadcast_to(np.eye(3), (F, 3, 3)), atol=1e-12)
        np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
        if j.parent:
            L = np.linalg.norm(pos[j.name] - pos[j.parent], axis=1)
            np.testing.assert_allclose(L, np.linalg.norm(j.offset), atol=1e-9)
            # child = parent + R_parent @ offset, R_child = R_parent @ R_local
            np.testing.assert_allclose(pos[j.name], pos[j.parent] + ori[j.parent] @ np.array(j.offset), atol=1e-9)
    back = local_angles(b, ori)
    for name, a in angles.items():
        Ra = Rotation.from_euler("ZXY", a, degrees=True).as_matrix()
        Rb = Rotation.from_euler("ZXY", back[name], degrees=True).as_matrix()
        np.testing.assert_allclose(Ra, Rb, atol=1e-9)


def test_other_sequences():
    b = Body.default().with_sequences({"rknee": "XZY"})
    assert b.joint("rknee").sequence == "XZY"
    assert b.joint("lknee").sequence == "ZXY"
    assert set(DEFAULT_DIMENSIONS) == set(b.dimensions)
