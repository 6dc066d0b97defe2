"""The chapter's method on a CMU database walk (data/real/cmu_39), against the AMC angles.

39_01.c3d holds the markers (41-marker set, mm, 120 Hz); 39.asf / 39_01.amc hold the
skeleton and angles the database's own processing fitted to them (also 120 Hz, 378 frames).
AMC frame k (numbered from 1) is C3D frame k - 1: the ankle joint of the AMC skeleton follows
the ankle marker best with no shift (checked below). In the AMC, 'rtibia rx' is knee flexion
in degrees and 'rfemur rx' is minus hip flexion.

``pytest -s`` prints the correlation and RMS difference of knee and hip flexion.

The agreement aimed at was r >= 0.98 and RMS <= 5 deg for knee flexion. The script reaches
r = 0.96 and RMS = 10.3-10.7 deg. The last three tests show why no marker-rigid construction
can do much better on this trial: the AMC skeleton's knee and hip centres move against every
real marker of their segments, by a stride-dependent amount.
"""
from pathlib import Path

import numpy as np
import pytest

import mocaptutor as mt
from mocaptutor.io.c3d import read_c3d
from mocaptutor.measure import bone_lengths, mean_distance

from amc import forward_kinematics, read_amc, read_asf

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data" / "real" / "cmu_39"

pytestmark = pytest.mark.skipif(not DATA.is_dir(), reason="data/real/cmu_39 is missing")


@pytest.fixture(scope="module")
def cmu():
    trial = read_c3d(DATA / "39_01.c3d")
    bones, info = read_asf(DATA / "39.asf")
    frames, motion = read_amc(DATA / "39_01.amc", bones)
    pos, _ = forward_kinematics(bones, info, motion)
    # ASF length unit: 1/length inches. AMC axes: x = performer's left, y up, z forward; the
    # C3D's: X forward (this walk goes along +X), Y left, Z up.
    mm = 25.4 / info["length"]
    joints = {k: mm * np.stack([v[:, 2], v[:, 0], v[:, 1]], axis=1) for k, v in pos.items()}
    script = mt.load_script(ROOT / "data" / "scripts" / "chapter_on_cmu.mcs")
    # Self-calibration on the walk itself (13.5.6): the pelvis width, then the pass-1 bone
    # lengths averaged over all frames.
    params = {"width": mean_distance(trial, "LFWT", "RFWT")}
    lengths = bone_lengths(script, trial, params=params)
    params.update(lthigh=lengths["lknee"], rthigh=lengths["rknee"],
                  lshin=lengths["lankle"], rshin=lengths["rankle"])
    result = mt.run(script, trial, params=params)
    return dict(trial=trial, frames=frames, motion=motion, joints=joints, script=script,
                params=params, result=result)


def stats(mine, theirs):
    """(r, RMS difference, mean difference, RMS difference with the mean removed)."""
    d = mine - theirs
    return (float(np.corrcoef(mine, theirs)[0, 1]), float(np.sqrt(np.mean(d ** 2))),
            float(np.mean(d)), float(np.std(d)))


def test_frames_line_up(cmu):
    t = cmu["trial"]
    assert t.rate == 120.0 and t.units == "mm"
    assert len(cmu["frames"]) == t.n_frames and cmu["frames"][0] == 1
    ank, A = t.markers["RANK"], cmu["joints"]["rtibia"]
    spread = {}
    for lag in range(-3, 4):
        d = A[max(lag, 0):len(A) + min(lag, 0)] - ank[max(-lag, 0):len(ank) + min(-lag, 0)]
        spread[lag] = np.linalg.norm(d - d.mean(0), axis=1).mean()
    assert min(spread, key=spread.get) == 0
    assert spread[0] < 6.0


def test_amc_knee_angle_is_the_angle_between_its_bones(cmu):
    """No hidden constant: 'rtibia rx' is exactly the angle between the AMC femur and tibia."""
    J = cmu["joints"]
    for s in "rl":
        thigh = J[s + "femur"] - J[s + "hipjoint"]
        shank = J[s + "tibia"] - J[s + "femur"]
        c = np.einsum("fi,fi->f", thigh, shank) / np.linalg.norm(thigh, axis=1) / np.linalg.norm(shank, axis=1)
        np.testing.assert_allclose(np.degrees(np.arccos(c)), np.abs(cmu["motion"][s + "tibia"][:, 0]), atol=1e-3)


