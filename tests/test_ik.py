"""mocaptutor.ik: the whole-skeleton fit, on the synthetic performer whose angles are known."""
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import mocaptutor as mt
from mocaptutor.angles import SEQUENCES, angle_difference, matrix_from_euler
from mocaptutor.errors import DataError
from mocaptutor.ik.kinematics import Chain, local_rotation
from mocaptutor.synth.report import FLEXION_JOINTS, policy_scripts

ROOT = Path(__file__).resolve().parents[1]
SYN = ROOT / "data" / "synthetic"
CAL = SYN / "calibration.c3d"
FULL = ROOT / "data" / "scripts" / "full_body.mcs"


@pytest.fixture(scope="module")
def script():
    return mt.load_script(FULL)


@pytest.fixture(scope="module")
def walk():
    return mt.synth.load(SYN / "walk.c3d")


@pytest.fixture(scope="module")
def walk_fit(script, walk):
    return mt.ik.solve(script, walk.trial, calibration=CAL, known="truth")


def moving(truth):
    return [j.name for j in truth.joints if not j.end]


def worst_error(fit, truth, frames=slice(None)):
    return {j: float(np.max(np.abs(angle_difference(fit.angles(j)[frames], truth.angles(j)[frames]))))
            for j in moving(truth)}


# --------------------------------------------------------------------------- kinematics

