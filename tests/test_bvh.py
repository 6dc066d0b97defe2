"""BVH output: read back with independent parsers and forward kinematics written here."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import mocaptutor as mt
from mocaptutor.errors import DataError
from mocaptutor.io.bvh import UP, bvh_motion, write_bvh
from mocaptutor.io.c3d import read_c3d

ROOT = Path(__file__).resolve().parents[1]
LEG = ROOT / "data" / "scripts" / "chapter_leg.mcs"
WALK = ROOT / "data" / "synthetic" / "walk.c3d"
STRAIGHT = ROOT / "data" / "synthetic" / "straight_leg.c3d"


@pytest.fixture(scope="module")
def walk_result():
    return mt.run(mt.load_script(LEG), read_c3d(WALK))


def parse_bvh(path):
    """Hierarchy and motion with the `bvh` package's tokenizer, FK done here.

    Returns name -> (F, 3) joint positions.
    """
    from bvh import Bvh

    mocap = Bvh(Path(path).read_text())
    names = mocap.get_joints_names()
    frames = np.array(mocap.frames, dtype=float)
    F = mocap.nframes
    pos, rot = {}, {}
    for name in names:
        chans = mocap.joint_channels(name)
        idx = mocap.get_joint_channels_index(name)
        vals = frames[:, idx : idx + len(chans)]
        rchans = [c for c in chans if c.endswith("rotation")]
        order = "".join(c[0] for c in rchans)
        rvals = np.column_stack([vals[:, chans.index(c)] for c in rchans])
        # channel order Z X Y: local rotation = Rz Rx Ry, i.e. intrinsic "ZXY"
        L = Rotation.from_euler(order.upper(), rvals, degrees=True).as_matrix()
        offset = np.array(mocap.joint_offset(name), dtype=float)
        parent = mocap.joint_parent(name)
        if parent is None:
            p = np.column_stack([vals[:, chans.index(c)] for c in ("Xposition", "Yposition", "Zposition")])
            pos[name] = p + offset
            rot[name] = L
        else:
            Rp = rot[parent.name]
            pos[name] = pos[parent.name] + np.einsum("fij,j->fi", Rp, offset)
            rot[name] = Rp @ L
    assert all(v.shape == (F, 3) for v in pos.values())
    return pos, mocap


@pytest.mark.parametrize("order", ["ZXY", "XYZ", "YZX"])
def test_fk_of_written_bvh_reproduces_pass2_positions(walk_result, tmp_path, order):
    out = tmp_path / f"walk_{order}.bvh"
    write_bvh(walk_result, out, order=order)
    pos, mocap = parse_bvh(out)
    assert mocap.joint_channels("root")[:3] == ["Xposition", "Yposition", "Zposition"]
    assert mocap.joint_channels("rknee") == [f"{c}rotation" for c in order]
    assert set(pos) == {j.name for j in walk_result.joints}
    for name in pos:
        err = np.abs(pos[name] - walk_result.position(name)).max()
        assert err < 1e-4, (name, err)


def test_up_z_rotates_the_lab_and_scale_scales(walk_result, tmp_path):
    out = tmp_path / "z.bvh"
    write_bvh(walk_result, out, up="z", scale=2.0)
    pos, _ = parse_bvh(out)
    C = UP["z"]
    for name in pos:
        want = 2.0 * walk_result.position(name) @ C.T
        assert np.abs(pos[name] - want).max() < 2e-4


def test_bvhio_loads_it(walk_result, tmp_path):
    import bvhio

    out = tmp_path / "walk.bvh"
    write_bvh(walk_result, out)
    root = bvhio.readAsHierarchy(str(out))
    names = [j.Name for j, _, _ in root.layout()]
    assert names[0] == "root" and "rankle" in names and "lankle" in names
    container = bvhio.readAsBvh(str(out))
    assert container.FrameCount == walk_result.trial.n_frames
    # bvhio's own forward kinematics agrees with ours at a frame
    k = 37
    root.loadPose(k)
    for joint, _, _ in root.layout():
        if joint.Name in walk_result.names:
            p = np.array(list(joint.PositionWorld))
            assert np.abs(p - walk_result.position(joint.Name)[k]).max() < 1e-3


def test_end_sites_and_header(walk_result, tmp_path):
    out = tmp_path / "walk.bvh"
    write_bvh(walk_result, out)
    text = out.read_text()
    assert text.startswith("HIERARCHY\nROOT root\n")
    assert text.count("End Site") == 2  # rankle and lankle are the leaves
    assert "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation" in text
    assert f"Frames: {walk_result.trial.n_frames}" in text
    assert f"Frame Time: {1 / walk_result.trial.rate:.8f}" in text


class _Holed:
    """A result with some frames made singular, to exercise the fill policies."""

    def __init__(self, base, bad):
        self._b, self._bad = base, np.zeros(base.trial.n_frames, bool)
        self._bad[bad] = True
        self.trial, self.joints, self.names = base.trial, base.joints, base.names

    def position(self, n):
        p = self._b.position(n).copy()
        if n == "rknee":
            p[self._bad] = np.nan
        return p

    def orientation(self, n):
        return self._b.orientation(n)

    def singular(self, n):
        s = np.asarray(self._b.singular(n)).copy()
        if n == "rknee":
            s |= self._bad
        return s


def test_fill_report_raises_with_frames(walk_result, tmp_path):
    holed = _Holed(walk_result, [10, 11, 50])
    with pytest.raises(DataError, match=r"3 frame\(s\)") as e:
        write_bvh(holed, tmp_path / "x.bvh", fill="report")
    ff = walk_result.trial.first_frame
    assert f"{10 + ff}-{11 + ff}, {50 + ff}" in str(e.value)
    assert not (tmp_path / "x.bvh").exists()


@pytest.mark.parametrize("fill", ["hold", "interpolate"])
def test_fill_policies_never_write_nan(walk_result, tmp_path, fill):
    holed = _Holed(walk_result, [0, 10, 11, 50])
    out = tmp_path / f"{fill}.bvh"
    write_bvh(holed, out, fill=fill)
    pos, _ = parse_bvh(out)
    assert all(np.isfinite(v).all() for v in pos.values())
    _, _, _, ang, filled = bvh_motion(holed, fill=fill)
    assert list(filled) == [0, 10, 11, 50]
    if fill == "hold":
        assert np.allclose(ang["rknee"][11], ang["rknee"][9])
        assert np.allclose(ang["rknee"][0], ang["rknee"][1])
    good = np.ones(walk_result.trial.n_frames, bool)
    good[[0, 10, 11, 50]] = False
    for name in pos:
        assert np.abs(pos[name][good] - walk_result.position(name)[good]).max() < 1e-4


def test_straight_leg_trial_is_written_or_reported():
    result = mt.run(mt.load_script(LEG), read_c3d(STRAIGHT))
    bad = ~np.ones(result.trial.n_frames, bool)
    for j in result.joints:
        bad |= np.asarray(result.singular(j.name))
    if bad.any():
        with pytest.raises(DataError, match="undefined"):
            bvh_motion(result, fill="report")
    _, _, pos, ang, _ = bvh_motion(result, fill="hold")
    assert np.isfinite(pos).all() and all(np.isfinite(a).all() for a in ang.values())


def test_bad_arguments(walk_result, tmp_path):
    with pytest.raises(ValueError, match="permutation"):
        write_bvh(walk_result, tmp_path / "a.bvh", order="ZZY")
    with pytest.raises(ValueError, match="up"):
        write_bvh(walk_result, tmp_path / "a.bvh", up="x")
    with pytest.raises(ValueError, match="fill"):
        write_bvh(walk_result, tmp_path / "a.bvh", fill="guess")


def test_refuses_to_overwrite_the_trial(tmp_path):
    import shutil

    src = tmp_path / "walk.bvh.c3d"
    shutil.copy(WALK, src)
    result = mt.run(mt.load_script(LEG), read_c3d(src))
    before = src.read_bytes()
    with pytest.raises(DataError, match="refusing"):
        write_bvh(result, src)
    assert src.read_bytes() == before


def test_end_sites_continue_their_bone(tmp_path):
    import re

    perf = mt.synth.perform("walk", seconds=0.2, rate=60, seed=1)
    r = mt.run(mt.load_script(ROOT / "data" / "scripts" / "full_body.mcs"), perf.trial)
    out = tmp_path / "body.bvh"
    write_bvh(r, out)
    blocks = re.findall(r"OFFSET ([-\d. ]+)\n\s*CHANNELS 3 [^\n]+\n\s*End Site\n\s*\{\n\s*OFFSET ([-\d. ]+)", out.read_text())
    assert len(blocks) >= 4  # toes, hands, head
    for bone, end in blocks:
        b, e = np.array(bone.split(), float), np.array(end.split(), float)
        np.testing.assert_allclose(e, 0.25 * b, atol=1e-6)