def test_chapter_method_against_amc(cmu):
    r, m = cmu["result"], cmu["motion"]
    assert not r.reports
    print("\nparameters found on the walk:", ", ".join(f"{k} {v:.1f}" for k, v in cmu["params"].items()))
    for S in "RL":
        s = S.lower()
        knee = stats(r.angles(S + "KneeFlexion")[:, 0], m[s + "tibia"][:, 0])
        hip = stats(r.angles(S + "HipFlexion")[:, 0], -m[s + "femur"][:, 0])
        print(f"39_01 {S} knee flexion r={knee[0]:.4f} RMS={knee[1]:.2f} deg (mean diff {knee[2]:+.2f}, "
              f"mean removed {knee[3]:.2f}); hip flexion r={hip[0]:.4f} RMS={hip[1]:.2f} deg "
              f"(mean diff {hip[2]:+.2f}, mean removed {hip[3]:.2f})")
        # Below the r >= 0.98 / RMS <= 5 deg aimed at. That target is out of reach for any
        # knee centre tied to the markers: see test_no_marker_rigid_knee_reaches_the_target.
        assert knee[0] > 0.95 and knee[1] < 12.0
        assert hip[0] > 0.97 and hip[1] < 10.0


def test_knee_marker_slides_in_the_amc_skeleton(cmu):
    """Why the knee agreement stops near r = 0.96.

    The method ties the knee centre rigidly to the knee marker. The AMC skeleton was fitted to
    all markers at once: the ankle marker stays put in its tibia (spread about 1 mm) but the
    knee marker moves back and forth by about 17 mm (standard deviation) in the femur, so the
    two knee centres differ by an amount that changes with the stride.
    """
    t, J = cmu["trial"], cmu["joints"]
    bones, info = read_asf(DATA / "39.asf")
    _, Rw = forward_kinematics(bones, info, cmu["motion"])
    to_c3d = np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0]], dtype=float)
    for s in "rl":
        S = s.upper()

        def spread(marker, bone, origin):
            R = to_c3d @ Rw[s + bone]
            local = np.einsum("fji,fj->fi", R, t.markers[S + marker] - J[s + origin])
            return local.std(axis=0).max()

        assert spread("ANK", "tibia", "femur") < 3.0
        assert spread("KNE", "femur", "hipjoint") > 10.0


def _unit(v):
    return v / np.linalg.norm(v, axis=1)[:, None]


def _frame(origin, towards, side):
    """Rotation (F,3,3), columns x y z: y from origin towards ``towards``, x as close to ``side``."""
    y = _unit(towards - origin)
    z = _unit(np.cross(side, y))
    return np.stack([np.cross(y, z), y, z], axis=2)


def _knee_angle(hip, knee, ankle):
    t, s = knee - hip, ankle - knee
    c = np.einsum("fi,fi->f", t, s) / np.linalg.norm(t, axis=1) / np.linalg.norm(s, axis=1)
    return np.degrees(np.arccos(np.clip(c, -1, 1)))


