"""Joint tree and constant bone offsets."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import mocaptutor as mt
from mocaptutor.errors import DataError
from mocaptutor.io.c3d import read_c3d
from mocaptutor.skeleton import Joint, bone_offsets, bone_vectors, build_tree, offsets_report

ROOT = Path(__file__).resolve().parents[1]
LEG = ROOT / "data" / "scripts" / "chapter_leg.mcs"
WALK = ROOT / "data" / "synthetic" / "walk.c3d"


def test_tree_order_and_errors():
    J = Joint
    tree = build_tree([J("a", None, "ZXY"), J("b", "a", "XYZ"), J("c", "b"), J("d", "a")])
    assert [j.name for j in tree] == ["a", "b", "c", "d"]
    assert tree[0].children == ["b", "d"] and tree[2].sequence == "ZXY"
    with pytest.raises(DataError, match="no joints"):
        build_tree([])
    with pytest.raises(DataError, match="exactly one root"):
        build_tree([J("a"), J("b")])
    with pytest.raises(DataError, match="not a joint"):
        build_tree([J("a"), J("b", "x")])
    with pytest.raises(DataError, match="twice"):
        build_tree([J("a"), J("a")])
    with pytest.raises(DataError, match="not connected"):
        build_tree([J("a"), J("b", "c"), J("c", "b")])


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 20), st.integers(0, 2**31))
def test_bone_vectors_invert_the_placement(F, seed):
    rng = np.random.default_rng(seed)
    R = Rotation.random(F, random_state=seed).as_matrix()
    p = rng.normal(size=(F, 3)) * 100
    off = rng.normal(size=3) * 10
    child = p + np.einsum("fij,j->fi", R, off)
    np.testing.assert_allclose(bone_vectors(p, R, child), np.tile(off, (F, 1)), atol=1e-9)


def test_pass2_bones_are_constant_with_the_script_lengths():
    result = mt.run(mt.load_script(LEG), read_c3d(WALK))
    bones = bone_offsets(result)
    assert list(bones) == ["rhips", "rknee", "rankle", "lhips", "lknee", "lankle"]
    np.testing.assert_allclose(bones["rknee"].offset, [0, -15, 0], atol=1e-9)
    np.testing.assert_allclose(bones["rankle"].offset, [0, -14, 0], atol=1e-9)
    np.testing.assert_allclose(bones["rhips"].offset, [6, 0, 0], atol=1e-9)
    assert all(b.is_constant(1e-9) for b in bones.values())
    text = offsets_report(bones, "in")
    assert "rhips->rknee" in text and "15.0000" in text and len(text.splitlines()) == 7


def test_pass1_bones_are_reported_as_stretching():
    result = mt.run(mt.load_script(LEG), read_c3d(WALK), passes="1")
    bones = bone_offsets(result)
    assert max(b.max_deviation for b in bones.values()) > 0.01
    assert not all(b.is_constant(1e-6) for b in bones.values())