def test_batch_rotations_match_the_single_joint_form_and_the_angle_code():
    rng = np.random.default_rng(0)
    seqs = list(SEQUENCES)
    K = len(seqs)
    chain = Chain([f"j{k}" for k in range(K)], np.array([-1] + [k // 2 for k in range(K - 1)]), seqs,
                  rng.normal(size=(K, 3)), ["m"], np.array([K - 1]), np.ones((1, 3)))
    q = rng.uniform(-3, 3, size=(K, 3))
    L, axes = chain.local(q)
    for k, seq in enumerate(seqs):
        L1, axes1 = local_rotation(seq, q[k])
        np.testing.assert_allclose(L[k], L1, atol=1e-14)
        np.testing.assert_allclose(axes[k], axes1, atol=1e-14)
        np.testing.assert_allclose(L1, matrix_from_euler(seq, np.degrees(q[k])), atol=1e-14)


def test_hand_computed_two_bone_chain():
    """A hip at the origin, a 15 in thigh down -y, a marker 2 in lateral at the knee: flexing the
    hip by 90 degrees about x swings the knee from (0, -15, 0) to (0, 0, -15)."""
    chain = Chain(["hip", "knee"], np.array([-1, 0]), ["ZXY", "ZXY"], np.array([[0, 0, 0], [0, -15.0, 0]]),
                  ["KNE"], np.array([1]), np.array([[2.0, 0, 0]]))
    q = np.zeros((2, 3))
    q[0, 1] = np.pi / 2
    p, R, axes = chain.pose(np.zeros(3), q)
    np.testing.assert_allclose(p[1], [0, 0, -15], atol=1e-12)
    np.testing.assert_allclose(chain.marker_positions(p, R), [[2, 0, -15]], atol=1e-12)
    # turning the hip about its x axis moves the marker along x × (marker - hip) = +y per radian
    J = chain.jacobian(chain.marker_positions(p, R), p, axes)
    np.testing.assert_allclose(J[:, 3 + 1], [0, 15, 0], atol=1e-12)
    np.testing.assert_allclose(J[:, :3], np.eye(3))


def test_jacobian_matches_finite_differences(script, walk_fit):
    ch = walk_fit.model.chain
    rng = np.random.default_rng(3)
    q = rng.uniform(-1, 1, size=(len(ch.names), 3))
    root = rng.normal(size=3)
    p, R, axes = ch.pose(root, q)
    x = ch.marker_positions(p, R)
    J = ch.jacobian(x, p, axes)
    h = 1e-6
    num = np.empty_like(J)
    flat = np.concatenate([root, q.ravel()])
    for i in range(len(flat)):
        up, dn = flat.copy(), flat.copy()
        up[i] += h
        dn[i] -= h
        xu = ch.marker_positions(*ch.pose(up[:3], up[3:].reshape(q.shape))[:2])
        xd = ch.marker_positions(*ch.pose(dn[:3], dn[3:].reshape(q.shape))[:2])
        num[:, i] = (xu - xd).ravel() / (2 * h)
    np.testing.assert_allclose(J, num, atol=1e-6)


# --------------------------------------------------------------------------- acceptance

def test_noise_free_walk_recovers_the_true_angles(walk, walk_fit):
    errors = worst_error(walk_fit, walk.truth)
    print("\nlargest error per joint, deg:", {j: f"{e:.1e}" for j, e in errors.items()})
    assert max(errors.values()) < 0.01
    assert np.nanmax(walk_fit.residual) < 1e-4          # inches: float32 storage, nothing else
    assert walk_fit.success.all()
    assert set(walk_fit.model.source.values()) == {"calibration"}


def test_straight_leg_frames_where_the_processor_is_singular(script):
    leg = mt.synth.load(SYN / "straight_leg.c3d")
    flag = mt.parse_script(policy_scripts(FULL.read_text())["flag"])
    proc = mt.run(flag, leg.trial)
    singular = np.isnan(proc.angles("rknee")).any(axis=1)
    assert singular.sum() > 50                           # the knee is straight mid-trial
    fit = mt.ik.solve(flag, leg.trial, calibration=CAL, known="truth")
    errors = worst_error(fit, leg.truth)
    assert max(errors.values()) < 0.01
    assert max(worst_error(fit, leg.truth, singular).values()) < 0.01
    assert not any(fit.singular(j).any() for j in fit.names)


def test_noise_and_soft_tissue_fit_not_worse_than_the_processor(script):
    perf = mt.synth.perform("walk", seconds=2.2, rate=120.0, seed=1, noise_mm=1.0, tissue_mm=3.0)
    proc = mt.run(script, perf.trial)
    fit = mt.ik.solve(script, perf.trial, calibration=CAL, known="truth")
    for j in FLEXION_JOINTS:
        e_fit = np.sqrt(np.mean(angle_difference(fit.angles(j)[:, 1], perf.truth.angles(j)[:, 1]) ** 2))
        e_proc = np.sqrt(np.nanmean(angle_difference(proc.angles(j)[:, 1], perf.truth.angles(j)[:, 1]) ** 2))
        print(f"\n{j}: flexion RMS fit {e_fit:.2f} deg, processor {e_proc:.2f} deg", end="")
        assert e_fit <= e_proc


def test_any_single_marker_missing_for_50_frames(script, walk):
    """Every marker of the trial in turn, gone for frames 3-52 of a 56-frame stretch."""
    model = mt.ik.build_model(script, walk.trial, calibration=CAL, known="truth")
    part = walk.trial.frames(60, 116)
    truth = {j: walk.truth.angles(j)[60:116] for j in moving(walk.truth)}
    worst = 0.0
    for m in model.chain.markers:
        markers = {k: v.copy() for k, v in part.markers.items()}
        markers[m][3:53] = np.nan
        trial = mt.Trial.from_arrays(markers, rate=part.rate, units=part.units)
        fit = mt.ik.solve(script, trial, model=model)
        assert np.isnan(fit.marker_residual(m)[3:53]).all()
        assert np.isfinite(fit.model_marker(m)).all()
        for j, a in truth.items():
            got = fit.angles(j)
            assert np.isfinite(got).all(), (m, j)
            worst = max(worst, float(np.max(np.abs(angle_difference(got, a)))))
    print(f"\nworst angle error with one marker missing for 50 frames: {worst:.2e} deg")
    assert worst < 2.0


# --------------------------------------------------------------------------- options

def test_a_static_trial_taken_as_the_zero_pose(script, walk):
    fit = mt.ik.solve(script, walk.trial, calibration=SYN / "frankenstein.c3d", known="zero")
    assert max(worst_error(fit, walk.truth).values()) < 0.01


def test_known_angles_per_joint_as_the_cli_names_them(script, walk):
    cal = mt.synth.load(CAL)
    spec = [f"{j}=" + ",".join(f"{v:.6f}" for v in cal.truth.angles(j)[0]) for j in moving(cal.truth)
            if j != "root"]
    fit = mt.ik.solve(script, walk.trial, calibration=CAL, known=spec)
    assert max(worst_error(fit, walk.truth).values()) < 0.01


def test_without_a_calibration_the_two_pass_run_gives_the_offsets(script, walk):
    fit = mt.ik.solve(script, walk.trial)
    assert set(fit.model.source.values()) == {"two-pass"}
    assert max(worst_error(fit, walk.truth).values()) < 0.5


def test_a_hinge_keeps_one_angle(script, walk):
    """The synthetic knees are true hinges, so a hinge fit loses nothing there."""
    fit = mt.ik.solve(script, walk.trial, calibration=CAL, known="truth", hinge=["rknee", "lknee"])
    for j in ("rknee", "lknee"):
        np.testing.assert_allclose(fit.angles(j)[:, [0, 2]], 0.0, atol=1e-9)
    assert max(worst_error(fit, walk.truth).values()) < 0.01


def test_limits_hold_and_the_error_spreads(script, walk):
    part = walk.trial.frames(0, 60)
    truth = walk.truth.angles("rhips")[:60]
    assert truth[:, 1].max() > 15                            # so a 10 degree limit is felt
    fit = mt.ik.solve(script, part, calibration=CAL, known="truth",
                      limits={"rhips": [(-90, 90), (-10, 10), (-90, 90)]})
    x = fit.angles("rhips")[:, 1]
    assert x.max() <= 10 + 1e-6 and x.min() >= -10 - 1e-6
    over = truth[:, 1] > 12
    # the markers the hip cannot reach pull on its neighbours: the root and the knee move too
    assert np.abs(angle_difference(fit.angles("rknee")[over], walk.truth.angles("rknee")[:60][over])).max() > 0.1


def test_smoothness_weight_calms_noise(script):
    perf = mt.synth.perform("walk", seconds=1.0, rate=120.0, seed=4, noise_mm=2.0)
    jitter = {}
    for w in (0.0, 4.0):
        fit = mt.ik.solve(script, perf.trial, calibration=CAL, known="truth", smooth=w)
        jitter[w] = np.sqrt(np.mean(np.diff(fit.angles("rknee")[:, 1], 2) ** 2))
    assert jitter[4.0] < 0.7 * jitter[0.0]
    with pytest.raises(ValueError, match="smooth"):
        mt.ik.solve(script, perf.trial, smooth=-1)


def test_the_result_interface(script, walk, walk_fit):
    run = mt.run(script, walk.trial)
    assert walk_fit.angle_names == run.angle_names and walk_fit.names[0] == "root"
    assert walk_fit.residual.shape == (walk.trial.n_frames,)
    assert walk_fit.marker_residuals.shape == (walk.trial.n_frames, len(walk_fit.markers))
    for j, d in walk_fit.bone_lengths().items():
        assert np.ptp(d) < 1e-9
        np.testing.assert_allclose(d, run.bone_lengths()[j], atol=1e-9)
    np.testing.assert_allclose(walk_fit.position("RKNE"), walk.trial.markers["RKNE"])
    a = walk_fit.angles("rknee", sequence="XYZ")
    np.testing.assert_allclose(a, run.angles("rknee", sequence="XYZ"), atol=0.05)
    assert not walk_fit.gimbal("rknee").any() and walk_fit.reports == []
    with pytest.raises(KeyError, match="did you mean rknee"):
        walk_fit.position("rkne")


def test_bad_options_are_named(script, walk):
    with pytest.raises(DataError, match="hinge: 'knee' is not a joint"):
        mt.ik.solve(script, walk.trial, hinge=["knee"])
    with pytest.raises(DataError, match="limits of rknee"):
        mt.ik.solve(script, walk.trial, limits={"rknee": [(0, 1)]})
    with pytest.raises(DataError, match="needs a synthetic calibration"):
        mt.ik.solve(script, walk.trial, calibration=walk.trial, known="truth")
    with pytest.raises(DataError, match="no marker 'NOPE'"):
        mt.ik.solve(script, walk.trial, markers=["NOPE"])


@settings(max_examples=8, deadline=None)
@given(st.lists(st.floats(-40, 40), min_size=6, max_size=6))
def test_any_pose_is_recovered(angles):
    """The model's own markers, put there by its forward kinematics in a random pose, give that pose back."""
    script = mt.load_script(FULL)
    base = mt.synth.load(SYN / "walk.c3d")
    model = mt.ik.build_model(script, base.trial, calibration=CAL, known="truth")
    ch = model.chain
    q = np.radians(np.array([[0, 5, 0]] * len(ch.names), float))     # a slightly bent start
    q[ch.names.index("rhips")] = np.radians(angles[:3])
    q[ch.names.index("lshoulder")] = np.radians(angles[3:])
    q[~model.free] = 0
    p, R, _ = ch.pose(np.array([1.0, 35.0, -3.0]), q)
    x = ch.marker_positions(p, R)
    trial = mt.Trial.from_arrays({m: np.repeat(x[i][None], 2, 0) for i, m in enumerate(ch.markers)},
                                 rate=100.0, units="in")
    fit = mt.ik.solve(script, trial, model=model)
    assert fit.residual.max() < 1e-8
    for j in ("rhips", "lshoulder", "rknee"):
        want = np.degrees(q[ch.names.index(j)])
        assert np.max(np.abs(angle_difference(fit.angles(j)[0], mt.angles.euler_from_matrix(
            matrix_from_euler("ZXY", want), "ZXY")[0]))) < 1e-6


def test_a_misplaced_knee_marker_is_spread_only_when_other_markers_outvote_it(script):
    """With three more thigh markers (the cluster) the fit's knee beats the processor's, and the fit
    names the bad marker; with the chapter-style set alone (RKNE and RTHI on the thigh) it does not."""
    errors = {}
    for markers in ("both", "full"):
        perf = mt.synth.perform("walk", seconds=1.2, rate=100.0, seed=1, markers=markers,
                                misplace={"RKNE": (0.0, 0.0, -20.0)})
        fit = mt.ik.solve(script, perf.trial, calibration=CAL, known="truth")
        proc = mt.run(script, perf.trial)
        rms = [float(np.sqrt(np.mean(angle_difference(r.angles("rknee"), perf.truth.angles("rknee")) ** 2)))
               for r in (fit, proc)]
        errors[markers] = rms
        worst = fit.markers[int(np.argmax(np.nanmean(fit.marker_residuals, axis=0)))]
        assert worst == "RKNE"
        # the error reaches joints whose markers are perfect: nothing is strictly local any more
        assert np.abs(angle_difference(fit.angles("lhips"), perf.truth.angles("lhips"))).max() > 0.05
    print(f"\nright knee RMS (fit, processor): both sets {errors['both']}, full set {errors['full']}")
    assert errors["both"][0] < 0.8 * errors["both"][1]
    assert errors["full"][0] > 0.9 * errors["full"][1]


def test_the_benchmark_prints_the_fit_beside_the_processor():
    import sys

    sys.path.insert(0, str(ROOT))
    from benchmarks import run as bench

    (row,) = bench.ik_fit(30, log=lambda msg: None)
    assert row["frames"] == 30 and row["fit_fps"] > 0 and row["ratio"] > 1
    assert row["residual_mm"] < 5.0                       # 1 mm noise: the fit is a fit
    text = bench.table("ik", [row])
    assert text.splitlines()[0] == bench.TABLES["ik"][0] and "fit / processor" in text