def test_no_marker_rigid_knee_reaches_the_target(cmu):
    """An upper bound for every knee centre that is fixed relative to real leg markers.

    For each frame built from the markers (thigh or shank, any origin marker), the AMC knee
    centre is written in that frame and its mean over the walk is used as a fixed offset. That
    is the best constant offset there is for that frame. It is fitted to the AMC itself, so it
    is a diagnostic and never a calibration. Even so, knee flexion stays at r <= 0.97 on both
    sides, with our hip and ankle or with the AMC's. The reason is that the AMC knee moves
    forwards and backwards by 19-30 mm (standard deviation) in every one of these frames. The
    largest gap is in late stance: there the AMC knee stays flexed about 35 deg while the
    markers straighten to about 15 deg. With the AMC knee centre itself, r = 0.996.
    """
    t, J, m = cmu["trial"], cmu["joints"], cmu["motion"]
    r1 = mt.run(cmu["script"], t, params=cmu["params"], passes="1")
    side = r1.orientation("root")[:, :, 0]
    M = t.markers
    for s in "rl":
        S = s.upper()
        ref = m[s + "tibia"][:, 0]
        hip, ankle = r1.position(s + "hips"), r1.position(s + "ankle")
        K = J[s + "femur"]
        kne, ank, shn, thi = M[S + "KNE"], M[S + "ANK"], M[S + "SHN"], M[S + "THI"]
        frames = {
            "thigh KNE->hip": (kne, _frame(kne, hip, side)),
            "thigh KNE->THI": (kne, _frame(kne, thi, side)),
            "thigh THI->KNE": (thi, _frame(thi, kne, side)),
            "thigh hip->THI": (hip, _frame(hip, thi, side)),
            "shank ANK->KNE": (ank, _frame(ank, kne, side)),
            "shank ANK->SHN": (ank, _frame(ank, shn, side)),
            "shank SHN->KNE": (shn, _frame(shn, kne, side)),
        }
        best = 0.0
        for name, (o, R) in frames.items():
            local = np.einsum("fji,fj->fi", R, K - o)
            knee = o + np.einsum("fij,j->fi", R, local.mean(axis=0))
            ours = stats(_knee_angle(hip, knee, ankle), ref)
            amc = stats(_knee_angle(J[s + "hipjoint"], knee, J[s + "tibia"]), ref)
            print(f"\n{S} knee fixed in {name}: AMC knee moves {local[:, 2].std():.1f} mm fore-aft; "
                  f"best fixed offset gives r={ours[0]:.3f} RMS={ours[1]:.2f} "
                  f"(with the AMC hip and ankle r={amc[0]:.3f})", end="")
            assert local[:, 2].std() > 15.0
            best = max(best, ours[0], amc[0])
        assert best < 0.975
        exact = stats(_knee_angle(hip, K, ankle), ref)
        print(f"\n{S} our hip and ankle with the AMC knee: r={exact[0]:.4f} RMS={exact[1]:.2f}")
        assert exact[0] > 0.99


def test_amc_hip_moves_against_the_waist_markers(cmu):
    """The AMC hip centres are fixed in the AMC root, but that root moves up and down by about
    10 mm (standard deviation) against the four waist markers. A hip centre fixed in a frame of
    those markers cannot follow it. Near a straight knee, 10 mm of hip-to-ankle distance is
    several degrees of flexion."""
    t, J = cmu["trial"], cmu["joints"]
    r1 = mt.run(cmu["script"], t, params=cmu["params"], passes="1")
    o, R = r1.position("root"), r1.orientation("root")
    for s in "rl":
        local = np.einsum("fji,fj->fi", R, J[s + "hipjoint"] - o)
        assert 7.0 < local[:, 1].std() < 14.0
        assert local[:, 0].std() < 5.0 and local[:, 2].std() < 5.0


def test_functional_hip_centre_is_not_usable_on_this_walk(cmu):
    """Why the hip offsets are proportions of the pelvis width and not a best-fit centre of
    rotation (13.5.6). The least-squares sphere through the KNE and THI markers, seen in the
    pelvis frame over the walk, puts the hip centre further out than the waist markers
    themselves. A walk turns the thigh over too small a range for such a fit."""
    t = cmu["trial"]
    r1 = mt.run(cmu["script"], t, params=cmu["params"], passes="1")
    o, R = r1.position("root"), r1.orientation("root")
    half_width = cmu["params"]["width"] / 2
    for S in "RL":
        rows, rhs = [], []
        for k, name in enumerate(("KNE", "THI")):
            p = np.einsum("fji,fj->fi", R, t.markers[S + name] - o)
            e = np.zeros((len(p), 2))
            e[:, k] = 1.0
            rows.append(np.concatenate([2 * p, e], axis=1))
            rhs.append((p ** 2).sum(axis=1))
        c = np.linalg.lstsq(np.concatenate(rows), np.concatenate(rhs), rcond=None)[0]
        print(f"\n{S} sphere-fit hip centre in the pelvis frame: {np.round(c[:3], 1)} mm "
              f"(half the waist width {half_width:.1f})", end="")
        assert abs(c[0]) > half_width
